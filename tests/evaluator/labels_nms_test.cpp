#include "evaluator/prediction.h"
#include "evaluator/training_example.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <algorithm>
#include <numeric>
#include <random>

namespace prime {
namespace {

// 1 to max_count endpoints uniform in a square of random side (1 to max_side m), each with
// a score uniform in [0, 1).
std::pair<std::vector<Vec2>, std::vector<double>> random_endpoints(std::mt19937_64& rng, std::size_t max_count,
                                                                  int max_side) {
  const std::size_t n = 1 + rng() % max_count;
  const double side = 1.0 + static_cast<double>(rng() % static_cast<std::uint64_t>(max_side));
  std::vector<Vec2> ends(n);
  std::vector<double> scores(n);
  for (std::size_t i = 0; i < n; ++i) {
    ends[i] = {std::uniform_real_distribution<double>(0, side)(rng), std::uniform_real_distribution<double>(0, side)(rng)};
    scores[i] = std::uniform_real_distribution<double>(0, 1)(rng);
  }
  return {ends, scores};
}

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
    const auto [ends, scores] = random_endpoints(rng, 60, 20);
    const std::size_t n = ends.size();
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
  // Best first: by covered mass (the default), by peak score under NMS.
  for (std::size_t i = 1; i < p.trajectories.size(); ++i)
    EXPECT_GE(p.trajectories[i - 1].probability, p.trajectories[i].probability);
  PredictSettings nms;
  nms.cover_mass = false;
  const Prediction q = make_prediction(s.set, f, scores, nms);
  for (std::size_t i = 1; i < q.trajectories.size(); ++i)
    EXPECT_GE(q.trajectories[i - 1].score, q.trajectories[i].score);
}

// Three candidates 1 m apart with 0.2 each and a lone one with 0.3: the peak score is the
// lone one, the most probability within 2 m is the cluster (0.6).
TEST(EvaluatorMassCover, PicksWhereTheMassIsNotThePeakScore) {
  const std::vector<Vec2> ends = {{0, 0}, {1, 0}, {0, 1}, {10, 0}, {20, 0}};
  const std::vector<double> scores = {0.2, 0.2, 0.2, 0.3, 0.1};
  const ModeChoice cover = greedy_mass_cover(ends, scores, 2, 2.0);
  ASSERT_EQ(cover.picked, (std::vector<std::size_t>{0, 3}));
  EXPECT_NEAR(cover.mass[0], 0.6, 1e-12);
  EXPECT_NEAR(cover.mass[1], 0.3, 1e-12);
  EXPECT_EQ(greedy_nms(ends, scores, 2, 2.0), (std::vector<std::size_t>{3, 0}));

  PredictSettings settings;
  settings.k = 2;
  const ModeChoice chosen = select_modes(ends, scores, settings);
  EXPECT_EQ(chosen.picked, cover.picked);
  settings.cover_mass = false;
  const ModeChoice by_nms = select_modes(ends, scores, settings);
  EXPECT_EQ(by_nms.picked, (std::vector<std::size_t>{3, 0}));
  EXPECT_NEAR(by_nms.mass[0], 0.3, 1e-12);
}

// On a line: A has the highest score, but B beside it holds the most within 1 m (A, B, C);
// picks keep the radius apart, as under NMS. Within 2 m (the default radius) C holds the
// most (A to D), and what is left to fill up to k adds no mass.
TEST(EvaluatorMassCover, PicksTheDensestNeighbourhoodNotThePeakScore) {
  const std::vector<Vec2> ends = {{0, 0}, {0.9, 0}, {1.8, 0}, {3.0, 0}, {10, 0}};
  const std::vector<double> scores = {0.30, 0.05, 0.25, 0.20, 0.20};
  const ModeChoice c = greedy_mass_cover(ends, scores, 3, 1.0);
  ASSERT_EQ(c.picked, (std::vector<std::size_t>{1, 3, 4}));
  const std::vector<double> mass = {0.60, 0.20, 0.20};
  for (std::size_t i = 0; i < mass.size(); ++i) EXPECT_NEAR(c.mass[i], mass[i], 1e-12) << i;

  PredictSettings settings;  // radius: predict.nms_threshold_m = 2 m
  settings.k = 3;
  const ModeChoice wide = select_modes(ends, scores, settings);
  ASSERT_EQ(wide.picked, (std::vector<std::size_t>{2, 4, 0}));
  EXPECT_NEAR(wide.mass[0], 0.80, 1e-12);
  EXPECT_NEAR(wide.mass[1], 0.20, 1e-12);
  EXPECT_EQ(wide.mass[2], 0.0);
  EXPECT_EQ(greedy_nms(ends, scores, 3, 2.0), (std::vector<std::size_t>{0, 3, 4}));
}

// Every pick's mass is exactly the probability within the radius of it that no earlier
// pick covered (0 for the fill-ups); masses never grow; fewer than k only when there are
// fewer candidates.
TEST(EvaluatorMassCover, EachMassIsTheNewlyCoveredProbability) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    auto [ends, scores] = random_endpoints(rng, 80, 25);
    const std::size_t n = ends.size();
    const double total = std::accumulate(scores.begin(), scores.end(), 0.0);
    for (double& x : scores) x /= total;
    const double radius = 2.0;
    const ModeChoice c = greedy_mass_cover(ends, scores, 6, radius);
    ASSERT_EQ(c.picked.size(), std::min<std::size_t>(6, n));
    ASSERT_EQ(c.mass.size(), c.picked.size());
    std::vector<bool> covered(n, false);
    double covered_mass = 0.0;
    for (std::size_t p = 0; p < c.picked.size(); ++p) {
      EXPECT_EQ(std::count(c.picked.begin(), c.picked.end(), c.picked[p]), 1);
      if (p > 0) {
        EXPECT_LE(c.mass[p], c.mass[p - 1] + 1e-12);
      }
      double fresh = 0.0;
      for (std::size_t j = 0; j < n; ++j)
        if (!covered[j] && (ends[j] - ends[c.picked[p]]).norm() <= radius) fresh += scores[j], covered[j] = true;
      EXPECT_NEAR(c.mass[p], fresh, 1e-12);
      covered_mass += fresh;
    }
    EXPECT_LE(covered_mass, 1.0 + 1e-9);
    for (std::size_t p = 0; p < c.picked.size(); ++p)
      for (std::size_t q = p + 1; q < c.picked.size(); ++q)
        if (c.mass[q] > 0.0) {
          EXPECT_GE((ends[c.picked[p]] - ends[c.picked[q]]).norm(), radius);
        }
    // Greedy: no candidate's neighbourhood held more uncovered mass than the first pick's.
    for (std::size_t i = 0; i < n; ++i) {
      double mass = 0.0;
      for (std::size_t j = 0; j < n; ++j)
        if ((ends[j] - ends[i]).norm() <= radius) mass += scores[j];
      EXPECT_LE(mass, c.mass[0] + 1e-12);
    }
  }
}

}  // namespace
}  // namespace prime
