// Mode probabilities p_k ~ m_k^a s_k^-b (mode_calibration.h) and their maximum-likelihood
// fit: hand-computed cases, the invariances the definition promises, and a fit that must
// recover the powers that generated its data.
#include "evaluator/mode_calibration.h"
#include "evaluator/prediction.h"
#include "evaluator_fixture.h"

#include <gtest/gtest.h>

#include <numeric>
#include <random>

namespace prime {
namespace {

TEST(ModeProbabilities, MassPowerOneAndNoSpreadIsTheCoveredMassRenormalised) {
  const auto p = mode_probabilities({0.4, 0.2, 0.2, 0.0}, {3.0, 1.0, 9.0, 2.0}, 1.0, 0.0);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_NEAR(p[0], 0.5, 1e-6);
  EXPECT_NEAR(p[1], 0.25, 1e-6);
  EXPECT_NEAR(p[2], 0.25, 1e-6);
  EXPECT_LT(p[3], 1e-5);  // a filler pick of no mass: the floor's vanishing share
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
}

// m = (0.6, 0.4), s = (4, 2) m, a = b = 1: p ~ (0.15, 0.2), so (3/7, 4/7): the central pick
// overtakes the heavier one.
TEST(ModeProbabilities, AHandComputedCaseWhereTheCentralPickOvertakesTheHeavierOne) {
  const auto p = mode_probabilities({0.6, 0.4}, {4.0, 2.0}, 1.0, 1.0);
  EXPECT_NEAR(p[0], 3.0 / 7.0, 1e-12);
  EXPECT_NEAR(p[1], 4.0 / 7.0, 1e-12);
}

TEST(ModeProbabilities, ScalingEverySpreadOrEveryMassChangesNothing) {
  const std::vector<double> m{0.5, 0.3, 0.15, 0.05}, s{2.0, 5.0, 3.5, 8.0};
  const auto p = mode_probabilities(m, s, 0.9, 0.7);
  std::vector<double> s2 = s, m2 = m;
  for (double& v : s2) v *= 7.3;  // another speed or horizon
  for (double& v : m2) v *= 0.2;  // masses of a cover that left mass uncovered
  const auto q = mode_probabilities(m2, s2, 0.9, 0.7);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_NEAR(p[k], q[k], 1e-12) << k;
}

TEST(ModeProbabilities, EveryMassZeroIsUniformAndLengthsMustAgree) {
  const auto p = mode_probabilities({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, 1.0, 0.5);
  for (double v : p) EXPECT_NEAR(v, 1.0 / 3.0, 1e-12);
  EXPECT_TRUE(mode_probabilities({}, {}, 1.0, 0.0).empty());
  EXPECT_THROW(mode_probabilities({0.5, 0.5}, {1.0}, 1.0, 0.0), std::invalid_argument);
}

// Half the probability at the pick, half 5 m away (a 3-4-5 triangle): 2.5 m.
TEST(ModeSpread, IsTheScoreWeightedDistanceToThePick) {
  EXPECT_DOUBLE_EQ(mode_spread({Vec2(0, 0), Vec2(3, 4)}, {0.5, 0.5}, Vec2(0, 0)), 2.5);
  EXPECT_DOUBLE_EQ(mode_spread({Vec2(0, 0), Vec2(3, 4)}, {0.5, 0.5}, Vec2(3, 0)), 0.5 * 3.0 + 0.5 * 4.0);
}

// Cases drawn from the model itself: 6 picks with random masses and spreads, the nearest
// pick drawn from p(a = 0.9, b = 0.7). Maximum likelihood over 4,000 cases must land near
// those powers, from the uncalibrated start (1, 0), with a lower loss.
TEST(ModeCalibrationFit, RecoversThePowersThatGeneratedTheCases) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<ModeCase> cases(4000);
  for (auto& c : cases) {
    for (int k = 0; k < 6; ++k) {
      c.mass.push_back(std::exp(-4.0 * unit(rng)));
      c.spread.push_back(1.0 + 9.0 * unit(rng));
    }
    const auto p = mode_probabilities(c.mass, c.spread, 0.9, 0.7);
    c.nearest = std::discrete_distribution<std::size_t>(p.begin(), p.end())(rng);
  }
  const ModeCalibration fit = fit_mode_calibration(cases);
  EXPECT_TRUE(fit.converged);
  EXPECT_EQ(fit.cases, cases.size());
  EXPECT_NEAR(fit.mass_power, 0.9, 0.1);
  EXPECT_NEAR(fit.spread_power, 0.7, 0.15);
  EXPECT_LT(fit.loss_after, fit.loss_before);
  EXPECT_NEAR(fit.loss_after, mode_log_loss(cases, fit.mass_power, fit.spread_power), 1e-12);
  // The maximum: any nearby powers do worse.
  for (const auto& [da, db] : std::vector<std::pair<double, double>>{{0.05, 0}, {-0.05, 0}, {0, 0.05}, {0, -0.05}})
    EXPECT_GT(mode_log_loss(cases, fit.mass_power + da, fit.spread_power + db), fit.loss_after);
}

TEST(ModeCalibrationFit, SkipsSinglePickCasesAndRejectsBadOnes) {
  std::vector<ModeCase> cases{{{1.0}, {2.0}, 0}};
  EXPECT_THROW(fit_mode_calibration(cases), std::invalid_argument);  // nothing to learn from
  cases.push_back({{0.5, 0.5}, {1.0, 3.0}, 0});
  cases.push_back({{0.5, 0.5}, {1.0, 3.0}, 1});
  const ModeCalibration fit = fit_mode_calibration(cases);
  EXPECT_EQ(fit.cases, 2u);
  EXPECT_NEAR(fit.spread_power, 0.0, 1e-6);  // one of each: the spread tells nothing
  cases.push_back({{0.5, 0.5}, {1.0, 3.0}, 2});
  EXPECT_THROW(fit_mode_calibration(cases), std::invalid_argument);
  EXPECT_THROW(fit_mode_calibration({{{0.5, 0.5}, {1.0}, 0}}), std::invalid_argument);
}

// make_prediction: each trajectory carries its mass and spread, the probabilities are
// mode_probabilities of them, and the list is most probable first.
TEST(ModeProbabilities, APredictionCarriesMassAndSpreadMostProbableFirst) {
  const auto& s = testing::sample_scenes().front();
  const SampleFeatures f = build_features(s.scene, s.sample, s.set, ModelSettings{});
  ASSERT_GE(f.num_candidates, 6u);
  std::vector<float> scores(f.num_candidates);
  std::mt19937_64 rng(5);
  for (auto& x : scores) x = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
  const float total = std::accumulate(scores.begin(), scores.end(), 0.0f);
  for (auto& x : scores) x /= total;
  PredictSettings settings;
  settings.mass_power = 0.9;
  settings.spread_power = 2.0;
  const Prediction p = make_prediction(s.set, f, scores, settings);
  ASSERT_EQ(p.trajectories.size(), 6u);
  std::vector<Vec2> ends;
  std::vector<double> sc;
  for (std::size_t n = 0; n < f.num_candidates; ++n) {
    ends.push_back(f.endpoint(n));
    sc.push_back(scores[n]);
  }
  std::vector<double> mass, spread;
  for (const auto& t : p.trajectories) {
    mass.push_back(t.mass);
    spread.push_back(t.spread_m);
    std::size_t n = 0;
    while (f.candidate_index[n] != t.candidate_index) ++n;
    EXPECT_NEAR(t.spread_m, mode_spread(ends, sc, ends[n]), 1e-9);
  }
  const auto expected = mode_probabilities(mass, spread, 0.9, 2.0);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(p.trajectories[k].probability, expected[k], 1e-12);
    if (k > 0) EXPECT_GE(p.trajectories[k - 1].probability, p.trajectories[k].probability);
  }
}

}  // namespace
}  // namespace prime
