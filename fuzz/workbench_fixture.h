#pragma once
// One Workbench over the repository's samples/ for the request-parsing harnesses: parsing
// needs the scene index (a request naming an unknown scene is a 404) but loads nothing.
#include "web/workbench.h"

#include <cstdio>
#include <cstdlib>

namespace prime::fuzz {

inline web::Workbench& sample_workbench() {
  static web::Workbench workbench([] {
    web::WorkbenchOptions options;
    options.data_root = std::string(PRIME_SOURCE_DIR) + "/samples";
    return options;
  }());
  return workbench;
}

// Request errors are client errors: a 5xx from parsing alone is a finding.
inline void expect_client_error(const web::ApiError& e) {
  if (e.status() < 400 || e.status() >= 500) {
    std::fprintf(stderr, "request parsing answered %d: %s\n", e.status(), e.what());
    std::abort();
  }
}

}  // namespace prime::fuzz
