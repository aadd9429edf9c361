#include "param_args.h"

#include "pipeline/run_settings.h"

#include <set>

namespace prime::cli {

std::vector<OptionSpec> param_options() {
  std::set<std::string> groups;
  const auto specs = all_param_specs();
  for (const auto& s : specs) groups.insert(s.name.substr(0, s.name.find('.')));
  std::string group_list;
  for (const auto& g : groups) group_list += (group_list.empty() ? "" : ", ") + g + ".*";
  return {
      choice("setting", pipeline::setting_names(),
             "benchmark horizon: av1 = 2 s + 3 s (default), av2 = 5 s + 6 s, interaction = 1 s + 3 s"),
      param_option(specs, "set a declared tunable, checked against its range: one of the " +
                              std::to_string(specs.size()) + " in " + group_list + " (`prime params` lists them)"),
  };
}

std::vector<OptionSpec> with_params(std::vector<OptionSpec> options) {
  for (auto& o : param_options()) options.push_back(o);
  return options;
}

OptionSpec tunable(std::string option, const std::string& tunable_name) {
  return tunable(std::move(option), default_params().spec(tunable_name));
}

ParamSet params_from_args(const ParsedArgs& args) {
  ParamSet params = default_params();
  try {
    if (const auto setting = args.get("setting")) pipeline::apply_setting(params, *setting);
    for (const auto& assignment : args.all("param")) params.set_from_assignment(assignment);
    for (const auto& [option, name] : args.tunables_given()) params.set(name, *args.get_number(option));
  } catch (const ParamError& e) {
    throw UsageError(e.what());
  }
  return params;
}

}  // namespace prime::cli
