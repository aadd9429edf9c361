// parse_av2_map: Argoverse 2 map archives (log_map_archive_*.json), with and without
// centerlines (forecasting and sensor maps).
// fuzz-seeds: samples/scenes/*/log_map_archive_*.json av2map=3 max=2
// fuzz-seeds: ../shared/data/av2/forecasting/*/log_map_archive_*.json av2map=3 max=2
// fuzz-seeds: ../shared/data/av2/sensor/*/map/log_map_archive_*.json av2map=3 max=2
#include "fuzz/fuzz_support.h"
#include "io/av2.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = "fuzz_map.json";
  try {
    std::vector<std::string> warnings;
    const auto map = prime::io::parse_av2_map(path, prime::fuzz::bytes(data, size), &warnings);
    for (const auto& lane : map->lanes())
      if (lane.centerline.size() < 2) std::abort();  // the reader promises a usable centerline
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
