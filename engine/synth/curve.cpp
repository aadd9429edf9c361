#include "synth/curve.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace prime::synth {
namespace {

constexpr double kClothoidStep = 0.25;
constexpr double kStraight = 1e-12;

Vec2 unit(double heading) { return {std::cos(heading), std::sin(heading)}; }

// Advances a pose by `h` along a piece whose curvature changes at `rate` per metre.
CurvePose advance(const CurvePose& from, double h, double rate) {
  CurvePose to;
  to.curvature = from.curvature + rate * h;
  to.heading = from.heading + from.curvature * h + 0.5 * rate * h * h;
  if (std::abs(rate) < kStraight) {
    if (std::abs(from.curvature) < kStraight) {
      to.position = from.position + h * unit(from.heading);
    } else {
      const double k = from.curvature;
      to.position = from.position + Vec2(std::sin(to.heading) - std::sin(from.heading),
                                         std::cos(from.heading) - std::cos(to.heading)) / k;
    }
    return to;
  }
  // Simpson's rule on the exact heading; steps are short enough that the error is far
  // below the metre-per-kilometre drift that would show in a map.
  const int n = std::max(1, static_cast<int>(std::ceil(h / 0.05)));
  const double dh = h / n;
  Vec2 p = from.position;
  for (int i = 0; i < n; ++i) {
    const double t0 = i * dh;
    auto heading_at = [&](double t) { return from.heading + from.curvature * t + 0.5 * rate * t * t; };
    p += dh / 6.0 * (unit(heading_at(t0)) + 4.0 * unit(heading_at(t0 + 0.5 * dh)) + unit(heading_at(t0 + dh)));
  }
  to.position = p;
  return to;
}

double rate_of(const CurvePiece& piece) {
  return piece.length > 0.0 ? (piece.curvature_end - piece.curvature_begin) / piece.length : 0.0;
}

}  // namespace

Vec2 rotate(const Vec2& p, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}

ReferenceCurve::ReferenceCurve(Vec2 origin, double heading, std::vector<CurvePiece> pieces)
    : origin_(origin), heading_(heading), pieces_(std::move(pieces)) {
  pieces_.erase(std::remove_if(pieces_.begin(), pieces_.end(),
                               [](const CurvePiece& p) { return !(p.length > 1e-9); }),
                pieces_.end());
  build_tables();
}

void ReferenceCurve::build_tables() {
  CurvePose pose{origin_, heading_, pieces_.empty() ? 0.0 : pieces_.front().curvature_begin};
  double s = 0.0;
  for (const CurvePiece& piece : pieces_) {
    pose.curvature = piece.curvature_begin;
    piece_start_s_.push_back(s);
    piece_start_pose_.push_back(pose);
    std::vector<CurvePose> table;
    const double rate = rate_of(piece);
    if (std::abs(rate) >= kStraight) {
      table.push_back(pose);
      CurvePose p = pose;
      for (double done = 0.0; done < piece.length;) {
        const double h = std::min(kClothoidStep, piece.length - done);
        p = advance(p, h, rate);
        done += h;
        table.push_back(p);
      }
      pose = table.back();
    } else {
      pose = advance(pose, piece.length, 0.0);
    }
    clothoid_table_.push_back(std::move(table));
    s += piece.length;
  }
  length_ = s;
}

ReferenceCurve ReferenceCurve::line(Vec2 from, Vec2 to) {
  const Vec2 d = to - from;
  return ReferenceCurve(from, std::atan2(d.y(), d.x()), {{d.norm(), 0.0, 0.0}});
}

ReferenceCurve ReferenceCurve::fillet(Vec2 start, double heading, Vec2 end, double end_heading) {
  const double turn = wrap_angle(end_heading - heading);
  const Vec2 u0 = unit(heading), u1 = unit(end_heading);
  if (std::abs(turn) < 1e-6) return line(start, end);
  if (std::abs(std::abs(turn) - std::numbers::pi) < 1e-6)
    throw std::invalid_argument("fillet: a half turn needs an explicit arc");
  // Intersection of the two tangent lines: start + a*u0 = end - b*u1.
  // Cramer's rule on a*u0 + b*u1 = end - start.
  const double det = u0.x() * u1.y() - u1.x() * u0.y();
  const Vec2 d = end - start;
  const double a = (d.x() * u1.y() - u1.x() * d.y()) / det;
  const double b = (u0.x() * d.y() - d.x() * u0.y()) / det;
  if (a < 0.0 || b < 0.0) throw std::invalid_argument("fillet: tangent lines meet behind the ends");
  const double tangent = std::min(a, b);
  const double radius = tangent / std::tan(0.5 * std::abs(turn));
  const double k = (turn > 0 ? 1.0 : -1.0) / radius;
  return ReferenceCurve(start, heading,
                        {{a - tangent, 0.0, 0.0},
                         {radius * std::abs(turn), k, k},
                         {b - tangent, 0.0, 0.0}});
}

CurvePose ReferenceCurve::pose_at(double s) const {
  if (pieces_.empty()) return {origin_, heading_, 0.0};
  s = std::clamp(s, 0.0, length_);
  std::size_t i = static_cast<std::size_t>(
      std::upper_bound(piece_start_s_.begin(), piece_start_s_.end(), s) - piece_start_s_.begin());
  i = i == 0 ? 0 : i - 1;
  const CurvePiece& piece = pieces_[i];
  const double u = std::min(s - piece_start_s_[i], piece.length);
  const double rate = rate_of(piece);
  if (clothoid_table_[i].empty()) return advance(piece_start_pose_[i], u, 0.0);
  const auto& table = clothoid_table_[i];
  const std::size_t j = std::min(table.size() - 1, static_cast<std::size_t>(u / kClothoidStep));
  return advance(table[j], u - static_cast<double>(j) * kClothoidStep, rate);
}

Vec2 ReferenceCurve::offset_point(double s, double offset) const {
  const CurvePose p = pose_at(s);
  return p.position + offset * Vec2(-std::sin(p.heading), std::cos(p.heading));
}

double ReferenceCurve::max_abs_curvature() const {
  double k = 0.0;
  for (const auto& p : pieces_) k = std::max({k, std::abs(p.curvature_begin), std::abs(p.curvature_end)});
  return k;
}

ReferenceCurve ReferenceCurve::reversed() const {
  const CurvePose end = pose_at(length_);
  std::vector<CurvePiece> pieces;
  for (auto it = pieces_.rbegin(); it != pieces_.rend(); ++it)
    pieces.push_back({it->length, -it->curvature_end, -it->curvature_begin});
  return ReferenceCurve(end.position, end.heading + std::numbers::pi, std::move(pieces));
}

ReferenceCurve ReferenceCurve::transformed(double angle, const Vec2& shift) const {
  return ReferenceCurve(rotate(origin_, angle) + shift, heading_ + angle, pieces_);
}

Polyline sample_offset(const ReferenceCurve& curve, double s_begin, double s_end, double offset,
                       double spacing) {
  const double span = s_end - s_begin;
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(span / spacing - 1e-9)));
  Polyline out;
  out.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i)
    out.push_back(curve.offset_point(s_begin + span * static_cast<double>(i) / static_cast<double>(n), offset));
  return out;
}

namespace {

void douglas_peucker(const Polyline& line, std::size_t first, std::size_t last, double tolerance,
                     std::vector<std::uint8_t>& keep) {
  if (last <= first + 1) return;
  double worst = -1.0;
  std::size_t worst_i = first;
  for (std::size_t i = first + 1; i < last; ++i) {
    const double d = point_segment_distance(line[i], line[first], line[last]);
    if (d > worst) {
      worst = d;
      worst_i = i;
    }
  }
  if (worst <= tolerance) return;
  keep[worst_i] = 1;
  douglas_peucker(line, first, worst_i, tolerance, keep);
  douglas_peucker(line, worst_i, last, tolerance, keep);
}

}  // namespace

Polyline simplify(const Polyline& line, double tolerance, double max_segment) {
  if (line.size() <= 2) return line;
  std::vector<std::uint8_t> keep(line.size(), 0);
  keep.front() = keep.back() = 1;
  douglas_peucker(line, 0, line.size() - 1, tolerance, keep);
  Polyline out;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (!keep[i]) continue;
    if (!out.empty()) {
      const Vec2 a = out.back();
      const double len = (line[i] - a).norm();
      const int parts = static_cast<int>(std::ceil(len / max_segment - 1e-9));
      for (int k = 1; k < parts; ++k) out.push_back(a + (line[i] - a) * (static_cast<double>(k) / parts));
    }
    out.push_back(line[i]);
  }
  return out;
}

}  // namespace prime::synth
