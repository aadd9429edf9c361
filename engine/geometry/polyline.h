#pragma once
// Plain 2-D geometry shared by the map model, the readers and (later) the generator.
#include <Eigen/Core>

#include <vector>

namespace prime {

using Vec2 = Eigen::Vector2d;
using Polyline = std::vector<Vec2>;

struct Bounds {
  Vec2 min{1e300, 1e300};
  Vec2 max{-1e300, -1e300};
  bool empty() const { return min.x() > max.x(); }
  void extend(const Vec2& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};

// Closest point of a polyline to a query point.
struct PolylineProjection {
  double distance = 0.0;  // Euclidean distance to the polyline
  double s = 0.0;         // arc length of the foot point from the first vertex
  std::size_t segment = 0;  // index i of the segment [i, i+1] holding the foot point
  double heading = 0.0;   // direction of that segment, radians
};

double polyline_length(const Polyline& line);
std::vector<double> cumulative_arc_length(const Polyline& line);
Bounds polyline_bounds(const Polyline& line);

// Point at arc length s (clamped to [0, length]).
Vec2 point_at(const Polyline& line, const std::vector<double>& arc, double s);

// Resamples at `count` >= 2 stations evenly spaced in arc length, endpoints included.
Polyline resample_by_count(const Polyline& line, std::size_t count);

// Centerline of a lane given only its two boundaries: both are resampled to the same
// relative arc-length stations and averaged pointwise. Both boundaries must run in the
// driving direction (as in Argoverse 2 and CommonRoad).
Polyline centerline_from_boundaries(const Polyline& left, const Polyline& right);

// Requires at least one vertex.
PolylineProjection project_onto(const Polyline& line, const Vec2& p);

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);

// Even-odd rule; the polygon is implicitly closed.
bool polygon_contains(const Polyline& polygon, const Vec2& p);

// The general case of wrap_angle (any number of turns, non-finite passed through).
double wrap_angle_slow(double a);

// Wraps an angle to (-pi, pi]. Inline: nearly every call is already in range or one turn
// off (a difference of two headings), and the generator makes millions of them.
inline double wrap_angle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  if (a > -kPi && a <= kPi) return a;
  if (a > kPi && a <= 3.0 * kPi) return a - 2.0 * kPi;
  if (a <= -kPi && a > -3.0 * kPi) return a + 2.0 * kPi;
  return wrap_angle_slow(a);
}

}  // namespace prime
