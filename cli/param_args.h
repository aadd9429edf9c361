#pragma once
// The options every engine-running command shares: --setting and --param name=value, both
// checked against the declared tunables, and shortcuts for single tunables (--k, --epochs).
#include "options.h"
#include "pipeline/param_catalog.h"

namespace prime::cli {

std::vector<OptionSpec> param_options();
// `options` followed by the shared --setting and --param options.
std::vector<OptionSpec> with_params(std::vector<OptionSpec> options);
// --OPTION VALUE for the declared tunable `tunable_name` (e.g. tunable("k", "predict.k")):
// type, range, default and doc from its ParamBinding declaration.
OptionSpec tunable(std::string option, const std::string& tunable_name);
// Starts from the defaults, applies --setting (pipeline::apply_setting), then each --param
// in order, then the tunable shortcuts given.
ParamSet params_from_args(const ParsedArgs& args);

}  // namespace prime::cli
