#pragma once
// Reference curves of the synthetic roads: a start pose and a chain of pieces whose
// curvature changes linearly with arc length (lines, circular arcs and clothoids). Lanes are
// lateral offsets of a curve, so lanes of one road stay parallel and a lane change is a
// smooth change of offset.
#include "geometry/polyline.h"

#include <vector>

namespace prime::synth {

struct CurvePiece {
  double length = 0.0;
  double curvature_begin = 0.0;  // 1/m, positive turns left
  double curvature_end = 0.0;
};

struct CurvePose {
  Vec2 position{0.0, 0.0};
  double heading = 0.0;
  double curvature = 0.0;
};

class ReferenceCurve {
 public:
  ReferenceCurve() = default;
  ReferenceCurve(Vec2 origin, double heading, std::vector<CurvePiece> pieces);

  static ReferenceCurve line(Vec2 from, Vec2 to);
  // Straight along `heading` from `start`, then a circular arc, then straight into `end`
  // along `end_heading`: the arc radius is the largest the two tangent lines allow, so
  // turns are as gentle as the geometry permits. Parallel headings give a straight line.
  static ReferenceCurve fillet(Vec2 start, double heading, Vec2 end, double end_heading);

  double length() const { return length_; }
  const std::vector<CurvePiece>& pieces() const { return pieces_; }
  CurvePose pose_at(double s) const;  // s clamped to [0, length]
  // Point `offset` metres to the left of the curve at s.
  Vec2 offset_point(double s, double offset) const;
  double max_abs_curvature() const;

  // The same road driven the other way: starts at this curve's end.
  ReferenceCurve reversed() const;
  // Rigid motion: rotate by `angle` about the origin, then translate.
  ReferenceCurve transformed(double angle, const Vec2& shift) const;

 private:
  void build_tables();

  Vec2 origin_{0.0, 0.0};
  double heading_ = 0.0;
  std::vector<CurvePiece> pieces_;
  std::vector<double> piece_start_s_;
  std::vector<CurvePose> piece_start_pose_;
  // Clothoid pieces have no closed form: poses every kClothoidStep metres, integrated once.
  std::vector<std::vector<CurvePose>> clothoid_table_;
  double length_ = 0.0;
};

// Samples [s_begin, s_end] of `curve` at `offset` with stations at most `spacing` apart
// (both ends included).
Polyline sample_offset(const ReferenceCurve& curve, double s_begin, double s_end, double offset,
                       double spacing);

// Douglas-Peucker with `tolerance` metres; keeps both ends. Segments longer than
// `max_segment` are split again so map polylines keep a familiar vertex density.
Polyline simplify(const Polyline& line, double tolerance, double max_segment);

Vec2 rotate(const Vec2& p, double angle);

}  // namespace prime::synth
