// parse_commonroad (and the XML parser under it): CommonRoad scenarios, 2020a and 2018b.
// fuzz-seeds: ../shared/data/commonroad/ngsim/*.xml commonroad=3 max=3
// fuzz-seeds: ../shared/data/commonroad/germany/*.xml commonroad=3 max=3
#include "fuzz/fuzz_support.h"
#include "io/commonroad.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = "fuzz.xml";
  try {
    (void)prime::io::parse_commonroad(path, prime::fuzz::bytes(data, size));
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
