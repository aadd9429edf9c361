// Constant velocity from the Kalman state at t0 (Argoverse's CV baseline).
#include "baselines/baselines.h"
#include "pipeline/forecaster.h"

namespace prime::pipeline {

namespace {
class ConstantVelocityForecaster : public Forecaster {
 public:
  MethodForecast predict(const ForecastInput& in) const override {
    return {constant_velocity_forecast(in.state, in.sample.future_steps, in.scene.dt)};
  }
};
}  // namespace

ForecasterEntry forecaster_entry_cv() {
  return {"cv", "constant velocity from the same Kalman state (Argoverse's CV baseline)", true, "",
          [](const MethodModels&) -> std::unique_ptr<Forecaster> { return std::make_unique<ConstantVelocityForecaster>(); }};
}

}  // namespace prime::pipeline
