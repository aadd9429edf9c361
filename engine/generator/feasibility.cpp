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

void SplineScratch::reserve(std::size_t n) {
  for (auto* v : {&points, &slope, &second}) v->resize(n);
  for (auto* v : {&chord, &cp}) v->resize(n);
  index.resize(n);
}

namespace {

// The spline of spline_curvature: the kept points, their chords and slopes, and the second
// derivatives at the knots, in `w`; returns how many points are kept.
std::size_t solve_chordal_spline(const Vec2* p, std::size_t n, SplineScratch& w) {
  if (w.points.size() < n) w.reserve(n);
  Vec2* q = w.points.data();
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (m > 0 && (p[i] - q[m - 1]).squaredNorm() < kSplineMinChord * kSplineMinChord) continue;
    q[m] = p[i];
    w.index[m++] = i;
  }
  if (m < 3) return m;
  double* h = w.chord.data();
  Vec2* D = w.slope.data();  // (q[j+1] - q[j]) / h[j]
  Vec2* M = w.second.data();
  for (std::size_t j = 0; j + 1 < m; ++j) {
    const Vec2 step = q[j + 1] - q[j];
    const double inv = 1.0 / std::sqrt(step.squaredNorm());
    h[j] = step.squaredNorm() * inv;
    D[j] = step * inv;
  }
  if (m == 3) {
    // Not-a-knot at both ends of three points: one parabola through them.
    M[0] = M[1] = M[2] = 2.0 * (D[1] - D[0]) / (h[0] + h[1]);
    return m;
  }
  // Rows 1 .. m-2: h[j-1] M[j-1] + 2 (h[j-1] + h[j]) M[j] + h[j] M[j+1] = 6 (D[j] - D[j-1]);
  // not-a-knot (third derivative continuous across knots 1 and m-2) gives
  // M[0] = ((h0 + h1) M1 - h0 M2) / h1 and the like at the end, substituted into rows 1
  // and m-2, which stay diagonally dominant; then the Thomas algorithm.
  const double h0 = h[0], h1 = h[1], a = h[m - 3], b = h[m - 2];
  double* cp = w.cp.data();
  {
    const double inv = h1 / ((h0 + h1) * (h0 + 2.0 * h1));
    cp[1] = (h1 - h0) * (h1 + h0) / h1 * inv;
    M[1] = 6.0 * (D[1] - D[0]) * inv;
  }
  for (std::size_t j = 2; j + 2 < m; ++j) {
    const double inv = 1.0 / (2.0 * (h[j - 1] + h[j]) - h[j - 1] * cp[j - 1]);
    cp[j] = h[j] * inv;
    M[j] = (6.0 * (D[j] - D[j - 1]) - h[j - 1] * M[j - 1]) * inv;
  }
  {
    const std::size_t j = m - 2;
    const double lo = (a - b) * (a + b) / a;
    const double inv = 1.0 / ((a + b) * (2.0 * a + b) / a - lo * cp[j - 1]);
    M[j] = (6.0 * (D[j] - D[j - 1]) - lo * M[j - 1]) * inv;
  }
  for (std::size_t j = m - 2; j-- > 1;) M[j] -= cp[j] * M[j + 1];
  M[0] = ((h0 + h1) * M[1] - h0 * M[2]) / h1;
  M[m - 1] = ((a + b) * M[m - 2] - b * M[m - 3]) / a;
  return m;
}

// First derivative of the spline at kept knot j.
inline Vec2 chordal_tangent(const SplineScratch& w, std::size_t m, std::size_t j) {
  const double* h = w.chord.data();
  const Vec2* D = w.slope.data();
  const Vec2* M = w.second.data();
  return j + 1 < m ? Vec2(D[j] - h[j] * (2.0 * M[j] + M[j + 1]) / 6.0) : Vec2(D[j - 1] + h[j - 1] * (M[j - 1] + 2.0 * M[j]) / 6.0);
}

}  // namespace

void spline_curvature(const Vec2* p, std::size_t n, double* kappa, SplineScratch& w) {
  for (std::size_t i = 0; i < n; ++i) kappa[i] = 0.0;
  const std::size_t m = solve_chordal_spline(p, n, w);
  if (m < 3) return;
  for (std::size_t j = 0; j < m; ++j) {
    const Vec2 d1 = chordal_tangent(w, m, j);
    const Vec2& dd = w.second[j];
    const double speed2 = d1.squaredNorm();
    if (!(speed2 > 1e-12)) continue;
    kappa[w.index[j]] = std::abs(d1.x() * dd.y() - d1.y() * dd.x()) / (speed2 * std::sqrt(speed2));
  }
}

int spline_first_over(const Vec2* p, std::size_t n, double limit, SplineScratch& w) {
  const std::size_t m = solve_chordal_spline(p, n, w);
  if (m < 3) return -1;
  const double limit2 = limit * limit;
  for (std::size_t j = 0; j < m; ++j) {
    const Vec2 d1 = chordal_tangent(w, m, j);
    const Vec2& dd = w.second[j];
    const double speed2 = d1.squaredNorm();
    if (!(speed2 > 1e-12)) continue;
    const double cross = d1.x() * dd.y() - d1.y() * dd.x();
    if (cross * cross > limit2 * speed2 * speed2 * speed2) return static_cast<int>(w.index[j]);
  }
  return -1;
}

SplineCurvatureMax max_spline_curvature_of(const Vec2* points, std::size_t n, SplineScratch& scratch, double* kappa) {
  spline_curvature(points, n, kappa, scratch);
  SplineCurvatureMax out;
  for (std::size_t i = 0; i < n; ++i)
    if (kappa[i] > out.kappa) out = {kappa[i], static_cast<int>(i)};
  return out;
}

}  // namespace prime
