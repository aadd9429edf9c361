#include "evaluator/prediction.h"
#include "evaluator/training_example.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <algorithm>
#include <numeric>
#include <random>

namespace prime {
namespace {

TEST(EvaluatorLabels, GroundTruthNearestCandidateHasTheLargestLabel) {
  const auto examples = testing::examples_for(ModelSettings{});
  ASSERT_FALSE(examples.empty());
  for (const auto& ex : examples) {
    const std::vector<float> psi = soft_labels(ex.distance, 10.0);
    EXPECT_NEAR(std::accumulate(psi.begin(), psi.end(), 0.0), 1.0, 1e-4);
    const auto nearest = std::min_element(ex.distance.begin(), ex.distance.end()) - ex.distance.begin();
    EXPECT_EQ(std::max_element(psi.begin(), psi.end()) - psi.begin(), nearest);
  }
}

TEST(EvaluatorLabels, SubsamplingKeepsTheNearestCandidates) {
  std::vector<float> distance(500);
  std::mt19937_64 rng(5);
  for (auto& d : distance) d = std::uniform_real_distribution<float>(0.0f, 100.0f)(rng);
  const auto keep = training_candidates(distance, 64, 8, rng);
  ASSERT_EQ(keep.size(), 64u);
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  std::vector<std::size_t> order(distance.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return distance[a] < distance[b]; });
  for (std::size_t i = 0; i < 8; ++i) EXPECT_TRUE(std::binary_search(keep.begin(), keep.end(), order[i]));
  EXPECT_EQ(training_candidates(distance, 0, 8, rng).size(), 500u);
}

TEST(EvaluatorNms, EndpointsStayApartUnlessFewerThanKRemain) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 1 + rng() % 60;
    const double spread = 1.0 + static_cast<double>(rng() % 20);
    std::vector<Vec2> ends(n);
    std::vector<double> scores(n);
    for (std::size_t i = 0; i < n; ++i) {
      ends[i] = {std::uniform_real_distribution<double>(0, spread)(rng), std::uniform_real_distribution<double>(0, spread)(rng)};
      scores[i] = std::uniform_real_distribution<double>(0, 1)(rng);
    }
    const double threshold = 2.0;
    const auto kept = greedy_nms(ends, scores, 6, threshold);
    ASSERT_EQ(kept.size(), std::min<std::size_t>(6, n));
    bool any_close = false;
    for (std::size_t a = 0; a < kept.size(); ++a)
      for (std::size_t b = a + 1; b < kept.size(); ++b) any_close = any_close || (ends[kept[a]] - ends[kept[b]]).norm() < threshold;
    if (any_close) {
      // Allowed only when fewer than K mutually distant endpoints exist in greedy order.
      std::vector<std::size_t> order(n);
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](auto a, auto b) { return scores[a] > scores[b]; });
      std::vector<std::size_t> distant;
      for (std::size_t i : order) {
        bool close = false;
        for (std::size_t j : distant) close = close || (ends[i] - ends[j]).norm() < threshold;
        if (!close) distant.push_back(i);
      }
      EXPECT_LT(distant.size(), 6u);
      for (std::size_t i = 0; i < distant.size(); ++i) EXPECT_EQ(kept[i], distant[i]);
    }
    EXPECT_EQ(kept[0], static_cast<std::size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin()));
  }
}

TEST(EvaluatorNms, PredictionProbabilitiesSumToOne) {
  const auto& s = testing::sample_scenes().front();
  const SampleFeatures f = build_features(s.scene, s.sample, s.set, ModelSettings{});
  std::vector<float> scores(f.num_candidates);
  std::mt19937_64 rng(2);
  for (auto& x : scores) x = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
  const float total = std::accumulate(scores.begin(), scores.end(), 0.0f);
  for (auto& x : scores) x /= total;
  const Prediction p = make_prediction(s.set, f, scores, PredictSettings{});
  ASSERT_EQ(p.trajectories.size(), std::min<std::size_t>(6, f.num_candidates));
  double sum = 0;
  for (const auto& t : p.trajectories) {
    sum += t.probability;
    EXPECT_EQ(t.candidate.states.size(), s.set.feasible[t.candidate_index].states.size());
    EXPECT_EQ(p.scores[t.candidate_index], t.score);
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_EQ(p.scores.size(), s.set.feasible.size());
  for (std::size_t i = 1; i < p.trajectories.size(); ++i)
    EXPECT_GE(p.trajectories[i - 1].score, p.trajectories[i].score);
}

}  // namespace
}  // namespace prime
