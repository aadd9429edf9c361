#include "pipeline/forecaster.h"

#include "generator/coverage.h"
#include "pipeline/input_error.h"
#include "pipeline/sample_selection.h"

#include <algorithm>

namespace prime::pipeline {

#define PRIME_FORECASTER(name) ForecasterEntry forecaster_entry_##name();
#include "pipeline/forecasters/list.h"
#undef PRIME_FORECASTER

const std::vector<ForecasterEntry>& forecasters() {
  static const std::vector<ForecasterEntry> entries = {
#define PRIME_FORECASTER(name) forecaster_entry_##name(),
#include "pipeline/forecasters/list.h"
#undef PRIME_FORECASTER
  };
  return entries;
}

namespace {
std::string baseline_names() {
  std::vector<std::string> names;
  for (const auto& e : forecasters())
    if (e.baseline) names.push_back(e.name);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return out;
}
}  // namespace

const ForecasterEntry& find_forecaster(const std::string& name) {
  for (const auto& e : forecasters())
    if (e.name == name) return e;
  throw InputError("baselines", "no method '" + name + "' (known: " + baseline_names() + ")");
}

std::vector<std::string> method_list(const std::string& baselines) {
  std::vector<std::string> methods{"prime"};
  for (const std::string& m : split_list(baselines)) {
    const auto it = std::find_if(forecasters().begin(), forecasters().end(),
                                 [&](const ForecasterEntry& e) { return e.name == m && e.baseline; });
    if (it == forecasters().end()) throw InputError("baselines", "--baselines knows " + baseline_names() + ", got '" + m + "'");
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  return methods;
}

MethodSet::MethodSet(const std::vector<std::string>& names, const MethodModels& models, const std::string& imported_name)
    : names_(names), imported_name_(imported_name) {
  for (const auto& name : names) {
    if (methods_.count(name)) continue;
    methods_[name] = find_forecaster(name == imported_name_ ? "imported" : name).make(models);
  }
}

MethodSet::MethodSet(std::vector<std::pair<std::string, std::unique_ptr<Forecaster>>> methods) {
  for (auto& [name, forecaster] : methods) {
    if (methods_.count(name)) throw InputError("method", "method '" + name + "' given twice");
    names_.push_back(name);
    methods_[name] = std::move(forecaster);
  }
}

const Forecaster& MethodSet::at(const std::string& name) const {
  const auto it = methods_.find(name);
  if (it == methods_.end()) throw InputError("method", "method '" + name + "' is not part of this run");
  return *it->second;
}

Forecast to_benchmark_grid(const CandidateSet& set, const std::vector<std::size_t>& chosen,
                           const std::vector<double>& probabilities, std::size_t steps, double dt) {
  Forecast f;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    f.trajectories.push_back(positions_at_steps(set.feasible[chosen[i]], steps, dt));
    f.probabilities.push_back(probabilities[i]);
  }
  return f;
}

Forecast to_benchmark_grid(const Prediction& prediction, std::size_t steps, double dt) {
  Forecast f;
  for (const auto& t : prediction.trajectories) {
    f.trajectories.push_back(positions_at_steps(t.candidate, steps, dt));
    f.probabilities.push_back(t.probability);
  }
  return f;
}

}  // namespace prime::pipeline
