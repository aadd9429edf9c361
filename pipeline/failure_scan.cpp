#include "pipeline/failure_scan.h"

#include "generator/coverage.h"

#include <algorithm>

namespace prime::pipeline {

const std::vector<FailureMetric>& failure_metrics() {
  static const std::vector<FailureMetric> choices = {
      {"minADE1", 1, FailureMetric::Ade, "PRIME's most likely trajectory: mean distance to the truth"},
      {"minFDE1", 1, FailureMetric::Fde, "PRIME's most likely trajectory: endpoint distance"},
      {"MR1", 1, FailureMetric::Miss, "1 where PRIME's most likely endpoint misses"},
      {"minADE6", 6, FailureMetric::Ade, "PRIME's best of K: mean distance"},
      {"minFDE6", 6, FailureMetric::Fde, "PRIME's best of K: endpoint distance"},
      {"MR6", 6, FailureMetric::Miss, "1 where all of PRIME's K endpoints miss"},
      {"oracleADE", 0, FailureMetric::Ade, "the generator's best feasible candidate: mean distance"},
      {"oracleFDE", 0, FailureMetric::Fde, "the generator's best feasible candidate: endpoint distance"},
      {"fallback", 0, FailureMetric::Fallback, "1 where no candidate is feasible and PRIME falls back to CV"}};
  return choices;
}

const FailureMetric& find_failure_metric(const std::string& name) {
  for (const auto& c : failure_metrics())
    if (c.name == name) return c;
  std::string names;
  for (const auto& c : failure_metrics()) names += (names.empty() ? "" : ", ") + c.name;
  throw InputError("metric", "unknown metric '" + name + "' (known: " + names + ")");
}

FailureScan scan_failures(const io::DatasetIndex& index, const SampleFilter& filter, const RunSettings& settings,
                          const FailureMetric& metric, const Forecaster* prime, const FailureScanHooks& hooks) {
  if (metric.k > 0 && !prime)
    throw InputError("metric", metric.name + " needs the learned evaluator and no model is loaded; oracleFDE, oracleADE and "
                                             "fallback work without one");
  FailureScan scan;
  struct Stop {};
  const auto pick = [&](const SampleMetrics& m) {
    return metric.kind == FailureMetric::Ade ? m.min_ade : metric.kind == FailureMetric::Fde ? m.min_fde : (m.miss ? 1.0 : 0.0);
  };
  try {
    scan.walk = for_each_sample(
        index, filter, settings.samples,
        [&](const Scene& scene, const PredictionSample& sample, std::size_t) {
          if (hooks.stop && hooks.stop()) throw Stop{};
          const CandidateSet set = generate_candidates(scene, sample, settings.generator);
          std::optional<double> value;
          if (metric.kind == FailureMetric::Fallback) {
            value = set.feasible.empty() ? 1.0 : 0.0;
          } else if (metric.k == 0) {
            if (const auto o = oracle(set, scene, sample, settings.metrics.miss_threshold_m))
              value = metric.kind == FailureMetric::Ade ? o->ade : metric.kind == FailureMetric::Fde ? o->fde : (o->miss ? 1.0 : 0.0);
          } else if (const auto truth = ground_truth(scene, sample); truth && !set.feasible.empty()) {
            const TargetState& state = set.state;
            const MethodForecast f = prime->predict({scene, sample, set, state, settings});
            value = pick(forecast_metrics(f.forecast, *truth, metric.k, settings.metrics));
          }
          if (value) scan.rows.push_back({scene.id, sample.target_id, sample.t0, *value, set.feasible.size()});
          else ++scan.skipped;
          if (hooks.on_sample) hooks.on_sample(value ? &scan.rows.back() : nullptr);
        },
        "failures", hooks.on_scene);
  } catch (const Stop&) {
  }
  scan.skipped += scan.walk.samples_failed.size();
  std::stable_sort(scan.rows.begin(), scan.rows.end(), [](const FailureRow& a, const FailureRow& b) { return a.value > b.value; });
  return scan;
}

}  // namespace prime::pipeline
