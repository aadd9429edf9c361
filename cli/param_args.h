#pragma once
// The options every engine-running command shares: --setting and --param name=value, both
// checked against the declared tunables.
#include "args.h"
#include "pipeline/param_catalog.h"

namespace prime::cli {

std::vector<OptionSpec> param_options();
// `options` followed by the shared --setting and --param options.
std::vector<OptionSpec> with_params(std::vector<OptionSpec> options);
// Starts from the defaults, applies --setting (pipeline::apply_setting) then each --param
// in order.
ParamSet params_from_args(const ParsedArgs& args);

}  // namespace prime::cli
