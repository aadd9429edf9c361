// Workbench::parse_predict: the body of POST /api/predict, as the server hands it over.
// Seeds: the regression folder holds bodies as the page and the docs send them.
#include "fuzz/fuzz_support.h"
#include "fuzz/workbench_fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const prime::web::PredictRequest request = prime::fuzz::sample_workbench().parse_predict(prime::fuzz::bytes(data, size));
    if (request.cache_key.empty() || request.scene.empty()) std::abort();
  } catch (const prime::web::ApiError& e) {
    prime::fuzz::expect_client_error(e);
  }
  return 0;
}
