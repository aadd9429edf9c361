#pragma once
// The pieces of step 4 (constraint checks) that both the candidate filter and the truth
// audit use, so that a candidate and the recorded future are judged by the same rules.
#include "geometry/polyline.h"
#include "map/lane_map.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <vector>

namespace prime {

struct ConstraintSettings;

// A static obstacle's footprint, an oriented box already grown by the clearance margin.
struct ObstacleBox {
  Vec2 centre;
  double cos_h, sin_h, half_length, half_width;
  bool contains(const Vec2& p) const {
    const Vec2 r = p - centre;
    const double along = r.x() * cos_h + r.y() * sin_h;
    const double across = -r.x() * sin_h + r.y() * cos_h;
    return std::abs(along) <= half_length && std::abs(across) <= half_width;
  }
};

// Whether the map shows p off the road: inside the map's extent (the bounding box of its
// lanes and drivable areas) and not on its road surface. Beyond the extent the map says
// nothing: a map cut out around a recording ends where its cars drive on, so there a
// position is unknown, not off-road.
inline bool off_mapped_road(const LaneMap& map, const Vec2& p) {
  if (map.on_road_surface(p)) return false;
  const Bounds b = map.bounds();
  return p.x() >= b.min.x() && p.y() >= b.min.y() && p.x() <= b.max.x() && p.y() <= b.max.y();
}

// Static agents of the scene at t0 (and, if the settings say so, vehicles that stood still
// over the whole history), never the target itself.
std::vector<ObstacleBox> static_obstacles(const Scene& scene, const PredictionSample& sample, const ConstraintSettings& c);

// Curvature of the cubic spline through the points parametrised by index (not-a-knot ends),
// at every knot, exactly as the benchmark's infeasibility audit (max_spline_curvature in
// metrics/forecast_metrics.h) computes it, but in O(n) without allocating: with unit knot
// spacing the not-a-knot rows give M_1 = r_1 / 6 and M_{n-2} = r_{n-2} / 6 directly and
// leave a tridiagonal system in between. Knots where the spline moves less than 1e-3 per
// step have no defined curvature (0 here, skipped by the audit too). Writes n values into
// `kappa`; `scratch` must hold 3 n doubles.
void spline_curvature(const Vec2* points, std::size_t n, double* kappa, double* scratch);

// The pieces of that computation, for checks that combine splines: the spline is linear in
// its points, so the derivatives of a weighted sum of point sets are the same sum of theirs.
// Second derivatives (mx, my) at the n knots; `cp` is scratch for n doubles.
void spline_second_derivatives(const Vec2* points, std::size_t n, double* mx, double* my, double* cp);
// The Thomas algorithm's factors of that system depend on n alone: made once, they turn every
// further solve into multiply-adds (the same solution up to rounding).
struct SplineFactors {
  std::vector<double> cp, inv_denom;
  explicit SplineFactors(std::size_t n = 0);
};
void spline_second_derivatives(const Vec2* points, std::size_t n, double* mx, double* my, const SplineFactors& f);
// Squared first derivative below which a knot has no defined curvature (1e-3 per step).
constexpr double kSplineMinSpeed2 = 1e-6;
// First derivative at knot i from the points and the second derivatives.
inline Vec2 spline_first_derivative(const Vec2* p, const double* mx, const double* my, std::size_t n, std::size_t i) {
  if (i + 1 < n)
    return {p[i + 1].x() - p[i].x() - (2.0 * mx[i] + mx[i + 1]) / 6.0,
            p[i + 1].y() - p[i].y() - (2.0 * my[i] + my[i + 1]) / 6.0};
  return {p[i].x() - p[i - 1].x() + (mx[i - 1] + 2.0 * mx[i]) / 6.0,
          p[i].y() - p[i - 1].y() + (my[i - 1] + 2.0 * my[i]) / 6.0};
}

// The largest of those, with its knot (-1 if none is defined); `scratch` holds 4 n doubles.
struct SplineCurvatureMax {
  double kappa = 0.0;
  int knot = -1;
};
SplineCurvatureMax max_spline_curvature_of(const Vec2* points, std::size_t n, double* scratch);

}  // namespace prime
