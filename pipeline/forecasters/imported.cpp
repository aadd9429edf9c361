// Another model's predictions, read from the exchange form or an AV2 submission: looked up
// by (scene, target, t0), or by (scenario, track) for a submission, whose one forecast per
// track is for the scenario's official current step. A sample without one is scored as
// constant velocity and counted.
#include "baselines/baselines.h"
#include "pipeline/forecaster.h"
#include "pipeline/input_error.h"
#include "pipeline/sample_selection.h"

namespace prime::pipeline {

namespace {
class ImportedForecaster : public Forecaster {
 public:
  explicit ImportedForecaster(const std::map<std::string, Forecast>& predictions) : predictions_(predictions) {}
  MethodForecast predict(const ForecastInput& in) const override {
    auto it = predictions_.find(sample_key(in.scene.id, in.sample.target_id, in.sample.t0));
    if (it == predictions_.end()) it = predictions_.find(in.scene.id + "/" + in.sample.target_id + "/*");
    if (it == predictions_.end())
      return {constant_velocity_forecast(in.state, in.sample.future_steps, in.scene.dt), false, true};
    return {it->second};
  }

 private:
  const std::map<std::string, Forecast>& predictions_;
};
}  // namespace

ForecasterEntry forecaster_entry_imported() {
  return {"imported", "another model's predictions (exchange form or AV2 submission), through the same metrics", false,
          "predictions to import", [](const MethodModels& m) -> std::unique_ptr<Forecaster> {
            if (!m.imported) throw InputError("import", "no predictions were imported");
            return std::make_unique<ImportedForecaster>(*m.imported);
          }};
}

}  // namespace prime::pipeline
