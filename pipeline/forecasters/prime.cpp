// PRIME: the generator's feasible candidates scored by the learned evaluator, K picked by
// select_modes (the probability-mass cover, or greedy NMS). With no feasible candidate it
// falls back to constant velocity (counted).
#include "baselines/baselines.h"
#include "evaluator/evaluator.h"
#include "pipeline/forecaster.h"
#include "pipeline/input_error.h"

namespace prime::pipeline {

namespace {
class PrimeForecaster : public Forecaster {
 public:
  PrimeForecaster(const Evaluator& model, std::mutex* mutex) : model_(model), mutex_(mutex) {}
  MethodForecast predict(const ForecastInput& in) const override {
    if (in.candidates.feasible.empty())
      return {constant_velocity_forecast(in.state, in.sample.future_steps, in.scene.dt), true};
    std::unique_lock<std::mutex> lock;
    if (mutex_) lock = std::unique_lock(*mutex_);
    const Prediction p = model_.predict(in.scene, in.sample, in.candidates, in.settings.predict);
    if (lock) lock.unlock();
    return {to_benchmark_grid(p, in.sample.future_steps, in.scene.dt)};
  }

 private:
  const Evaluator& model_;
  std::mutex* mutex_;
};
}  // namespace

ForecasterEntry forecaster_entry_prime() {
  return {"prime", "the generator's candidates scored by the learned evaluator, K picked by the probability-mass cover (predict.cover_mass; 0: greedy NMS)", false,
          "the learned evaluator", [](const MethodModels& m) -> std::unique_ptr<Forecaster> {
            if (!m.prime) throw InputError("model", "prime needs the learned evaluator, and no model is loaded");
            return std::make_unique<PrimeForecaster>(*m.prime, m.prime_mutex);
          }};
}

}  // namespace prime::pipeline
