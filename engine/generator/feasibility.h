#pragma once
// The pieces of step 4 (constraint checks) that both the candidate filter and the truth
// audit use, so that a candidate and the recorded future are judged by the same rules.
#include "geometry/polyline.h"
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

// The largest of those, with its knot (-1 if none is defined); `scratch` holds 4 n doubles.
struct SplineCurvatureMax {
  double kappa = 0.0;
  int knot = -1;
};
SplineCurvatureMax max_spline_curvature_of(const Vec2* points, std::size_t n, double* scratch);

}  // namespace prime
