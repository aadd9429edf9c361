// The learned regressor (learning only): an LSTM over the history plus the reference
// paths regressing K trajectories with a probability head.
#include "baselines/regressor.h"
#include "pipeline/forecaster.h"
#include "pipeline/input_error.h"

namespace prime::pipeline {

namespace {
class RegressorForecaster : public Forecaster {
 public:
  explicit RegressorForecaster(const Regressor& model) : model_(model) {}
  MethodForecast predict(const ForecastInput& in) const override {
    return {model_.predict(in.scene, in.sample, in.candidates)};
  }

 private:
  const Regressor& model_;
};
}  // namespace

ForecasterEntry forecaster_entry_regressor() {
  return {"regressor", "learning only: LSTM encoder of the history plus the reference paths, K regressed trajectories", true,
          "the regressor's model file", [](const MethodModels& m) -> std::unique_ptr<Forecaster> {
            if (!m.regressor) throw InputError("regressor", "regressor needs its model file, and none is loaded");
            return std::make_unique<RegressorForecaster>(*m.regressor);
          }};
}

}  // namespace prime::pipeline
