#pragma once
// What the request-parsing harnesses parse against, as a server started without --setting
// or --param does: every tunable's declared default and the default RequestLimits. The
// Workbench's parse_predict / parse_figure / scenes are these parsers plus a lookup of the
// scene id in its dataset index (unknown: 404); the harnesses link only prime_web_requests
// (no evaluator, no libtorch), which clang can build with the fuzzer and sanitizers.
#include "params/param_spec.h"
#include "pipeline/param_catalog.h"
#include "web/api_error.h"
#include "web/limits.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace prime::fuzz {

inline const ParamSet& served_defaults() {
  static const ParamSet defaults = default_params();
  return defaults;
}

// Request errors are client errors: a 5xx from parsing alone is a finding.
inline void expect_client_error(const web::ApiError& e) {
  if (e.status() < 400 || e.status() >= 500) {
    std::fprintf(stderr, "request parsing answered %d: %s\n", e.status(), e.what());
    std::abort();
  }
}

// A parsed request carries only tunables inside their declared ranges (whole where declared
// so): what the generator and the evaluator rely on.
inline void expect_declared_ranges(const ParamSet& params) {
  for (const auto& spec : params.specs()) {
    const double v = params.get(spec.name);
    if (!(v >= spec.min && v <= spec.max) || (spec.integer && v != std::floor(v))) {
      std::fprintf(stderr, "request parsing let %s = %.17g through (declared %g..%g)\n", spec.name.c_str(), v, spec.min,
                   spec.max);
      std::abort();
    }
  }
}

}  // namespace prime::fuzz
