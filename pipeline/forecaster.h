#pragma once
// A forecasting method: K trajectories with probabilities for one sample, on the benchmark's
// time grid (positions at t0+1 .. t0+T_F of the scene's steps). PRIME, the baselines and
// imported predictions are all Forecasters, listed in one registry (forecasters/list.h), so
// `prime eval --baselines`, the experiments and the web API name the same methods.
//
// Adding a method: a new file forecasters/NAME.cpp that defines
//   ForecasterEntry forecaster_entry_NAME();
// and one line PRIME_FORECASTER(NAME) in forecasters/list.h.
#include "estimation/state_estimate.h"
#include "evaluator/prediction.h"
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/run_settings.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace prime {
class Evaluator;
class Regressor;
class NearestNeighbourLibrary;
}  // namespace prime

namespace prime::pipeline {

// What every method sees for one sample: the generator's candidate set and the target's
// estimated state are computed once and shared.
struct ForecastInput {
  const Scene& scene;
  const PredictionSample& sample;
  const CandidateSet& candidates;
  const TargetState& state;  // the Kalman estimate at t0 (the constant-velocity start)
  const RunSettings& settings;
};

struct MethodForecast {
  Forecast forecast;
  bool fell_back_to_cv = false;  // the method had nothing (no feasible candidate): CV stands in
  bool missing = false;          // imported predictions without this sample (scored as CV)
};

class Forecaster {
 public:
  virtual ~Forecaster() = default;
  // Throws when the method cannot serve the sample (a horizon its model was not trained
  // for...): the run reports the sample as failed and goes on.
  virtual MethodForecast predict(const ForecastInput& input) const = 0;
};

// The loaded models a method may need; each is loaded once by the front end and shared.
struct MethodModels {
  const Evaluator* prime = nullptr;
  std::mutex* prime_mutex = nullptr;  // when set, calls into the network are serialised
  const Regressor* regressor = nullptr;
  const NearestNeighbourLibrary* nn = nullptr;
  const std::map<std::string, Forecast>* imported = nullptr;  // by sample_key, or "scene/track/*"
};

struct ForecasterEntry {
  std::string name;
  std::string doc;
  bool baseline = true;  // selectable by --baselines (PRIME always runs; imported comes by --import)
  std::string needs;     // what make() needs, for messages: "" or "the learned evaluator"...
  // Throws InputError when a needed model is absent.
  std::unique_ptr<Forecaster> (*make)(const MethodModels& models) = nullptr;
};

// Every method, in the registry's order.
const std::vector<ForecasterEntry>& forecasters();
// InputError("baselines") listing the known names.
const ForecasterEntry& find_forecaster(const std::string& name);

// "prime" first, then the comma-separated baselines (default cv,ranker), each once.
// InputError("baselines") for a name that is not a baseline of the registry.
std::vector<std::string> method_list(const std::string& baselines);

// The methods of a run, made once: name -> forecaster. `imported_name` is the name the
// imported predictions go by (the entry "imported" otherwise).
class MethodSet {
 public:
  MethodSet(const std::vector<std::string>& names, const MethodModels& models, const std::string& imported_name = "imported");
  // Forecasters given directly, in this order (a method outside the registry: tests, tools).
  explicit MethodSet(std::vector<std::pair<std::string, std::unique_ptr<Forecaster>>> methods);
  const std::vector<std::string>& names() const { return names_; }
  const Forecaster& at(const std::string& name) const;
  bool imports(const std::string& name) const { return name == imported_name_; }

 private:
  std::vector<std::string> names_;
  std::string imported_name_;
  std::map<std::string, std::unique_ptr<Forecaster>> methods_;
};

// The benchmark's grid: positions at t0+1 .. t0+steps, dt apart, of each chosen candidate
// (whatever step sampling.dt gave the generator), with its probability.
Forecast to_benchmark_grid(const CandidateSet& set, const std::vector<std::size_t>& chosen,
                           const std::vector<double>& probabilities, std::size_t steps, double dt);
Forecast to_benchmark_grid(const Prediction& prediction, std::size_t steps, double dt);

}  // namespace prime::pipeline
