#include "generator/reference_path.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace prime {

namespace {

// Natural cubic spline through (t_i, p_i) in the plane: second derivatives by the
// tridiagonal system, whose factors depend on the knots alone and so serve both coordinates
// (as do the knot intervals and their reciprocals, for every evaluation).
struct PlaneSpline {
  std::vector<double> t, inv_h;
  Polyline p;
  std::vector<Vec2> m;  // second derivatives at the knots

  PlaneSpline(std::vector<double> knots, Polyline points) : t(std::move(knots)), p(std::move(points)) {
    const std::size_t n = t.size();
    m.assign(n, Vec2::Zero());
    inv_h.resize(n > 0 ? n - 1 : 0);
    for (std::size_t i = 0; i + 1 < n; ++i) inv_h[i] = 1.0 / (t[i + 1] - t[i]);
    if (n < 3) return;
    std::vector<double> c(n, 0.0);
    std::vector<Vec2> r(n, Vec2::Zero());
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
      const double diag = 2.0 * (h0 + h1);
      const Vec2 rhs = 6.0 * ((p[i + 1] - p[i]) * inv_h[i] - (p[i] - p[i - 1]) * inv_h[i - 1]);
      const double inv_denom = 1.0 / (diag - h0 * c[i - 1]);
      c[i] = h1 * inv_denom;
      r[i] = (rhs - h0 * r[i - 1]) * inv_denom;
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
      m[i] = r[i] - c[i] * m[i + 1];
      if (i == 1) break;
    }
  }

  // Value and first three derivatives at u; `i` is the knot interval of the previous call
  // (0 to start), so increasing u walks the knots instead of searching them.
  std::array<Vec2, 4> eval(double u, std::size_t& i) const {
    const std::size_t n = t.size();
    while (i + 2 < n && t[i + 1] < u) ++i;
    const double h = t[i + 1] - t[i], ih = inv_h[i];
    const double a = (t[i + 1] - u) * ih, b = (u - t[i]) * ih;
    const Vec2 v = a * p[i] + b * p[i + 1] + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * (h * h / 6.0);
    const Vec2 d1 = (p[i + 1] - p[i]) * ih - ((3.0 * a * a - 1.0) * h / 6.0) * m[i] + ((3.0 * b * b - 1.0) * h / 6.0) * m[i + 1];
    const Vec2 d2 = a * m[i] + b * m[i + 1];
    const Vec2 d3 = (m[i + 1] - m[i]) * ih;
    return {v, d1, d2, d3};
  }
};

Polyline without_near_duplicates(const Polyline& raw) {
  Polyline out;
  for (const Vec2& p : raw) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw std::invalid_argument("reference path: non-finite point");
    if (out.empty() || (p - out.back()).norm() > 0.1) out.push_back(p);
  }
  return out;
}

}  // namespace

ReferencePath ReferencePath::from_polyline(const Polyline& raw, double spacing, double smoothing_m) {
  const Polyline clean = without_near_duplicates(raw);
  if (clean.size() < 2) throw std::invalid_argument("reference path needs two distinct points");
  if (!(spacing > 0.0)) throw std::invalid_argument("reference path spacing must be positive");

  // Uniform 1 m resampling, then a moving average over +-smoothing_m that leaves the end
  // points where they are: it removes the kinks at lane joints without cutting corners of
  // real curves (radius >> smoothing window).
  const double total = polyline_length(clean);
  const std::size_t count = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(total)) + 1);
  const Polyline uniform = resample_by_count(clean, count);
  const int half = std::max(0, static_cast<int>(std::lround(smoothing_m * static_cast<double>(count - 1) / total)));
  Polyline smooth(uniform.size());
  for (std::size_t i = 0; i < uniform.size(); ++i) {
    const int reach = std::min<int>({half, static_cast<int>(i), static_cast<int>(uniform.size() - 1 - i)});
    Vec2 sum = Vec2::Zero();
    for (int k = -reach; k <= reach; ++k) sum += uniform[static_cast<std::size_t>(static_cast<int>(i) + k)];
    smooth[i] = sum / static_cast<double>(2 * reach + 1);
  }

  std::vector<double> knots = cumulative_arc_length(smooth);
  const double chord = knots.back();
  const PlaneSpline spline(std::move(knots), std::move(smooth));

  ReferencePath path;
  path.spacing_ = spacing;
  const std::size_t n = std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(chord / spacing)) + 1);
  double s = 0.0;
  Vec2 prev = Vec2::Zero();
  std::size_t knot = 0;
  double prev_cos = 1.0, prev_sin = 0.0, heading = 0.0;
  path.stations_.reserve(n);
  const double du = chord / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = i + 1 == n ? chord : du * static_cast<double>(i);
    const auto [p, r1, r2, r3] = spline.eval(u, knot);
    if (i > 0) s += (p - prev).norm();
    prev = p;
    const double speed2 = r1.squaredNorm();
    const double inv_speed = 1.0 / std::sqrt(speed2);
    const double inv_speed3 = inv_speed * inv_speed * inv_speed;
    const double cross = r1.x() * r2.y() - r1.y() * r2.x();
    ReferencePoint rp;
    rp.s = s;
    rp.position = p;
    rp.cos_heading = r1.x() * inv_speed;
    rp.sin_heading = r1.y() * inv_speed;
    // The heading turns little between stations: the previous one plus the turn between the
    // two tangents, whose atan is a short series (|x| < 0.05: error < x^9 / 9 = 2e-13);
    // atan2 itself at the first station and across sharper turns.
    const double turn_sin = prev_cos * rp.sin_heading - prev_sin * rp.cos_heading;
    const double turn_cos = prev_cos * rp.cos_heading + prev_sin * rp.sin_heading;
    const double x = turn_cos > 0.0 ? turn_sin / turn_cos : 1.0;
    if (i == 0 || std::abs(x) >= 0.05) {
      heading = std::atan2(r1.y(), r1.x());
    } else {
      const double x2 = x * x;
      heading = wrap_angle(heading + x * (1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0)))));
    }
    prev_cos = rp.cos_heading;
    prev_sin = rp.sin_heading;
    rp.heading = heading;
    rp.kappa = cross * inv_speed3;
    // d kappa / du of kappa = cross / |r'|^3, divided by |r'| to get d / ds.
    const double dcross = r1.x() * r3.y() - r1.y() * r3.x();
    const double dspeed2 = 2.0 * r1.dot(r2);
    rp.dkappa = (dcross - 1.5 * cross * dspeed2 * inv_speed * inv_speed) * inv_speed3 * inv_speed;
    path.stations_.push_back(rp);
  }
  return path;
}

ReferencePoint ReferencePath::at(double s) const {
  const ReferencePoint& first = stations_.front();
  const ReferencePoint& last = stations_.back();
  auto straight = [](const ReferencePoint& end, double ds) {
    ReferencePoint r = end;
    r.s = end.s + ds;
    r.position += ds * Vec2(end.cos_heading, end.sin_heading);
    r.kappa = 0.0;
    r.dkappa = 0.0;
    return r;
  };
  if (s <= first.s) return straight(first, s - first.s);
  if (s >= last.s) return straight(last, s - last.s);
  // Stations are nearly uniform in s: start from the guess and walk to the bracket.
  std::size_t i = std::min(stations_.size() - 2, static_cast<std::size_t>(s / spacing_));
  while (i > 0 && stations_[i].s > s) --i;
  while (i + 2 < stations_.size() && stations_[i + 1].s < s) ++i;
  const ReferencePoint& a = stations_[i];
  const ReferencePoint& b = stations_[i + 1];
  const double u = (s - a.s) / (b.s - a.s);
  ReferencePoint r;
  r.s = s;
  // Position on the cubic Hermite curve between the stations with their tangents (not on the
  // chord): the chords meet at a kink of kappa * spacing (0.04 rad at 0.15 1/m), which a car
  // creeping a few millimetres per step drives through as a bend of tens of 1/m in the
  // cubic-spline curvature audit; the Hermite curve is smooth (C1) with the stations'
  // curvature to O(spacing), as the interpolated heading and kappa below say it is.
  const double len = b.s - a.s;
  const double u2 = u * u, u3 = u2 * u;
  const double h_a = len * (u3 - 2.0 * u2 + u), h_b = len * (u3 - u2);
  r.position = a.position + (3.0 * u2 - 2.0 * u3) * (b.position - a.position) +
               Vec2(h_a * a.cos_heading + h_b * b.cos_heading, h_a * a.sin_heading + h_b * b.sin_heading);
  const double turn = u * wrap_angle(b.heading - a.heading);
  r.heading = a.heading + turn;
  r.kappa = a.kappa + u * (b.kappa - a.kappa);
  r.dkappa = a.dkappa + u * (b.dkappa - a.dkappa);
  // cos and sin of the heading: station a's rotated by the small turn between stations
  // (|turn| <= kappa * spacing), by its Taylor series, exact to 1e-9 even at a turn of
  // 0.25 rad and to rounding at the usual 0.01 rad; every candidate state needs one, and
  // libm's sincos costs as much as the rest of the lookup.
  const double t2 = turn * turn;
  const double c = 1.0 - t2 * (0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0)));
  const double sn = turn * (1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0))));
  r.cos_heading = a.cos_heading * c - a.sin_heading * sn;
  r.sin_heading = a.sin_heading * c + a.cos_heading * sn;
  return r;
}

PathProjection ReferencePath::project(const Vec2& p) const {
  // Coarse pass over every 8th station, then the exact segment search around the best.
  const std::size_t n = stations_.size();
  constexpr std::size_t kStride = 8;
  std::size_t coarse = 0;
  double coarse_d2 = 1e300;
  for (std::size_t i = 0; i < n; i += kStride) {
    const double d2 = (stations_[i].position - p).squaredNorm();
    if (d2 < coarse_d2) {
      coarse_d2 = d2;
      coarse = i;
    }
  }
  if ((stations_.back().position - p).squaredNorm() < coarse_d2) coarse = n - 1;
  const std::size_t lo = coarse > 2 * kStride ? coarse - 2 * kStride : 0;
  const std::size_t hi = std::min(n - 1, coarse + 2 * kStride);
  return project_between(p, lo, hi);
}

PathProjection ReferencePath::project_near(const Vec2& p, double hint) const {
  const std::size_t n = stations_.size();
  const double window = 8.0;
  const auto station = [&](double s) {
    return static_cast<std::size_t>(std::clamp(s / spacing_, 0.0, static_cast<double>(n - 1)));
  };
  // lo <= n - 2: a hint past the path's end must still leave a segment [lo, lo + 1] to scan.
  const std::size_t lo = std::min(station(hint - window), n - 2);
  const std::size_t hi = std::max(lo + 1, std::min(n - 1, station(hint + window) + 1));
  const PathProjection near = project_between(p, lo, hi);
  // At an edge of the window (not of the path) the nearest point may lie beyond it.
  const bool at_edge = (lo > 0 && near.s <= stations_[lo].s + 1e-9) || (hi < n - 1 && near.s >= stations_[hi].s - 1e-9);
  return at_edge ? project(p) : near;
}

PathProjection ReferencePath::project_between(const Vec2& p, std::size_t lo, std::size_t hi) const {
  std::size_t best = lo;
  double best_d2 = 1e300;
  for (std::size_t i = lo; i < hi; ++i) {
    const Vec2 a = stations_[i].position, ab = stations_[i + 1].position - a;
    const double u = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d2 = (a + u * ab - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  const ReferencePoint& a = stations_[best];
  const ReferencePoint& b = stations_[best + 1];
  const Vec2 ab = b.position - a.position;
  double s = a.s + (p - a.position).dot(ab) / ab.norm();
  // Inside the path the foot stays on its segment; past either end it may run onto the
  // straight extension.
  if (best > 0) s = std::max(s, a.s);
  if (best + 2 < stations_.size()) s = std::min(s, b.s);
  // Newton steps on the along-tangent residual make the foot exactly perpendicular to the
  // interpolated tangent, so r(s) + d n(s) gives the point back.
  ReferencePoint r = at(s);
  for (int iter = 0; iter < 3; ++iter) {
    const Vec2 t(r.cos_heading, r.sin_heading);
    const Vec2 off = p - r.position;
    const double along = off.dot(t);
    if (std::abs(along) < 1e-9) break;
    const double d = t.x() * off.y() - t.y() * off.x();
    const double denom = 1.0 - r.kappa * d;
    s += along / (std::abs(denom) > 0.1 ? denom : 1.0);
    r = at(s);
  }
  const Vec2 t(r.cos_heading, r.sin_heading);
  const Vec2 off = p - r.position;
  return {s, t.x() * off.y() - t.y() * off.x(), r};
}

}  // namespace prime
