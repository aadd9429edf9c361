// The query strings of GET /api/figure.svg|png, /api/scenes and /api/scenes/{id}/samples:
// decoded by cpp-httplib as the server does (parse_query_text), then parsed as
// Workbench::parse_figure (with and without a loaded model, then the server's figure size
// limits), Workbench::scenes and Workbench::scene_samples parse them.
// Seeds: the regression folder holds queries as the page and `prime render` build them.
#include "fuzz/fuzz_support.h"
#include "fuzz/request_fixture.h"
#include "web/request_parsing.h"

// After the engine headers: httplib.h pulls in <resolv.h>, which breaks Eigen.
#include <httplib.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  httplib::Params query;
  httplib::detail::parse_query_text(prime::fuzz::bytes(data, size), query);
  const prime::web::RequestLimits limits;
  for (const bool has_model : {false, true})
    for (const auto format : {prime::web::FigureFormat::Svg, prime::web::FigureFormat::Png}) {
      try {
        const prime::web::FigureRequest request =
            prime::web::parse_figure_request(query, format, prime::fuzz::served_defaults(), has_model);
        prime::fuzz::expect_declared_ranges(request.params);
        prime::web::check_figure_size(limits, request.width_px, request.height_px);
        if (request.width_px < 1 || request.height_px < 1 || request.width_px > limits.max_figure_side_px ||
            request.height_px > limits.max_figure_side_px)
          std::abort();
      } catch (const prime::web::ApiError& e) {
        prime::fuzz::expect_client_error(e);
      }
    }
  try {
    const prime::web::SceneListQuery list = prime::web::parse_scene_list_query(query);
    if (list.limit > 500) std::abort();
  } catch (const prime::web::ApiError& e) {
    prime::fuzz::expect_client_error(e);
  }
  try {
    prime::fuzz::expect_declared_ranges(prime::web::parse_sample_query(query, prime::fuzz::served_defaults()));
  } catch (const prime::web::ApiError& e) {
    prime::fuzz::expect_client_error(e);
  }
  return 0;
}
