// read_av2_submission + av2_submission_problems: AV2 challenge submissions (Parquet with
// LIST columns), as `prime eval --import FILE.parquet` reads them.
// Seeds: the regression folder holds a small submission written by write_av2_submission.
#include "fuzz/fuzz_support.h"
#include "io/av2_submission.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prime::fuzz::write_scratch("submission_fuzz.parquet", prime::fuzz::bytes(data, size));
  try {
    const auto forecasts = prime::io::read_av2_submission(path);
    (void)prime::io::av2_submission_problems(forecasts);
  } catch (const prime::io::ReadError& e) {
    prime::fuzz::expect_names(e, path);
  }
  return 0;
}
