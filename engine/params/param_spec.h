#pragma once
// Every tunable of the engine is declared once, here in this form, with its default, range,
// step, unit and a one-line doc. The CLI flags, the JSON API and the web sliders are all
// generated from these declarations; nothing else hard-codes a tunable.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace prime {

struct ParamSpec {
  std::string name;  // "group.name", e.g. "sample.history_s"
  double default_value = 0.0;
  double min = 0.0;
  double max = 0.0;
  double step = 0.0;   // slider granularity; 1 for integers and switches
  std::string unit;    // "s", "m", "m/s", "count", "bool"...
  std::string doc;
  // Counts (a std::size_t field): a value must be whole, so 2.5 offsets is refused, not rounded.
  bool integer = false;
};

class ParamError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Values for a list of declared parameters, every one starting at its default.
class ParamSet {
 public:
  explicit ParamSet(std::vector<ParamSpec> specs);

  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec& spec(const std::string& name) const;  // throws ParamError if unknown
  double get(const std::string& name) const;
  bool get_bool(const std::string& name) const { return get(name) != 0.0; }
  // Throws ParamError naming the parameter and its declared range when the name is
  // unknown, the value is not finite, or it lies outside [min, max].
  void set(const std::string& name, double value);
  // Parses "name=value" as given on the command line.
  void set_from_assignment(const std::string& assignment);
  bool is_default(const std::string& name) const;

 private:
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::size_t> index_;
  std::vector<double> values_;
};

}  // namespace prime
