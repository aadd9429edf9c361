#include "estimation/state_estimate.h"

#include <gtest/gtest.h>

#include <random>

namespace prime {
namespace {

Track noisy_track(double vx, double vy, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Track t;
  t.id = "t";
  t.type = AgentType::Vehicle;
  for (int k = 0; k < 50; ++k) {
    t.position.emplace_back(vx * 0.1 * k + noise(rng), vy * 0.1 * k + noise(rng));
    t.heading.push_back(0.0);
    t.velocity.emplace_back(0.0, 0.0);
    t.valid.push_back(1);
  }
  return t;
}

TEST(StateEstimate, RecoversSpeedAndHeadingFromNoisyPositions) {
  const Track t = noisy_track(8.0, 6.0, 0.1, 3);
  const TargetState s = estimate_state(t, 0, 49, 0.1, KalmanSettings{});
  EXPECT_NEAR(s.speed, 10.0, 0.4);
  EXPECT_NEAR(s.heading, std::atan2(6.0, 8.0), 0.05);
  EXPECT_NEAR(s.position.x(), 39.2, 0.3);
  EXPECT_EQ(s.observations, 50u);
}

TEST(StateEstimate, PredictsThroughMissingSteps) {
  Track t = noisy_track(10.0, 0.0, 0.0, 1);
  for (int k = 20; k < 45; ++k) t.valid[k] = 0;  // a long dropout
  const TargetState s = estimate_state(t, 0, 49, 0.1, KalmanSettings{});
  EXPECT_NEAR(s.speed, 10.0, 0.05);
  EXPECT_EQ(s.observations, 25u);
}

TEST(StateEstimate, OnePointOrStandingStillFallsBackToTheSourceHeading) {
  Track t = noisy_track(0.0, 0.0, 0.0, 1);
  for (auto& h : t.heading) h = 1.2;
  t.has_heading = true;
  const TargetState still = estimate_state(t, 0, 49, 0.1, KalmanSettings{});
  EXPECT_LT(still.speed, 0.01);
  EXPECT_NEAR(still.heading, 1.2, 1e-12);
  for (int k = 0; k < 49; ++k) t.valid[k] = 0;
  const TargetState one = estimate_state(t, 0, 49, 0.1, KalmanSettings{});
  EXPECT_EQ(one.observations, 1u);
  EXPECT_NEAR(one.heading, 1.2, 1e-12);
}

TEST(StateEstimate, RejectsEmptyOrNonFiniteWindows) {
  Track t = noisy_track(5.0, 0.0, 0.0, 1);
  t.position[30] = Vec2(std::nan(""), 0.0);
  EXPECT_THROW(estimate_state(t, 0, 49, 0.1, KalmanSettings{}), std::invalid_argument);
  for (auto& v : t.valid) v = 0;
  EXPECT_THROW(estimate_state(t, 0, 49, 0.1, KalmanSettings{}), std::invalid_argument);
  EXPECT_THROW(estimate_state(t, 0, 99, 0.1, KalmanSettings{}), std::invalid_argument);
}

}  // namespace
}  // namespace prime
