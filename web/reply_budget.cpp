#include "web/reply_budget.h"

#include "params/param_binding.h"

namespace prime::web {

namespace {
const std::vector<ParamBinding<ReplyBudget>>& budget_bindings() {
  using B = ReplyBudget;
  static const std::vector<ParamBinding<B>> bindings = {
      {"serve.max_candidates", &B::max_candidates, 1.0, 200000.0, 1.0, "candidates",
       "Candidates one predict reply may carry with their per-step states (more: 422)"},
      {"serve.max_states", &B::max_states, 1.0, 5000000.0, 1.0, "states",
       "Per-step states (candidates x steps) one predict reply may carry (more: 422)"},
  };
  return bindings;
}
}  // namespace

std::vector<ParamSpec> ReplyBudget::param_specs() { return specs_of(budget_bindings()); }
ReplyBudget ReplyBudget::from(const ParamSet& params) { return settings_from(params, budget_bindings()); }

}  // namespace prime::web
