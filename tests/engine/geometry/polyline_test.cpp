#include "geometry/polyline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace prime {
namespace {

TEST(Polyline, ArcLengthDividesBySegmentNotCumulativeLength) {
  // Segments of 1 m and 3 m: the point at s = 2.5 lies half-way along the second one.
  const Polyline line{{0, 0}, {1, 0}, {1, 3}};
  const auto arc = cumulative_arc_length(line);
  EXPECT_DOUBLE_EQ(arc.back(), 4.0);
  const Vec2 p = point_at(line, arc, 2.5);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 1.5, 1e-12);
  EXPECT_EQ(point_at(line, arc, -1.0), line.front());
  EXPECT_EQ(point_at(line, arc, 99.0), line.back());
}

TEST(Polyline, ResampleKeepsEndpointsAndEvenSpacing) {
  const Polyline line{{0, 0}, {10, 0}, {10, 10}};
  const Polyline r = resample_by_count(line, 5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r.front(), line.front());
  EXPECT_EQ(r.back(), line.back());
  for (std::size_t i = 1; i < r.size(); ++i) EXPECT_NEAR((r[i] - r[i - 1]).norm(), 5.0, 1e-9);
}

TEST(Polyline, CenterlineOfParallelBoundariesIsTheMidline) {
  // Left boundary sampled coarsely, right one finely: stations are matched by arc length.
  const Polyline left{{0, 3.5}, {20, 3.5}};
  Polyline right;
  for (int i = 0; i <= 20; ++i) right.emplace_back(i, 0.0);
  const Polyline c = centerline_from_boundaries(left, right);
  ASSERT_GE(c.size(), 21u);
  for (const Vec2& p : c) EXPECT_NEAR(p.y(), 1.75, 1e-9);
  EXPECT_NEAR(c.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(c.back().x(), 20.0, 1e-9);
}

// Found by the av2_map_json fuzzer: a boundary with absurd but finite coordinates has a
// length beyond size_t (or infinite), which once overflowed the station count's cast and
// gave a NaN station to point_at.
TEST(Polyline, CenterlineOfAbsurdlyLongBoundariesKeepsTheCappedStationCountAndTheEnds) {
  for (const double far : {1e40, 1e308}) {
    const Polyline left{{-far, 1.0}, {far, 1.0}};
    const Polyline right{{-far, -1.0}, {far, -1.0}};
    const Polyline c = centerline_from_boundaries(left, right);
    ASSERT_EQ(c.size(), 2000u) << far;
    // The ends are the boundaries' ends averaged (at 1e308 their sum overflows to inf).
    EXPECT_LT(c.front().x(), -1e39);
    EXPECT_GT(c.back().x(), 1e39);
    EXPECT_EQ(c.front().y(), 0.0);
    EXPECT_EQ(c.back().y(), 0.0);
  }
  const Polyline line{{0, 0}, {10, 0}};
  EXPECT_EQ(point_at(line, cumulative_arc_length(line), std::numeric_limits<double>::quiet_NaN()), line.front());
}

TEST(Polyline, ProjectionGivesDistanceArcLengthAndHeading) {
  const Polyline line{{0, 0}, {10, 0}, {10, 10}};
  const auto proj = project_onto(line, {12, 4});
  EXPECT_NEAR(proj.distance, 2.0, 1e-12);
  EXPECT_NEAR(proj.s, 14.0, 1e-12);
  EXPECT_EQ(proj.segment, 1u);
  EXPECT_NEAR(proj.heading, std::numbers::pi / 2, 1e-12);
}

TEST(Polyline, PolygonContainment) {
  const Polyline square{{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  EXPECT_TRUE(polygon_contains(square, {2, 2}));
  EXPECT_FALSE(polygon_contains(square, {5, 2}));
  EXPECT_FALSE(polygon_contains(square, {-0.1, 3}));
  // Concave L shape: the notch is outside.
  const Polyline ell{{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 4}, {0, 4}};
  EXPECT_TRUE(polygon_contains(ell, {0.5, 3}));
  EXPECT_FALSE(polygon_contains(ell, {3, 3}));
}

TEST(Polyline, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(0.25), 0.25, 1e-15);
  // The unwrapped difference of yaws across the +-pi seam is small, not ~2 pi.
  EXPECT_NEAR(wrap_angle(-3.1 - 3.1), 2 * std::numbers::pi - 6.2, 1e-12);
}

}  // namespace
}  // namespace prime
