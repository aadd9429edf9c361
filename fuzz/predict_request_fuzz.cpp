// parse_predict_request: the body of POST /api/predict, as the server hands it over
// (Workbench::parse_predict), against the served defaults.
// Seeds: the regression folder holds bodies as the page and the docs send them.
#include "fuzz/fuzz_support.h"
#include "fuzz/request_fixture.h"
#include "web/request_parsing.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const prime::web::PredictRequest request =
        prime::web::parse_predict_request(prime::fuzz::bytes(data, size), prime::fuzz::served_defaults());
    // The cache key starts with the scene: two scenes never share an answer.
    if (request.cache_key.rfind(request.scene + "|", 0) != 0) std::abort();
    prime::fuzz::expect_declared_ranges(request.params);
  } catch (const prime::web::ApiError& e) {
    prime::fuzz::expect_client_error(e);
  }
  return 0;
}
