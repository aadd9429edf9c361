#include "generator/frenet.h"
#include "generator/reference_path.h"
#include "engine/generator/test_scenes.h"

#include <gtest/gtest.h>

namespace prime {
namespace {

TEST(ReferencePath, CircleHasCurvatureOneOverR) {
  const double R = 40.0;
  const ReferencePath path = ReferencePath::from_polyline(testing::arc(R, 0.0, std::numbers::pi));
  // The +-2 m smoothing that removes kinks at lane joints pulls a curve of radius R inwards
  // by about R (1 - mean cos(k / R)) = 2.5 cm at R = 40: allowed for, and no more.
  EXPECT_NEAR(path.length(), R * std::numbers::pi, 0.1);
  // Away from the free ends (the natural spline straightens there), kappa = 1/R, dkappa = 0.
  for (double s = 10.0; s < path.length() - 10.0; s += 3.7) {
    const ReferencePoint r = path.at(s);
    EXPECT_NEAR(r.kappa, 1.0 / R, 2e-4) << s;
    EXPECT_NEAR(r.dkappa, 0.0, 1e-4) << s;
    EXPECT_NEAR(r.position.norm(), R, 0.03);
  }
  // Beyond the ends it continues straight.
  const ReferencePoint past = path.at(path.length() + 5.0);
  EXPECT_EQ(past.kappa, 0.0);
  EXPECT_NEAR((past.position - path.stations().back().position).norm(), 5.0, 1e-9);
}

// Between its stations (every 0.25 m) the path is the smooth curve its headings describe,
// not the chord: on a circle of radius 10 m the chord's sagitta is 0.8 mm and its kinks turn
// by 0.025 rad at every station, which a car creeping millimetres per step drives as a bend
// of tens of 1/m in the spline audit.
TEST(ReferencePath, BetweenStationsThePathFollowsItsHeading) {
  const double R = 10.0;
  const ReferencePath path = ReferencePath::from_polyline(testing::arc(R, 0.0, std::numbers::pi, 1.0), 0.25, 0.0);
  for (double s = 5.0; s < path.length() - 5.0; s += 0.01) {
    const ReferencePoint r = path.at(s);
    EXPECT_NEAR(r.position.norm(), R, 2e-5) << s;
    // The direction of travel over the next millimetre is the heading there.
    const Vec2 ahead = path.at(s + 1e-3).position - r.position;
    EXPECT_NEAR(wrap_angle(std::atan2(ahead.y(), ahead.x()) - r.heading), 0.0, 1e-3) << s;
  }
}

TEST(ReferencePath, ProjectionIsExactOnTheCurve) {
  const ReferencePath path = ReferencePath::from_polyline(testing::arc(25.0, -1.0, 1.5));
  for (double s = 2.0; s < path.length() - 2.0; s += 5.3) {
    for (double d : {-3.0, -0.5, 0.0, 2.0}) {
      const ReferencePoint r = path.at(s);
      const Vec2 p = r.position + d * Vec2(-std::sin(r.heading), std::cos(r.heading));
      const PathProjection proj = path.project(p);
      EXPECT_NEAR(proj.s, s, 1e-3);
      EXPECT_NEAR(proj.d, d, 1e-3);
    }
  }
}

TEST(Frenet, RoundTripOnACurveKeepsTheFullState) {
  const ReferencePath path = ReferencePath::from_polyline(testing::arc(30.0, 0.0, 2.0));
  const CartesianState cases[] = {
      {Vec2::Zero(), 0.0, 12.0, 1.5, 0.02},
      {Vec2::Zero(), 0.3, 5.0, -2.0, 0.1},
      {Vec2::Zero(), -0.2, 20.0, 0.0, -0.01},
  };
  for (double s : {8.0, 20.0, 40.0}) {
    for (double d : {-2.0, 0.0, 1.5}) {
      for (CartesianState c : cases) {
        const ReferencePoint r = path.at(s);
        c.position = r.position + d * Vec2(-std::sin(r.heading), std::cos(r.heading));
        c.heading = r.heading + c.heading;
        const PathProjection foot = path.project(c.position);
        FrenetState f;
        ASSERT_TRUE(cartesian_to_frenet(foot.reference, c, f));
        EXPECT_NEAR(f.d, d, 1e-3);
        CartesianState back;
        ASSERT_TRUE(frenet_to_cartesian(path.at(f.s), f, back));
        EXPECT_LT((back.position - c.position).norm(), 0.01);
        EXPECT_NEAR(wrap_angle(back.heading - c.heading), 0.0, 3e-6);  // fast_atan: 2e-6
        EXPECT_NEAR(back.speed, c.speed, 1e-6);
        EXPECT_NEAR(back.accel, c.accel, 1e-6);
        EXPECT_NEAR(back.kappa, c.kappa, 1e-6);
      }
    }
  }
}

TEST(Frenet, FastAtanIsWithinTwoMicroradians) {
  double worst = 0.0;
  for (double x = -200.0; x <= 200.0; x += 0.00731) worst = std::max(worst, std::abs(fast_atan(x) - std::atan(x)));
  EXPECT_LT(worst, 2e-6);
  EXPECT_EQ(fast_atan(0.0), 0.0);
  EXPECT_NEAR(fast_atan(1e12), std::numbers::pi / 2, 1e-9);
}

TEST(Frenet, SingularStatesAreRefused) {
  ReferencePoint r;
  r.kappa = 0.5;  // centre of curvature 2 m to the left
  FrenetState f{0, 10, 0, 2.5, 0, 0};
  CartesianState out;
  EXPECT_FALSE(frenet_to_cartesian(r, f, out));
  const CartesianState sideways{Vec2(0, 0), std::numbers::pi / 2, 5.0, 0, 0};
  FrenetState g;
  EXPECT_FALSE(cartesian_to_frenet(ReferencePoint{}, sideways, g));
}

}  // namespace
}  // namespace prime
