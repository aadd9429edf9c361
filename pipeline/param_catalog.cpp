#include "pipeline/param_catalog.h"

#include "baselines/nearest_neighbour.h"
#include "baselines/regressor.h"
#include "estimation/state_estimate.h"
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "generator/path_search.h"
#include "metrics/forecast_metrics.h"
#include "scene/samples.h"

namespace prime {

std::vector<ParamSpec> all_param_specs() {
  std::vector<ParamSpec> all;
  auto add = [&](std::vector<ParamSpec> group) {
    all.insert(all.end(), std::make_move_iterator(group.begin()), std::make_move_iterator(group.end()));
  };
  add(SampleSettings::param_specs());
  add(KalmanSettings::param_specs());
  add(PathSearchSettings::param_specs());
  add(SamplingSettings::param_specs());
  add(ConstraintSettings::param_specs());
  add(MetricSettings::param_specs());
  add(EvaluatorSettings::param_specs());
  add(RegressorSettings::param_specs());
  add(NearestNeighbourSettings::param_specs());
  return all;
}

}  // namespace prime
