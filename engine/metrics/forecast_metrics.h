#pragma once
// The Argoverse motion-forecasting metrics, computed as the official evaluation code does
// (argoverse-api eval_forecasting, av2-api motion_forecasting eval), for any model's output.
#include "geometry/polyline.h"
#include "params/param_spec.h"

#include <optional>
#include <stdexcept>
#include <vector>

namespace prime {

class MetricsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// One forecast: trajectories over the horizon (same length as the ground truth), and one
// probability each (may be empty: no probabilities).
struct Forecast {
  std::vector<Polyline> trajectories;
  std::vector<double> probabilities;
};

struct MetricSettings {
  double miss_threshold_m = 2.0;   // MR: best endpoint farther than this
  double probability_floor = 0.05; // LOW_PROB_THRESHOLD_FOR_METRICS of argoverse-api
  double probability_tolerance = 1e-3;  // how far from 1 the given probabilities may sum
  double infeasible_curvature = 1.0 / 3.0;

  static std::vector<ParamSpec> param_specs();
  static MetricSettings from(const ParamSet& params);
};

struct SampleMetrics {
  std::size_t k_used = 0;   // min(K, number of trajectories)
  std::size_t best = 0;     // index into the forecast's trajectories of the best one
  double min_ade = 0, min_fde = 0;
  bool miss = false;
  // Only with probabilities: p_* add min(-log p_best, -log floor); brier adds (1 - p_best)^2.
  std::optional<double> p_min_ade, p_min_fde, brier_min_fde, best_probability;
};

// Follows argoverse-api: with probabilities the K most likely trajectories are kept
// (stable order on ties) and their probabilities renormalised over those K; without, the
// first K. "Best" is the smallest endpoint error, the first one on ties. Throws
// MetricsError for an empty forecast, length mismatches, non-finite points, probabilities
// that are negative, not one per trajectory, or whose sum differs from 1 by more than
// the tolerance.
SampleMetrics forecast_metrics(const Forecast& forecast, const Polyline& ground_truth, std::size_t k,
                               const MetricSettings& settings = {});

// Means over samples, as the official tables report them; MR is a fraction.
struct MetricTotals {
  std::size_t samples = 0;
  double min_ade = 0, min_fde = 0, miss_rate = 0;
  double p_min_ade = 0, p_min_fde = 0, brier_min_fde = 0;  // over samples with probabilities
  std::size_t with_probabilities = 0;
  void add(const SampleMetrics& m);
  MetricTotals mean() const;  // sums -> means
};

// Largest |curvature| of the cubic spline (not-a-knot ends) through the points, parametrised by
// chord length (curvature is a property of the path, not of the speed along it), at every point;
// a point within 1e-3 m of the previous one kept (a vehicle standing still) is left out.
double max_spline_curvature(const Polyline& trajectory);
bool is_infeasible(const Polyline& trajectory, const MetricSettings& settings = {});

}  // namespace prime
