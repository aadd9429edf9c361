#pragma once
// Every declared tunable of the engine's stages in one list, grouped by stage: what
// `prime params`, the CLI's --param, /api/params and the page's sliders offer. It has to
// see every stage's settings, so it sits above the engine (each stage declares its own
// tunables with ParamBinding; engine/params only knows the declaration form). It keeps the
// engine's namespace: a ParamSet of the defaults is what engine code and tests start from.
#include "params/param_spec.h"

namespace prime {

std::vector<ParamSpec> all_param_specs();
inline ParamSet default_params() { return ParamSet(all_param_specs()); }

}  // namespace prime
