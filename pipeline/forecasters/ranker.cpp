// The generator's candidates ranked by closeness to the constant-speed lane-following
// candidate: no learning. With no feasible candidate it falls back to constant velocity.
#include "baselines/baselines.h"
#include "pipeline/forecaster.h"

namespace prime::pipeline {

namespace {
class RankerForecaster : public Forecaster {
 public:
  MethodForecast predict(const ForecastInput& in) const override {
    if (in.candidates.feasible.empty())
      return {constant_velocity_forecast(in.state, in.sample.future_steps, in.scene.dt), true};
    const RankedCandidates r =
        rank_by_lane_following(in.candidates, in.settings.predict.k, in.settings.predict.nms_threshold_m);
    return {to_benchmark_grid(in.candidates, r.chosen, r.probabilities, in.sample.future_steps, in.scene.dt)};
  }
};
}  // namespace

ForecasterEntry forecaster_entry_ranker() {
  return {"ranker", "the generator's candidates ranked by closeness to the lane-following candidate: no learning", true, "",
          [](const MethodModels&) -> std::unique_ptr<Forecaster> { return std::make_unique<RankerForecaster>(); }};
}

}  // namespace prime::pipeline
