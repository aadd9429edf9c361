#pragma once
// Binds declared tunables to the fields of a settings struct, so each tunable is written
// down once: name, range, step, unit and doc here, the default as the field's initialiser.
// The spec list (for CLI, API, sliders) and the struct filled from a ParamSet both come
// from the same table.
#include "params/param_spec.h"

#include <cmath>
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

namespace prime {

template <class Settings>
struct ParamBinding {
  std::string name;
  std::variant<double Settings::*, bool Settings::*, std::size_t Settings::*> field;
  double min = 0.0, max = 0.0, step = 0.0;
  std::string unit;  // "bool" is implied for bool fields
  std::string doc;
};

template <class Settings>
double bound_value(const Settings& s, const ParamBinding<Settings>& b) {
  return std::visit([&](auto member) { return static_cast<double>(s.*member); }, b.field);
}

template <class Settings>
std::vector<ParamSpec> specs_of(const std::vector<ParamBinding<Settings>>& bindings) {
  const Settings defaults{};
  std::vector<ParamSpec> specs;
  for (const auto& b : bindings) {
    const bool is_bool = std::holds_alternative<bool Settings::*>(b.field);
    specs.push_back({b.name, bound_value(defaults, b), is_bool ? 0.0 : b.min, is_bool ? 1.0 : b.max,
                     is_bool ? 1.0 : b.step, is_bool ? "bool" : b.unit, b.doc,
                     std::holds_alternative<std::size_t Settings::*>(b.field)});
  }
  return specs;
}

template <class Settings>
Settings settings_from(const ParamSet& params, const std::vector<ParamBinding<Settings>>& bindings) {
  Settings s{};
  for (const auto& b : bindings) {
    const double v = params.get(b.name);
    std::visit(
        [&](auto member) {
          using Field = std::remove_reference_t<decltype(s.*member)>;
          if constexpr (std::is_same_v<Field, bool>) s.*member = v != 0.0;
          else if constexpr (std::is_same_v<Field, std::size_t>) s.*member = static_cast<std::size_t>(std::llround(v));
          else s.*member = v;
        },
        b.field);
  }
  return s;
}

}  // namespace prime
