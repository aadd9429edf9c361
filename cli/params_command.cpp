// prime params: every declared tunable with its default, range, step, unit and doc.
#include "commands.h"
#include "pipeline/param_catalog.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace prime::cli {

namespace {
int list_params(const ParsedArgs& args) {
  const auto specs = all_param_specs();
  if (args.has("json")) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& s : specs)
      list.push_back({{"name", s.name}, {"default", s.default_value}, {"min", s.min}, {"max", s.max},
                      {"step", s.step}, {"unit", s.unit}, {"doc", s.doc}});
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  std::printf("%-30s %9s %9s %9s %7s %-6s %s\n", "name", "default", "min", "max", "step", "unit", "doc");
  for (const auto& s : specs)
    std::printf("%-30s %9g %9g %9g %7g %-6s %s\n", s.name.c_str(), s.default_value, s.min, s.max, s.step,
                s.unit.c_str(), s.doc.c_str());
  return 0;
}
}  // namespace

std::vector<CommandSpec> params_commands() {
  return {{"params", "list every declared tunable (name, default, range, step, unit, doc)",
           {flag("json", "print one JSON list")}, list_params}};
}

}  // namespace prime::cli
