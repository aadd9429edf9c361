#include "geometry/polyline.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace prime {

double polyline_length(const Polyline& line) {
  double total = 0.0;
  for (std::size_t i = 1; i < line.size(); ++i) total += (line[i] - line[i - 1]).norm();
  return total;
}

std::vector<double> cumulative_arc_length(const Polyline& line) {
  std::vector<double> arc(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) arc[i] = arc[i - 1] + (line[i] - line[i - 1]).norm();
  return arc;
}

Bounds polyline_bounds(const Polyline& line) {
  Bounds b;
  for (const auto& p : line) b.extend(p);
  return b;
}

Vec2 point_at(const Polyline& line, const std::vector<double>& arc, double s) {
  if (line.empty()) throw std::invalid_argument("point_at: empty polyline");
  // !(s > 0): a NaN station (an infinite length times 0) must not reach upper_bound, which
  // would find no segment for it.
  if (line.size() == 1 || !(s > 0.0)) return line.front();
  if (s >= arc.back()) return line.back();
  const auto it = std::upper_bound(arc.begin(), arc.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - arc.begin());  // arc[i-1] <= s < arc[i]
  const double seg = arc[i] - arc[i - 1];
  // Divide by the segment length, not the cumulative one (a classic Frenet-planner bug).
  const double u = seg > 0.0 ? (s - arc[i - 1]) / seg : 0.0;
  return line[i - 1] + u * (line[i] - line[i - 1]);
}

Polyline resample_by_count(const Polyline& line, std::size_t count) {
  if (line.empty()) throw std::invalid_argument("resample_by_count: empty polyline");
  if (count < 2) throw std::invalid_argument("resample_by_count: need at least 2 stations");
  const auto arc = cumulative_arc_length(line);
  Polyline out;
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double s = arc.back() * static_cast<double>(k) / static_cast<double>(count - 1);
    out.push_back(point_at(line, arc, s));
  }
  return out;
}

Polyline centerline_from_boundaries(const Polyline& left, const Polyline& right) {
  if (left.empty() || right.empty())
    throw std::invalid_argument("centerline_from_boundaries: empty boundary");
  // Enough stations to keep the finer boundary's shape, at least one per metre or so.
  const double longest = std::max(polyline_length(left), polyline_length(right));
  std::size_t count = std::max({left.size(), right.size(), std::size_t{2}});
  // Capped before the cast: the length of a boundary with absurd (finite) coordinates can
  // be far beyond what size_t holds, or infinite.
  const double per_metre = std::ceil(longest) + 1.0;
  count = std::max(count, per_metre < 2000.0 ? static_cast<std::size_t>(per_metre) : std::size_t{2000});
  count = std::min<std::size_t>(count, 2000);
  const Polyline l = resample_by_count(left, count);
  const Polyline r = resample_by_count(right, count);
  Polyline c(count);
  for (std::size_t k = 0; k < count; ++k) c[k] = 0.5 * (l[k] + r[k]);
  return c;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

PolylineProjection project_onto(const Polyline& line, const Vec2& p) {
  if (line.empty()) throw std::invalid_argument("project_onto: empty polyline");
  PolylineProjection best;
  best.distance = (line.front() - p).norm();
  if (line.size() == 1) return best;
  double arc = 0.0;
  best.distance = 1e300;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    const double len = std::sqrt(len2);
    const double u = len2 > 0.0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (line[i] + u * ab - p).norm();
    if (d < best.distance) {
      best.distance = d;
      best.s = arc + u * len;
      best.segment = i;
    }
    arc += len;
  }
  // Once, for the nearest segment (not for every nearer one on the way).
  const Vec2 ab = line[best.segment + 1] - line[best.segment];
  best.heading = std::atan2(ab.y(), ab.x());
  return best;
}

bool polygon_contains(const Polyline& polygon, const Vec2& p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double wrap_angle_slow(double a) {
  constexpr double kPi = std::numbers::pi;
  if (!std::isfinite(a)) return a;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace prime
