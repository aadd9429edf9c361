#include "params/param_spec.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace prime {

namespace {
std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

ParamSet::ParamSet(std::vector<ParamSpec> specs) : specs_(std::move(specs)) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const ParamSpec& s = specs_[i];
    if (!index_.emplace(s.name, i).second) throw ParamError("parameter declared twice: " + s.name);
    if (!(s.min <= s.default_value && s.default_value <= s.max))
      throw ParamError("parameter " + s.name + ": default outside its range");
    values_.push_back(s.default_value);
  }
}

const ParamSpec& ParamSet::spec(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) {
    std::string known;
    for (const auto& s : specs_) known += (known.empty() ? "" : ", ") + s.name;
    throw ParamError("unknown parameter '" + name + "' (known: " + known + ")");
  }
  return specs_[it->second];
}

double ParamSet::get(const std::string& name) const { return values_[index_.at(spec(name).name)]; }

void ParamSet::set(const std::string& name, double value) {
  const ParamSpec& s = spec(name);
  if (!std::isfinite(value) || value < s.min || value > s.max)
    throw ParamError("parameter " + name + " = " + format_number(value) + " is outside [" +
                     format_number(s.min) + ", " + format_number(s.max) + "] " + s.unit);
  if (s.integer && value != std::round(value))
    throw ParamError("parameter " + name + " = " + format_number(value) + " must be a whole number (" + s.unit + ")");
  values_[index_.at(name)] = value;
}

void ParamSet::set_from_assignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ParamError("expected name=value, got '" + assignment + "'");
  const std::string name = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const ParamSpec& s = spec(name);
  double value = 0.0;
  if (s.unit == "bool" && (text == "true" || text == "false")) {
    value = text == "true" ? 1.0 : 0.0;
  } else {
    const char* first = text.data();
    const char* last = first + text.size();
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || text.empty())
      throw ParamError("parameter " + name + ": expected a number, got '" + text + "'");
  }
  set(name, value);
}

bool ParamSet::is_default(const std::string& name) const { return get(name) == spec(name).default_value; }

}  // namespace prime
