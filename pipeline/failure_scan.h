#pragma once
// The failure scan behind `prime render --failures` and the web's failure browser: one
// metric per sample of a dataset walk, worst first.
#include "pipeline/forecaster.h"
#include "pipeline/sample_selection.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace prime::pipeline {

struct FailureMetric {
  std::string name;
  std::size_t k = 0;  // 0: no method needed (the generator's oracle, or its fallback)
  enum Kind { Ade, Fde, Miss, Fallback } kind = Fde;
  std::string doc;
};
// minADE1/minFDE1/MR1/minADE6/minFDE6/MR6 (PRIME's K trajectories), oracleADE/oracleFDE
// (the generator's best feasible candidate), fallback (1 where no candidate is feasible, so
// PRIME falls back to constant velocity: exactly the samples `prime eval` counts).
const std::vector<FailureMetric>& failure_metrics();
// InputError("metric") listing the known names.
const FailureMetric& find_failure_metric(const std::string& name);

struct FailureRow {
  std::string scene, target;
  std::size_t t0 = 0;
  double value = 0.0;
  std::size_t feasible = 0;
};

struct FailureScan {
  std::vector<FailureRow> rows;  // worst (largest value) first; ties keep the walk's order
  std::size_t skipped = 0;       // samples without a value (no candidate, no ground truth)
  DatasetWalk walk;
};

struct FailureScanHooks {
  std::function<bool()> stop;                              // polled between samples; true ends the scan
  std::function<void(const FailureRow* row)> on_sample;    // after each sample (row null: skipped)
  std::function<void()> on_scene;                          // after each selected scene
};

// `prime` (a PRIME forecaster) is needed for the metrics with k > 0 (InputError otherwise).
FailureScan scan_failures(const io::DatasetIndex& index, const SampleFilter& filter, const RunSettings& settings,
                          const FailureMetric& metric, const Forecaster* prime, const FailureScanHooks& hooks = {});

}  // namespace prime::pipeline
