#pragma once
// How much one predict reply may carry: candidates sent with their per-step states, and
// those states in all. A request above either gets a 422 that names the budget and what to
// change, instead of a reply of tens of megabytes that the browser cannot draw. Declared
// once through ParamBinding (default, range, unit, doc), as every tunable is; a server
// setting, not a request field, so /api/params lists it apart from the sliders.
#include "params/param_spec.h"

#include <cstddef>
#include <vector>

namespace prime::web {

struct ReplyBudget {
  // 8,000 candidates (the pan benchmark's heavy case) fit; the sliders' extremes do not.
  std::size_t max_candidates = 10000;
  // Candidates x steps: 10,000 candidates of 30 steps; a sampling.dt of 0.01 s at the
  // default 630 candidates is 189,000.
  std::size_t max_states = 300000;

  static std::vector<ParamSpec> param_specs();
  static ReplyBudget from(const ParamSet& params);
};

}  // namespace prime::web
