#include "web/cache_budget.h"

#include "web/workbench.h"

#include <cmath>

namespace prime::web {

namespace {
template <typename T>
std::size_t vector_bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
}  // namespace

std::size_t megabytes_to_bytes(double mb) { return static_cast<std::size_t>(std::llround(mb * 1e6)); }

std::size_t approximate_bytes(const Scene& scene) {
  std::size_t bytes = sizeof(Scene) + vector_bytes(scene.timestamps_ns) + vector_bytes(scene.tracks);
  for (const Track& t : scene.tracks)
    bytes += t.id.capacity() + t.category.capacity() + vector_bytes(t.position) + vector_bytes(t.heading) +
             vector_bytes(t.velocity) + vector_bytes(t.valid);
  if (scene.map)
    for (const LaneSegment& lane : scene.map->lanes())
      bytes += sizeof(LaneSegment) + vector_bytes(lane.centerline) + vector_bytes(lane.left_boundary) +
               vector_bytes(lane.right_boundary) + vector_bytes(lane.successors) + vector_bytes(lane.predecessors);
  return bytes;
}

std::size_t approximate_bytes(const std::string& text) { return sizeof(std::string) + text.capacity(); }

std::size_t approximate_bytes(const Payload& payload) {
  return sizeof(Payload) + payload.body.capacity() + payload.content_type.capacity();
}

}  // namespace prime::web
