#include "metrics/forecast_metrics.h"
#include "params/param_binding.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace prime {

namespace {
std::vector<ParamBinding<MetricSettings>> metric_bindings() {
  using S = MetricSettings;
  return {
      {"metrics.miss_threshold_m", &S::miss_threshold_m, 0.1, 10.0, 0.1, "m", "Miss rate: best endpoint farther than this from the truth"},
      {"metrics.probability_floor", &S::probability_floor, 0.001, 1.0, 0.001, "prob", "p-minADE/p-minFDE add min(-log p, -log floor), as argoverse-api"},
      {"metrics.infeasible_curvature", &S::infeasible_curvature, 0.01, 2.0, 0.01, "1/m", "A predicted trajectory is infeasible where its spline curvature exceeds this"},
  };
}
}  // namespace

std::vector<ParamSpec> MetricSettings::param_specs() { return specs_of(metric_bindings()); }
MetricSettings MetricSettings::from(const ParamSet& params) { return settings_from(params, metric_bindings()); }

namespace {
double ade(const Polyline& a, const Polyline& b) {
  double total = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) total += (a[i] - b[i]).norm();
  return total / static_cast<double>(a.size());
}
double fde(const Polyline& a, const Polyline& b) { return (a.back() - b.back()).norm(); }
bool finite(const Polyline& p) {
  return std::all_of(p.begin(), p.end(), [](const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); });
}
}  // namespace

SampleMetrics forecast_metrics(const Forecast& forecast, const Polyline& gt, std::size_t k, const MetricSettings& settings) {
  const std::size_t n = forecast.trajectories.size();
  if (n == 0) throw MetricsError("forecast has no trajectory");
  if (k == 0) throw MetricsError("K must be at least 1");
  if (gt.empty() || !finite(gt)) throw MetricsError("ground truth is empty or not finite");
  for (std::size_t i = 0; i < n; ++i) {
    if (forecast.trajectories[i].size() != gt.size())
      throw MetricsError("trajectory " + std::to_string(i) + " has " + std::to_string(forecast.trajectories[i].size()) +
                         " points, the ground truth " + std::to_string(gt.size()));
    if (!finite(forecast.trajectories[i])) throw MetricsError("trajectory " + std::to_string(i) + " has a non-finite point");
  }
  const bool with_p = !forecast.probabilities.empty();
  if (with_p) {
    if (forecast.probabilities.size() != n)
      throw MetricsError("expected one probability per trajectory (" + std::to_string(n) + "), got " +
                         std::to_string(forecast.probabilities.size()));
    double sum = 0.0;
    for (double p : forecast.probabilities) {
      if (!std::isfinite(p) || p < 0.0) throw MetricsError("probabilities must be finite and non-negative");
      sum += p;
    }
    if (std::abs(sum - 1.0) > settings.probability_tolerance)
      throw MetricsError("probabilities sum to " + std::to_string(sum) + ", expected 1");
  }

  // Which K trajectories count: the most likely (stable on ties), or the first K.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (with_p)
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return forecast.probabilities[a] > forecast.probabilities[b]; });
  SampleMetrics m;
  m.k_used = std::min(k, n);
  order.resize(m.k_used);
  double pruned_sum = 0.0;
  if (with_p)
    for (std::size_t i : order) pruned_sum += forecast.probabilities[i];

  double best_fde = 1e300;
  for (std::size_t i : order) {
    const double f = fde(forecast.trajectories[i], gt);
    if (f < best_fde) {  // strict: the first of equal endpoints wins, as np.argmin
      best_fde = f;
      m.best = i;
    }
  }
  m.min_fde = best_fde;
  m.min_ade = ade(forecast.trajectories[m.best], gt);
  m.miss = m.min_fde > settings.miss_threshold_m;
  if (with_p) {
    const double p = pruned_sum > 0.0 ? forecast.probabilities[m.best] / pruned_sum : 0.0;
    const double log_penalty = std::min(p > 0.0 ? -std::log(p) : 1e300, -std::log(settings.probability_floor));
    m.best_probability = p;
    m.p_min_ade = m.min_ade + log_penalty;
    m.p_min_fde = m.min_fde + log_penalty;
    m.brier_min_fde = m.min_fde + (1.0 - p) * (1.0 - p);
  }
  return m;
}

void MetricTotals::add(const SampleMetrics& m) {
  ++samples;
  min_ade += m.min_ade;
  min_fde += m.min_fde;
  miss_rate += m.miss ? 1.0 : 0.0;
  if (m.p_min_ade) {
    ++with_probabilities;
    p_min_ade += *m.p_min_ade;
    p_min_fde += *m.p_min_fde;
    brier_min_fde += *m.brier_min_fde;
  }
}

MetricTotals MetricTotals::mean() const {
  MetricTotals out = *this;
  const double n = samples > 0 ? static_cast<double>(samples) : 1.0;
  const double np = with_probabilities > 0 ? static_cast<double>(with_probabilities) : 1.0;
  out.min_ade /= n;
  out.min_fde /= n;
  out.miss_rate /= n;
  out.p_min_ade /= np;
  out.p_min_fde /= np;
  out.brier_min_fde /= np;
  return out;
}

double max_spline_curvature(const Polyline& trajectory) {
  // The path: a point within 1e-3 m of the last one kept adds none (a car standing still).
  Polyline pts;
  for (const Vec2& p : trajectory)
    if (pts.empty() || (p - pts.back()).norm() >= 1e-3) pts.push_back(p);
  const std::size_t n = pts.size();
  if (n < 3) return 0.0;
  // Cubic spline per coordinate over the chord-length knots t_i (t_{i+1} - t_i = h_i, the
  // distance between the points) with not-a-knot ends (scipy's CubicSpline default, given
  // those knots): rows h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} =
  // 6 (slope_i - slope_{i-1}), end rows h_1 (M_1 - M_0) = h_0 (M_2 - M_1) (continuous third
  // derivative at the second knot) and the like at the end. Parametrised by index (time)
  // instead, a car pulling away from rest, its steps growing as t^2, reads several times its
  // path's curvature at the first knot on any bend, however small the steps.
  // Natural ends (M = 0) would bend the curve wrongly near both ends: +27 % on a circle.
  const auto N = static_cast<Eigen::Index>(n);
  std::vector<double> h(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = (pts[i + 1] - pts[i]).norm();
  auto slope = [&](std::size_t i) -> Vec2 { return (pts[i + 1] - pts[i]) / h[i]; };
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(N, 2);
  A(0, 0) = -h[1], A(0, 1) = h[0] + h[1], A(0, 2) = -h[0];
  A(N - 1, N - 3) = -h[n - 2], A(N - 1, N - 2) = h[n - 3] + h[n - 2], A(N - 1, N - 1) = -h[n - 3];
  for (Eigen::Index i = 1; i + 1 < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    A(i, i - 1) = h[k - 1], A(i, i) = 2.0 * (h[k - 1] + h[k]), A(i, i + 1) = h[k];
    rhs.row(i) = 6.0 * (slope(k) - slope(k - 1)).transpose();
  }
  if (n == 3) {  // not-a-knot on three points: one parabola through all
    A.row(0) << 1.0, -1.0, 0.0;
    A.row(2) << 0.0, -1.0, 1.0;
  }
  const Eigen::MatrixXd M = A.partialPivLu().solve(rhs);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    // First derivative at knot i from the segment starting there (or ending, at the last).
    const auto r = static_cast<Eigen::Index>(i);
    Vec2 d1;
    if (i + 1 < n) d1 = slope(i) - h[i] * (2.0 * M.row(r) + M.row(r + 1)).transpose() / 6.0;
    else d1 = slope(i - 1) + h[i - 1] * (M.row(r - 1) + 2.0 * M.row(r)).transpose() / 6.0;
    const double speed = d1.norm();
    if (!(speed > 1e-6)) continue;
    worst = std::max(worst, std::abs(d1.x() * M(r, 1) - d1.y() * M(r, 0)) / (speed * speed * speed));
  }
  return worst;
}

bool is_infeasible(const Polyline& trajectory, const MetricSettings& settings) {
  return max_spline_curvature(trajectory) > settings.infeasible_curvature;
}

}  // namespace prime
