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

// Curvature of the cubic spline through the points parametrised by chord length (the
// distance between consecutive points; not-a-knot ends), at every point, exactly as the
// benchmark's infeasibility audit (max_spline_curvature in metrics/forecast_metrics.h)
// computes it, but in O(n) without allocating once `scratch` has grown to n. Curvature is a
// property of the path: parametrised by time, a spline through a car pulling away from rest
// (steps growing as t^2) reads several times the path's curvature at its first knot, on a
// circle as on any bend, however small the steps. A point within kSplineMinChord of the
// last one kept adds no path (a car standing still) and is left out; those get 0, as do all
// points when fewer than three are kept. Writes n values into `kappa`.
constexpr double kSplineMinChord = 1e-3;
struct SplineScratch {
  std::vector<Vec2> points, slope, second;  // kept points, chord slopes, second derivatives
  std::vector<double> chord, cp;
  std::vector<std::size_t> index;  // of each kept point in the input
  void reserve(std::size_t n);  // room for n points (grown on demand)
};
void spline_curvature(const Vec2* points, std::size_t n, double* kappa, SplineScratch& scratch);
// The first point whose curvature there exceeds `limit`, or -1 (compared squared, without a
// root or a division per point).
int spline_first_over(const Vec2* points, std::size_t n, double limit, SplineScratch& scratch);

// The largest of those, with its point (-1 if none is defined).
struct SplineCurvatureMax {
  double kappa = 0.0;
  int knot = -1;
};
SplineCurvatureMax max_spline_curvature_of(const Vec2* points, std::size_t n, SplineScratch& scratch, double* kappa);

}  // namespace prime
