#include "generator/feasibility.h"

#include "generator/candidates.h"

#include <cmath>
#include <vector>

namespace prime {

std::vector<ObstacleBox> static_obstacles(const Scene& scene, const PredictionSample& sample,
                                          const ConstraintSettings& c) {
  std::vector<ObstacleBox> boxes;
  for (const Track& t : scene.tracks) {
    if (t.id == sample.target_id || sample.t0 >= t.steps() || !t.valid[sample.t0]) continue;
    const bool is_static = t.type == AgentType::Static;
    const bool parked = c.parked_as_obstacles && is_vehicle(t.type) &&
                        t.valid_over(sample.first_step(), sample.t0) &&
                        t.max_displacement(sample.first_step(), sample.t0) < 0.3;
    if (!is_static && !parked) continue;
    const double heading = t.has_heading ? t.heading[sample.t0] : 0.0;
    const AgentSize size = t.size.value_or(is_static ? AgentSize{0.5, 0.5} : AgentSize{4.5, 1.9});
    boxes.push_back({t.position[sample.t0], std::cos(heading), std::sin(heading),
                     0.5 * size.length + c.obstacle_margin, 0.5 * size.width + c.obstacle_margin});
  }
  return boxes;
}

void spline_second_derivatives(const Vec2* p, std::size_t n, double* mx, double* my, double* cp) {
  if (n < 3) {
    for (std::size_t i = 0; i < n; ++i) mx[i] = my[i] = 0.0;
    return;
  }
  auto rx = [&](std::size_t i) { return 6.0 * (p[i + 1].x() - 2.0 * p[i].x() + p[i - 1].x()); };
  auto ry = [&](std::size_t i) { return 6.0 * (p[i + 1].y() - 2.0 * p[i].y() + p[i - 1].y()); };
  if (n == 3) {
    // One parabola through the three points: equal second derivatives.
    mx[0] = mx[1] = mx[2] = rx(1) / 6.0;
    my[0] = my[1] = my[2] = ry(1) / 6.0;
    return;
  }
  mx[1] = rx(1) / 6.0;
  my[1] = ry(1) / 6.0;
  mx[n - 2] = rx(n - 2) / 6.0;
  my[n - 2] = ry(n - 2) / 6.0;
  // Rows 2 .. n-3: M_{i-1} + 4 M_i + M_{i+1} = r_i with M_1 and M_{n-2} known (Thomas
  // algorithm, cp the modified upper diagonal).
  if (n > 4) {
    const std::size_t lo = 2, hi = n - 3;
    for (std::size_t i = lo; i <= hi; ++i) {
      double bx = rx(i), by = ry(i);
      if (i == lo) bx -= mx[1], by -= my[1];
      if (i == hi) bx -= mx[n - 2], by -= my[n - 2];
      const double up = i == hi ? 0.0 : 1.0;
      if (i == lo) {
        cp[i] = up / 4.0;
        mx[i] = bx / 4.0;
        my[i] = by / 4.0;
      } else {
        const double denom = 4.0 - cp[i - 1];
        cp[i] = up / denom;
        mx[i] = (bx - mx[i - 1]) / denom;
        my[i] = (by - my[i - 1]) / denom;
      }
    }
    for (std::size_t i = hi; i-- > lo;) {
      mx[i] -= cp[i] * mx[i + 1];
      my[i] -= cp[i] * my[i + 1];
    }
  }
  mx[0] = 2.0 * mx[1] - mx[2];
  my[0] = 2.0 * my[1] - my[2];
  mx[n - 1] = 2.0 * mx[n - 2] - mx[n - 3];
  my[n - 1] = 2.0 * my[n - 2] - my[n - 3];
}

SplineFactors::SplineFactors(std::size_t n) : cp(n, 0.0), inv_denom(n, 0.0) {
  if (n <= 4) return;
  const std::size_t lo = 2, hi = n - 3;
  for (std::size_t i = lo; i <= hi; ++i) {
    const double up = i == hi ? 0.0 : 1.0;
    const double denom = i == lo ? 4.0 : 4.0 - cp[i - 1];
    inv_denom[i] = 1.0 / denom;
    cp[i] = up * inv_denom[i];
  }
}

void spline_second_derivatives(const Vec2* p, std::size_t n, double* mx, double* my, const SplineFactors& f) {
  if (n < 5) {
    std::vector<double> cp(n);
    spline_second_derivatives(p, n, mx, my, cp.data());
    return;
  }
  auto rx = [&](std::size_t i) { return 6.0 * (p[i + 1].x() - 2.0 * p[i].x() + p[i - 1].x()); };
  auto ry = [&](std::size_t i) { return 6.0 * (p[i + 1].y() - 2.0 * p[i].y() + p[i - 1].y()); };
  mx[1] = rx(1) / 6.0;
  my[1] = ry(1) / 6.0;
  mx[n - 2] = rx(n - 2) / 6.0;
  my[n - 2] = ry(n - 2) / 6.0;
  const std::size_t lo = 2, hi = n - 3;
  for (std::size_t i = lo; i <= hi; ++i) {
    double bx = rx(i), by = ry(i);
    if (i == lo) bx -= mx[1], by -= my[1];
    if (i == hi) bx -= mx[n - 2], by -= my[n - 2];
    if (i == lo) {
      mx[i] = bx * f.inv_denom[i];
      my[i] = by * f.inv_denom[i];
    } else {
      mx[i] = (bx - mx[i - 1]) * f.inv_denom[i];
      my[i] = (by - my[i - 1]) * f.inv_denom[i];
    }
  }
  for (std::size_t i = hi; i-- > lo;) {
    mx[i] -= f.cp[i] * mx[i + 1];
    my[i] -= f.cp[i] * my[i + 1];
  }
  mx[0] = 2.0 * mx[1] - mx[2];
  my[0] = 2.0 * my[1] - my[2];
  mx[n - 1] = 2.0 * mx[n - 2] - mx[n - 3];
  my[n - 1] = 2.0 * my[n - 2] - my[n - 3];
}

void spline_curvature(const Vec2* p, std::size_t n, double* kappa, double* scratch) {
  for (std::size_t i = 0; i < n; ++i) kappa[i] = 0.0;
  if (n < 3) return;
  double* mx = scratch;
  double* my = scratch + n;
  spline_second_derivatives(p, n, mx, my, scratch + 2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 d = spline_first_derivative(p, mx, my, n, i);
    const double speed2 = d.squaredNorm();
    if (speed2 < kSplineMinSpeed2) continue;
    kappa[i] = std::abs(d.x() * my[i] - d.y() * mx[i]) / (speed2 * std::sqrt(speed2));
  }
}

SplineCurvatureMax max_spline_curvature_of(const Vec2* points, std::size_t n, double* scratch) {
  double* kappa = scratch + 3 * n;
  spline_curvature(points, n, kappa, scratch);
  SplineCurvatureMax out;
  for (std::size_t i = 0; i < n; ++i)
    if (kappa[i] > out.kappa) out = {kappa[i], static_cast<int>(i)};
  return out;
}

}  // namespace prime
