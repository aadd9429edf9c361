#pragma once
// A reference path: lane centerlines joined into one smooth curve r(s), parametrised by arc
// length, with heading, curvature and curvature derivative at every station. The Frenet
// frame of trajectory generation is built on it.
#include "geometry/polyline.h"
#include "map/lane_map.h"

#include <vector>

namespace prime {

struct ReferencePoint {
  double s = 0.0;
  Vec2 position = Vec2::Zero();
  double heading = 0.0;  // tangent direction, radians
  double kappa = 0.0;    // signed curvature, positive turning left
  double dkappa = 0.0;   // d kappa / d s
  // cos and sin of heading, cached because the Frenet conversion needs them for every state
  // of every candidate. Filled by ReferencePath; set them with heading when building by hand.
  double cos_heading = 1.0;
  double sin_heading = 0.0;
};

struct PathProjection {
  double s = 0.0;  // arc length of the foot point (may lie beyond [0, length] at the ends)
  double d = 0.0;  // signed lateral offset, positive to the left
  ReferencePoint reference;
};

class ReferencePath {
 public:
  // Smooths the raw polyline (joined centerlines have kinks at lane joints), fits a cubic
  // spline through it and samples stations every `spacing` metres. Needs two points at
  // least 0.1 m apart; throws std::invalid_argument otherwise.
  static ReferencePath from_polyline(const Polyline& raw, double spacing = 0.25, double smoothing_m = 2.0);

  double length() const { return stations_.back().s; }
  const std::vector<ReferencePoint>& stations() const { return stations_; }

  // Interpolates between stations; beyond either end the path continues straight along
  // the end tangent with zero curvature, so long horizons never run off the path.
  ReferencePoint at(double s) const;
  PathProjection project(const Vec2& p) const;
  // The same where the foot is known to lie near arc length `hint` (a point moving along the
  // path): searches +-8 m around it, and the whole path if the nearest point found there is
  // at the window's edge.
  PathProjection project_near(const Vec2& p, double hint) const;

 private:
  PathProjection project_between(const Vec2& p, std::size_t lo, std::size_t hi) const;  // over segments [lo, hi)

  std::vector<ReferencePoint> stations_;
  double spacing_ = 0.25;
};

}  // namespace prime
