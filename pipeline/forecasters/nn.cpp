// NN+map: the nearest examples of a library of other scenes' samples, carried along this
// sample's reference paths.
#include "baselines/nearest_neighbour.h"
#include "pipeline/forecaster.h"
#include "pipeline/input_error.h"

namespace prime::pipeline {

namespace {
class NearestNeighbourForecaster : public Forecaster {
 public:
  explicit NearestNeighbourForecaster(const NearestNeighbourLibrary& library) : library_(library) {}
  MethodForecast predict(const ForecastInput& in) const override {
    return {library_.predict(in.scene, in.sample, in.candidates, in.settings.predict.k)};
  }

 private:
  const NearestNeighbourLibrary& library_;
};
}  // namespace

ForecasterEntry forecaster_entry_nn() {
  return {"nn", "NN+map: nearest examples of the scenes a run does not evaluate, along this sample's paths", true,
          "a library of other scenes", [](const MethodModels& m) -> std::unique_ptr<Forecaster> {
            if (!m.nn) throw InputError("baselines", "nn needs a library of the scenes a run does not evaluate");
            return std::make_unique<NearestNeighbourForecaster>(*m.nn);
          }};
}

}  // namespace prime::pipeline
