// The query strings of GET /api/figure.svg|png and /api/scenes: decoded by cpp-httplib as
// the server does (parse_query_text), then Workbench::parse_figure and Workbench::scenes.
// Seeds: the regression folder holds queries as the page and `prime render` build them.
#include "fuzz/fuzz_support.h"
#include "fuzz/workbench_fixture.h"

// After the engine-free headers: httplib.h pulls in <resolv.h>.
#include <httplib.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  httplib::Params query;
  httplib::detail::parse_query_text(prime::fuzz::bytes(data, size), query);
  auto& workbench = prime::fuzz::sample_workbench();
  for (const auto format : {prime::web::FigureFormat::Svg, prime::web::FigureFormat::Png}) {
    try {
      const prime::web::FigureRequest request = workbench.parse_figure(query, format);
      if (request.width_px < 1 || request.height_px < 1 || request.width_px > 4096 || request.height_px > 4096) std::abort();
    } catch (const prime::web::ApiError& e) {
      prime::fuzz::expect_client_error(e);
    }
  }
  try {
    (void)workbench.scenes(query);
  } catch (const prime::web::ApiError& e) {
    prime::fuzz::expect_client_error(e);
  }
  return 0;
}
