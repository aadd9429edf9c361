#include "map/lane_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace prime {

const char* to_string(LaneType t) {
  switch (t) {
    case LaneType::Vehicle: return "vehicle";
    case LaneType::Bike: return "bike";
    case LaneType::Bus: return "bus";
    case LaneType::Pedestrian: return "pedestrian";
    case LaneType::Other: return "other";
  }
  return "other";
}

const char* to_string(DrivingDirection d) {
  switch (d) {
    case DrivingDirection::Same: return "same";
    case DrivingDirection::Opposite: return "opposite";
    case DrivingDirection::Unknown: return "unknown";
  }
  return "unknown";
}

LaneMap::LaneMap(std::vector<LaneSegment> lanes, std::vector<DrivableArea> drivable_areas)
    : lanes_(std::move(lanes)), areas_(std::move(drivable_areas)) {
  for (std::uint32_t i = 0; i < lanes_.size(); ++i) {
    const LaneSegment& lane = lanes_[i];
    if (lane.centerline.empty())
      throw std::invalid_argument("lane " + std::to_string(lane.id) + " has an empty centerline");
    if (!by_id_.emplace(lane.id, i).second)
      throw std::invalid_argument("duplicate lane id " + std::to_string(lane.id));
    for (const auto& p : lane.centerline) bounds_.extend(p);
    for (const auto& p : lane.left_boundary) bounds_.extend(p);
    for (const auto& p : lane.right_boundary) bounds_.extend(p);
  }
  for (const auto& area : areas_) {
    area_bounds_.push_back(polyline_bounds(area.boundary));
    for (const auto& p : area.boundary) bounds_.extend(p);
  }
  build_index();
}

const LaneSegment* LaneMap::find(LaneId id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &lanes_[it->second];
}

void LaneMap::build_index() {
  for (std::uint32_t li = 0; li < lanes_.size(); ++li) {
    const Polyline& c = lanes_[li].centerline;
    const std::size_t segments = c.size() == 1 ? 1 : c.size() - 1;
    for (std::uint32_t si = 0; si < segments; ++si) {
      const Vec2& a = c[si];
      const Vec2& b = c.size() == 1 ? c[si] : c[si + 1];
      const auto x0 = static_cast<std::int64_t>(std::floor(std::min(a.x(), b.x()) / cell_size_));
      const auto x1 = static_cast<std::int64_t>(std::floor(std::max(a.x(), b.x()) / cell_size_));
      const auto y0 = static_cast<std::int64_t>(std::floor(std::min(a.y(), b.y()) / cell_size_));
      const auto y1 = static_cast<std::int64_t>(std::floor(std::max(a.y(), b.y()) / cell_size_));
      for (auto cx = x0; cx <= x1; ++cx)
        for (auto cy = y0; cy <= y1; ++cy) grid_[cell_key(cx, cy)].push_back({li, si});
    }
  }
}

std::vector<LaneHit> LaneMap::lanes_within(const Vec2& p, double radius) const {
  if (!(radius >= 0.0) || !std::isfinite(p.x()) || !std::isfinite(p.y())) return {};
  // Best segment per lane among the cells the query disc touches.
  std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> best;
  const auto x0 = static_cast<std::int64_t>(std::floor((p.x() - radius) / cell_size_));
  const auto x1 = static_cast<std::int64_t>(std::floor((p.x() + radius) / cell_size_));
  const auto y0 = static_cast<std::int64_t>(std::floor((p.y() - radius) / cell_size_));
  const auto y1 = static_cast<std::int64_t>(std::floor((p.y() + radius) / cell_size_));
  if ((x1 - x0 + 1) * (y1 - y0 + 1) > 1'000'000) return {};  // absurd radius: refuse, do not hang
  for (auto cx = x0; cx <= x1; ++cx) {
    for (auto cy = y0; cy <= y1; ++cy) {
      const auto it = grid_.find(cell_key(cx, cy));
      if (it == grid_.end()) continue;
      for (const CellEntry& e : it->second) {
        const Polyline& c = lanes_[e.lane].centerline;
        const Vec2& a = c[e.segment];
        const Vec2& b = c.size() == 1 ? a : c[e.segment + 1];
        const double d = point_segment_distance(p, a, b);
        if (d > radius) continue;
        auto [slot, inserted] = best.try_emplace(e.lane, d, e.segment);
        if (!inserted && d < slot->second.first) slot->second = {d, e.segment};
      }
    }
  }
  std::vector<LaneHit> hits;
  hits.reserve(best.size());
  for (const auto& [lane_index, found] : best) {
    const LaneSegment& lane = lanes_[lane_index];
    const PolylineProjection proj = project_onto(lane.centerline, p);
    hits.push_back({lane.id, proj.distance, proj.s, proj.heading});
  }
  std::sort(hits.begin(), hits.end(), [](const LaneHit& a, const LaneHit& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.id < b.id;
  });
  return hits;
}

std::optional<LaneHit> LaneMap::nearest_lane(const Vec2& p, double heading,
                                             double max_heading_diff,
                                             double max_distance) const {
  for (const LaneHit& hit : lanes_within(p, max_distance)) {
    if (std::abs(wrap_angle(hit.heading - heading)) <= max_heading_diff) return hit;
  }
  return std::nullopt;
}

bool LaneMap::on_drivable_area(const Vec2& p) const {
  for (std::size_t i = 0; i < areas_.size(); ++i) {
    const Bounds& b = area_bounds_[i];
    if (p.x() < b.min.x() || p.x() > b.max.x() || p.y() < b.min.y() || p.y() > b.max.y()) continue;
    if (polygon_contains(areas_[i].boundary, p)) return true;
  }
  return false;
}

std::vector<std::string> LaneMap::dangling_references() const {
  std::vector<std::string> out;
  auto check = [&](LaneId from, const char* relation, LaneId to) {
    if (!find(to))
      out.push_back("lane " + std::to_string(from) + " " + relation + " " + std::to_string(to) +
                    " is not in the map");
  };
  for (const auto& lane : lanes_) {
    for (LaneId s : lane.successors) check(lane.id, "successor", s);
    for (LaneId s : lane.predecessors) check(lane.id, "predecessor", s);
    if (lane.left_neighbour) check(lane.id, "left neighbour", lane.left_neighbour->id);
    if (lane.right_neighbour) check(lane.id, "right neighbour", lane.right_neighbour->id);
  }
  return out;
}

}  // namespace prime
