#include "metrics/forecast_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace prime {
namespace {

// Ground truth: 3 points along x at 1 m spacing.
const Polyline kTruth{{1, 0}, {2, 0}, {3, 0}};

Polyline shifted(double dy) { return {{1, dy}, {2, dy}, {3, dy}}; }

TEST(ForecastMetrics, HandComputedCaseWithProbabilities) {
  // Trajectory 0 is 1 m off everywhere, trajectory 1 ends 3 m off but starts on the truth.
  const Polyline ends_off{{1, 0}, {2, 0}, {3, 3}};
  const Forecast f{{shifted(1.0), ends_off}, {0.25, 0.75}};
  const SampleMetrics m = forecast_metrics(f, kTruth, 6);
  EXPECT_EQ(m.k_used, 2u);
  EXPECT_EQ(m.best, 0u);  // best = smallest endpoint error (1 m), not smallest ADE
  EXPECT_DOUBLE_EQ(m.min_fde, 1.0);
  EXPECT_DOUBLE_EQ(m.min_ade, 1.0);
  EXPECT_FALSE(m.miss);
  EXPECT_DOUBLE_EQ(*m.best_probability, 0.25);
  EXPECT_DOUBLE_EQ(*m.p_min_fde, 1.0 - std::log(0.25));
  EXPECT_DOUBLE_EQ(*m.p_min_ade, 1.0 - std::log(0.25));
  EXPECT_DOUBLE_EQ(*m.brier_min_fde, 1.0 + 0.75 * 0.75);
}

TEST(ForecastMetrics, ProbabilityFloorCapsTheLogPenalty) {
  const Forecast f{{shifted(0.0), shifted(5.0)}, {0.01, 0.99}};
  const SampleMetrics m = forecast_metrics(f, kTruth, 6);
  EXPECT_EQ(m.best, 0u);
  EXPECT_DOUBLE_EQ(*m.p_min_fde, 0.0 - std::log(0.05));  // -log 0.01 > -log 0.05
}

TEST(ForecastMetrics, TopKByProbabilityAndRenormalised) {
  // K = 1 keeps the most likely trajectory only, even though another is closer.
  const Forecast f{{shifted(0.0), shifted(2.5)}, {0.4, 0.6}};
  const SampleMetrics m = forecast_metrics(f, kTruth, 1);
  EXPECT_EQ(m.k_used, 1u);
  EXPECT_EQ(m.best, 1u);
  EXPECT_DOUBLE_EQ(m.min_fde, 2.5);
  EXPECT_TRUE(m.miss);
  EXPECT_DOUBLE_EQ(*m.best_probability, 1.0);  // renormalised over the one kept
  EXPECT_DOUBLE_EQ(*m.brier_min_fde, 2.5);
}

TEST(ForecastMetrics, TiesGoToTheFirstAndKLargerThanTheForecastUsesAll) {
  const Forecast f{{shifted(1.0), shifted(-1.0), shifted(3.0)}, {}};
  const SampleMetrics m = forecast_metrics(f, kTruth, 6);
  EXPECT_EQ(m.k_used, 3u);
  EXPECT_EQ(m.best, 0u);
  EXPECT_FALSE(m.p_min_ade.has_value());
  // Probabilities tied too: the stable order keeps the given one.
  const Forecast g{{shifted(2.0), shifted(-2.0)}, {0.5, 0.5}};
  EXPECT_EQ(forecast_metrics(g, kTruth, 1).best, 0u);
}

TEST(ForecastMetrics, MissIsStrictlyBeyondTheThreshold) {
  EXPECT_FALSE(forecast_metrics({{shifted(2.0)}, {}}, kTruth, 6).miss);
  EXPECT_TRUE(forecast_metrics({{shifted(2.0001)}, {}}, kTruth, 6).miss);
}

TEST(ForecastMetrics, BadForecastsAreClearErrors) {
  EXPECT_THROW(forecast_metrics({{}, {}}, kTruth, 6), MetricsError);
  EXPECT_THROW(forecast_metrics({{shifted(0)}, {0.5}}, kTruth, 6), MetricsError);  // sums to 0.5
  EXPECT_THROW(forecast_metrics({{shifted(0), shifted(1)}, {1.0}}, kTruth, 6), MetricsError);
  EXPECT_THROW(forecast_metrics({{shifted(0)}, {-1.0}}, kTruth, 6), MetricsError);
  EXPECT_THROW(forecast_metrics({{Polyline{{0, 0}}}, {}}, kTruth, 6), MetricsError);
  EXPECT_THROW(forecast_metrics({{Polyline{{0, 0}, {1, NAN}, {2, 0}}}, {}}, kTruth, 6), MetricsError);
  try {
    forecast_metrics({{shifted(0)}, {0.7}}, kTruth, 6);
  } catch (const MetricsError& e) {
    EXPECT_NE(std::string(e.what()).find("sum to 0.7"), std::string::npos) << e.what();
  }
}

TEST(ForecastMetrics, TotalsAreMeansOverSamples) {
  MetricTotals t;
  t.add(forecast_metrics({{shifted(1.0)}, {1.0}}, kTruth, 6));
  t.add(forecast_metrics({{shifted(3.0)}, {1.0}}, kTruth, 6));
  const MetricTotals m = t.mean();
  EXPECT_EQ(m.samples, 2u);
  EXPECT_DOUBLE_EQ(m.min_fde, 2.0);
  EXPECT_DOUBLE_EQ(m.miss_rate, 0.5);
  EXPECT_DOUBLE_EQ(m.brier_min_fde, 2.0);
}

TEST(SplineCurvature, StraightLineIsZeroAndCircleIsOneOverR) {
  Polyline line;
  for (int i = 0; i < 30; ++i) line.emplace_back(0.7 * i, 0.3 * i);
  EXPECT_NEAR(max_spline_curvature(line), 0.0, 1e-12);
  for (double R : {2.0, 10.0, 50.0}) {
    Polyline arc;
    for (int i = 0; i < 30; ++i) arc.emplace_back(R * std::cos(0.05 * i), R * std::sin(0.05 * i));
    EXPECT_NEAR(max_spline_curvature(arc), 1.0 / R, 0.01 / R) << R;
  }
  Polyline tight;
  for (int i = 0; i < 30; ++i) tight.emplace_back(2.0 * std::cos(0.2 * i), 2.0 * std::sin(0.2 * i));
  EXPECT_TRUE(is_infeasible(tight));
  // Three points: one parabola y = x^2 through (-1, 1), (0, 0), (1, 1) has curvature 2 at 0.
  EXPECT_NEAR(max_spline_curvature({{-1, 1}, {0, 0}, {1, 1}}), 2.0, 1e-9);
  EXPECT_FALSE(is_infeasible(line));
  // A standing vehicle (repeated points) has no curvature, not an infinite one.
  EXPECT_EQ(max_spline_curvature(Polyline(30, Vec2(4, 5))), 0.0);
}

}  // namespace
}  // namespace prime
