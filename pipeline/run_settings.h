#pragma once
// The settings of one run, read once from the declared tunables, and the one function that
// applies a benchmark setting (av1, av2, interaction...) to them.
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"
#include "params/param_spec.h"
#include "scene/samples.h"

#include <string>
#include <vector>

namespace prime::pipeline {

struct RunSettings {
  SampleSettings samples;
  GeneratorSettings generator;
  PredictSettings predict;
  MetricSettings metrics;
  static RunSettings from(const ParamSet& params);
};

// The benchmark settings SampleSettings::preset knows, in the order a help text lists them.
const std::vector<std::string>& setting_names();
// Sets the observed and predicted horizons of `name` (SampleSettings::preset). Every front
// end applies a setting through this; InputError("setting") for an unknown name.
void apply_setting(ParamSet& params, const std::string& name);

}  // namespace prime::pipeline
