// parse_lanelet2_map: Lanelet2 OSM maps, lat/lon (.osm, projected as Lanelet2's
// UtmProjector does) and metric (.osm_xy), with regulatory elements.
// fuzz-seeds: ../shared/data/interaction/maps/*.osm lanelet2=3 max=4 smallest
// fuzz-seeds: ../shared/data/interaction/maps/*.osm_xy lanelet2=3 max=2 smallest
#include "fuzz/fuzz_support.h"
#include "io/lanelet2.h"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = "fuzz.osm";
  try {
    const prime::io::Lanelet2Map read = prime::io::parse_lanelet2_map(path, prime::fuzz::bytes(data, size));
    for (const auto& lane : read.map->lanes()) {
      // The reader promises a usable centerline, and the map's index finds every lane at
      // its own first centerline point (where coordinates are within the index's range).
      if (lane.centerline.size() < 2) std::abort();
      const prime::Vec2 p = lane.centerline.front();
      if (!(std::abs(p.x()) < 1e9 && std::abs(p.y()) < 1e9)) continue;
      bool found = false;
      for (const auto& hit : read.map->lanes_within(p, 0.5)) found = found || hit.id == lane.id;
      if (!found) {
        std::fprintf(stderr, "lane %lld not found at its own centerline point (%g, %g)\n",
                     static_cast<long long>(lane.id), p.x(), p.y());
        std::abort();
      }
    }
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
