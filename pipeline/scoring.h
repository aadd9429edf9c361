#pragma once
// Scoring forecasts against the truth, per sample and over a run. Every front end scores
// through these, so the same sample gives the same numbers in `prime eval`, the
// experiments and the web API. Reports are always computed from per-sample records in
// sample order, so one run and a merge of its shards give the same numbers.
#include "pipeline/exchange_form.h"
#include "pipeline/forecaster.h"
#include "pipeline/sample_selection.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace prime::pipeline {

// One forecast against the truth at K = 1 and K = 6, and its trajectories that fail the
// spline-curvature audit. Throws MetricsError for a malformed forecast.
struct ForecastScore {
  SampleMetrics k1, k6;
  std::size_t trajectories = 0, infeasible = 0;
};
ForecastScore score_forecast(const Forecast& forecast, const Polyline& truth, const MetricSettings& settings);

// Every method of `methods` on one sample. The record holds per method every quantity the
// report averages (minADE/minFDE/MR at K=1 and 6, p- and brier- terms, best index,
// infeasible trajectories), the generator's oracle, the sample's source and which methods
// fell back to CV. A sample without ground truth (an AV2 test scenario) is still predicted
// but its record says {"scored": false, "metrics": "no ground truth"}; a method that throws
// gives {"scored": false, "failed": "METHOD: why"} (the other methods of that sample are not
// scored either, so every method is averaged over the same samples). Imported predictions
// that are malformed (probabilities not summing to 1...) throw std::runtime_error naming the
// sample: the input file is wrong. forecasts, when given, receives each method's forecast.
nlohmann::json evaluate_sample(const Scene& scene, const PredictionSample& sample, std::size_t index, const MethodSet& methods,
                               const RunSettings& settings, std::map<std::string, Forecast>* forecasts = nullptr);

// The report over records (in the given order): {"samples", "oracle_MR",
// "prime_fallbacks_to_cv", "fallbacks_to_cv": {METHOD: {"real": n, "synthetic": n}},
// "imported_missing", "samples_without_full_truth", "samples_failed": [{scene, target, t0,
// reason}], "methods": {NAME: {minADE1, minFDE1, MR1, minADE6, minFDE6, p_minADE6,
// p_minFDE6, brier_minFDE6, MR6, infeasible}}, "by_source": {"real"|"synthetic":
// {"samples", "oracle_MR", "methods"}}, "by_dataset": {dataset_source(): the same},
// "by_family": {dataset_family() of those: the same, a dataset's sources pooled},
// "by_speed": {speed_band_label(): the same, over the samples whose target's estimated
// speed at t0 ("initial_speed_mps" in the record) falls in that band; bands without
// samples left out}} with rates as fractions. Throws std::runtime_error naming the record
// for a malformed one.
nlohmann::json summarize_records(const std::vector<nlohmann::json>& records, const std::vector<std::string>& methods);

}  // namespace prime::pipeline
