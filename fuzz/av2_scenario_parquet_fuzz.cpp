// read_av2_scenario_parquet + build_av2_scenario: the original AV2 scenario files
// (Parquet pages, Thrift footer), up to a Scene (on a one-lane map).
// fuzz-seeds: samples/scenes/*/scenario_*.parquet max=2
// fuzz-seeds: ../shared/data/av2/forecasting/*/scenario_*.parquet max=1 smallest
#include "fuzz/fuzz_support.h"
#include "fuzz/tiny_map.h"
#include "io/av2_parquet.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prime::fuzz::write_scratch("scenario_fuzz.parquet", prime::fuzz::bytes(data, size));
  try {
    const prime::io::Av2ScenarioRows rows = prime::io::read_av2_scenario_parquet(path);
    (void)prime::io::build_av2_scenario(path, rows, prime::fuzz::tiny_map());
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
