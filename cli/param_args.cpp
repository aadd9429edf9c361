#include "param_args.h"

#include "pipeline/run_settings.h"

namespace prime::cli {

std::vector<OptionSpec> param_options() {
  std::string names;
  for (const auto& n : pipeline::setting_names()) names += (names.empty() ? "" : "|") + n;
  return {
      {"setting", names, "benchmark horizon: av1 = 2 s + 3 s (default), av2 = 5 s + 6 s, interaction = 1 s + 3 s"},
      {"param", "name=value", "set a declared tunable (see `prime params`)", true},
  };
}

std::vector<OptionSpec> with_params(std::vector<OptionSpec> options) {
  for (auto& o : param_options()) options.push_back(o);
  return options;
}

ParamSet params_from_args(const ParsedArgs& args) {
  ParamSet params = default_params();
  try {
    if (const auto setting = args.get("setting")) pipeline::apply_setting(params, *setting);
    for (const auto& assignment : args.all("param")) params.set_from_assignment(assignment);
  } catch (const ParamError& e) {
    throw UsageError(e.what());
  }
  return params;
}

}  // namespace prime::cli
