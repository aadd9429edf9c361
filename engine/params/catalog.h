#pragma once
// The engine's full list of declared tunables, grouped by stage.
#include "params/param_spec.h"

namespace prime {

std::vector<ParamSpec> all_param_specs();
inline ParamSet default_params() { return ParamSet(all_param_specs()); }

}  // namespace prime
