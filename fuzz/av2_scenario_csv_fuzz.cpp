// read_av2_scenario_csv + build_av2_scenario: the AV2 motion-forecasting table in its CSV
// form, up to a Scene (on a one-lane map).
// fuzz-seeds: samples/scenes/*/scenario_*.csv head=60 max=3
// fuzz-seeds: ../shared/data/av2/forecasting/*/scenario_*.csv head=60 max=1
#include "fuzz/fuzz_support.h"
#include "fuzz/tiny_map.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prime::fuzz::write_scratch("scenario_fuzz.csv", prime::fuzz::bytes(data, size));
  try {
    const prime::io::Av2ScenarioRows rows = prime::io::read_av2_scenario_csv(path);
    (void)prime::io::build_av2_scenario(path, rows, prime::fuzz::tiny_map());
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
