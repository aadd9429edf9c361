// read_av2_sensor_log: a sensor log folder whose tracks_city.csv is the input (its map, a
// valid one-lane archive, is written once).
// fuzz-seeds: ../shared/data/av2/sensor/*/tracks_city.csv head=80 max=2
#include "fuzz/fuzz_support.h"
#include "fuzz/tiny_map.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string folder = [] {
    prime::fuzz::write_scratch("sensor_log/map/log_map_archive_fuzz.json", prime::fuzz::tiny_map_json());
    return (prime::fuzz::scratch_dir() / "sensor_log").string();
  }();
  prime::fuzz::write_scratch("sensor_log/tracks_city.csv", prime::fuzz::bytes(data, size));
  try {
    (void)prime::io::read_av2_sensor_log(folder);
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, folder);
  }
  return 0;
}
