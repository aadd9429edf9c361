#include "evaluator/prediction.h"
#include "evaluator/training_example.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <algorithm>
#include <cmath>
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

// Three samples of one kind and one of another: with power 1 each kind carries half the
// loss (2/3 each against 2), with power 0 all weigh 1; always mean 1.
TEST(EvaluatorBalancingWeights, EachGroupWeighsItsSizeToMinusThePowerMeanOne) {
  const std::vector<std::size_t> group = {7, 7, 3, 7};
  const std::vector<float> even = balancing_weights(group, 1.0);
  ASSERT_EQ(even.size(), 4u);
  EXPECT_NEAR(even[0], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(even[1], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(even[2], 2.0, 1e-6);
  EXPECT_NEAR(even[3], 2.0 / 3.0, 1e-6);
  for (float w : balancing_weights(group, 0.0)) EXPECT_FLOAT_EQ(w, 1.0f);
  // Power 1/2: 3^-1/2 and 1, scaled by 4 / (3 * 3^-1/2 + 1) = 4 / 2.732.
  const std::vector<float> half = balancing_weights(group, 0.5);
  EXPECT_NEAR(half[0], 4.0 / (std::sqrt(3.0) * (std::sqrt(3.0) + 1.0)), 1e-6);
  EXPECT_NEAR(half[2], 4.0 / (std::sqrt(3.0) + 1.0), 1e-6);
  EXPECT_NEAR(half[0] * 3 + half[2], 4.0, 1e-5);
  EXPECT_TRUE(balancing_weights({}, 0.5).empty());
  EXPECT_THROW(balancing_weights(group, -0.5), std::invalid_argument);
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
  // Most probable first; with the probabilities the picks' own masses (mass_power 1,
  // spread_power 0), by peak score under NMS.
  for (std::size_t i = 1; i < p.trajectories.size(); ++i)
    EXPECT_GE(p.trajectories[i - 1].probability, p.trajectories[i].probability);
  PredictSettings nms;
  nms.cover_mass = false;
  nms.mass_power = 1.0;
  nms.spread_power = 0.0;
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
  settings.cover_blur_m = 0.0;  // masses at the endpoints, as computed above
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
  settings.cover_blur_m = 0.0;
  const ModeChoice wide = select_modes(ends, scores, settings);
  ASSERT_EQ(wide.picked, (std::vector<std::size_t>{2, 4, 0}));
  EXPECT_NEAR(wide.mass[0], 0.80, 1e-12);
  EXPECT_NEAR(wide.mass[1], 0.20, 1e-12);
  EXPECT_EQ(wide.mass[2], 0.0);
  EXPECT_EQ(greedy_nms(ends, scores, 3, 2.0), (std::vector<std::size_t>{0, 3, 4}));
}

// A candidate's probability in equal shares at its endpoint and at 6 points blur_m around
// it, 60 degrees apart from +x (just the endpoint without blur): the points greedy mass
// cover counts, by the definition in prediction.h.
struct SpreadPoint {
  Vec2 at;
  double mass;
};
std::vector<SpreadPoint> spread(const std::vector<Vec2>& ends, const std::vector<double>& scores, double blur_m) {
  std::vector<SpreadPoint> out;
  for (std::size_t j = 0; j < ends.size(); ++j) {
    if (blur_m == 0.0) {
      out.push_back({ends[j], scores[j]});
      continue;
    }
    out.push_back({ends[j], scores[j] / 7.0});
    for (int q = 0; q < 6; ++q)
      out.push_back({ends[j] + blur_m * Vec2(std::cos(q * M_PI / 3.0), std::sin(q * M_PI / 3.0)), scores[j] / 7.0});
  }
  return out;
}

TEST(EvaluatorMassCover, TheBlurRingIsTheEndpointAndSixPointsOnTheCircle) {
  ASSERT_EQ(blur_ring(0.0), std::vector<Vec2>{Vec2::Zero()});
  const std::vector<Vec2> ring = blur_ring(1.5);
  ASSERT_EQ(ring.size(), 7u);
  EXPECT_EQ(ring[0], Vec2::Zero());
  EXPECT_NEAR((ring[1] - Vec2(1.5, 0.0)).norm(), 0.0, 1e-12);
  for (std::size_t q = 1; q < ring.size(); ++q) {
    EXPECT_NEAR(ring[q].norm(), 1.5, 1e-12) << q;
    EXPECT_NEAR((ring[q] - ring[q % 6 + 1]).norm(), 1.5, 1e-12) << q;  // a hexagon: sides equal to the radius
  }
}

// Two candidates of 0.5, 2.5 m apart, radius 2 m, blur 1 m: around the first, all of its
// own points and one of the other's 7 ((1.5, 0), 1.5 m away) are within the radius, so its
// neighbourhood holds 0.5 + 0.5 / 7; without blur the other lies outside in full.
TEST(EvaluatorMassCover, ABlurredCandidateJustBeyondTheRadiusIsPartlyCovered) {
  const std::vector<Vec2> ends = {{0, 0}, {2.5, 0}};
  const std::vector<double> scores = {0.5, 0.5};
  const ModeChoice sharp = greedy_mass_cover(ends, scores, 1, 2.0, 0.0);
  ASSERT_EQ(sharp.picked, std::vector<std::size_t>{0});
  EXPECT_NEAR(sharp.mass[0], 0.5, 1e-12);
  const ModeChoice blurred = greedy_mass_cover(ends, scores, 2, 2.0, 1.0);
  ASSERT_EQ(blurred.picked, (std::vector<std::size_t>{0, 1}));
  EXPECT_NEAR(blurred.mass[0], 0.5 + 0.5 / 7.0, 1e-12);
  EXPECT_NEAR(blurred.mass[1], 0.5 * 6.0 / 7.0, 1e-12);  // what the first left of the second
}

// Probability along a lane, peaked where the model expects the car (a Gaussian of 3 m over
// endpoints every 0.5 m): without blur the second pick sits 4.5 m from the first, its disc
// just clear of the first one's, and a truth between them off the centre line is missed by
// both; counting each endpoint's mass as spread 1 m closes the second pick in to 3.5 m.
TEST(EvaluatorMassCover, BlurClosesInThePicksAlongALane) {
  std::vector<Vec2> ends;
  std::vector<double> scores;
  for (int i = -30; i <= 30; ++i) {
    const double x = 0.5 * i;
    ends.emplace_back(x, 0.0);
    scores.push_back(std::exp(-0.5 * (x / 3.0) * (x / 3.0)));
  }
  const ModeChoice sharp = greedy_mass_cover(ends, scores, 2, 2.0, 0.0);
  const ModeChoice blurred = greedy_mass_cover(ends, scores, 2, 2.0, 1.0);
  ASSERT_EQ(sharp.picked.size(), 2u);
  ASSERT_EQ(blurred.picked.size(), 2u);
  EXPECT_EQ(ends[sharp.picked[0]], Vec2(0, 0));
  EXPECT_EQ(ends[blurred.picked[0]], Vec2(0, 0));
  EXPECT_DOUBLE_EQ(std::abs(ends[sharp.picked[1]].x()), 4.5);
  EXPECT_DOUBLE_EQ(std::abs(ends[blurred.picked[1]].x()), 3.5);
  // A truth 2.25 m along (halfway to a sharp second pick) and 1 m off the line: 2.46 m from
  // the sharp picks on that side, 1.60 m from the blurred second pick.
  const double side = ends[blurred.picked[1]].x() > 0 ? 1.0 : -1.0;
  const Vec2 truth(side * 2.25, 1.0);
  EXPECT_GT(truth.norm(), 2.0);
  EXPECT_GT((truth - Vec2(side * 4.5, 0.0)).norm(), 2.0);
  EXPECT_LT((truth - ends[blurred.picked[1]]).norm(), 2.0);
}

// Every pick's mass is exactly the probability within the radius of it that no earlier
// pick covered, counted over the spread points (0 for the fill-ups); masses never grow;
// fewer than k only when there are fewer candidates. With and without blur.
TEST(EvaluatorMassCover, EachMassIsTheNewlyCoveredProbability) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    auto [ends, scores] = random_endpoints(rng, 80, 25);
    const std::size_t n = ends.size();
    const double total = std::accumulate(scores.begin(), scores.end(), 0.0);
    for (double& x : scores) x /= total;
    const double radius = 2.0;
    const double blur = trial % 2 == 0 ? 0.0 : 0.7;
    const ModeChoice c = greedy_mass_cover(ends, scores, 6, radius, blur);
    ASSERT_EQ(c.picked.size(), std::min<std::size_t>(6, n));
    ASSERT_EQ(c.mass.size(), c.picked.size());
    const std::vector<SpreadPoint> points = spread(ends, scores, blur);
    std::vector<bool> covered(points.size(), false);
    double covered_mass = 0.0;
    for (std::size_t p = 0; p < c.picked.size(); ++p) {
      EXPECT_EQ(std::count(c.picked.begin(), c.picked.end(), c.picked[p]), 1);
      if (p > 0) {
        EXPECT_LE(c.mass[p], c.mass[p - 1] + 1e-12);
      }
      double fresh = 0.0;
      for (std::size_t j = 0; j < points.size(); ++j)
        if (!covered[j] && (points[j].at - ends[c.picked[p]]).norm() <= radius)
          fresh += points[j].mass, covered[j] = true;
      // A fill-up carries no mass by definition; without blur it also covers nothing new,
      // with blur it may reach the rim of spread points beside an earlier pick.
      if (c.mass[p] > 0.0 || blur == 0.0) {
        EXPECT_NEAR(c.mass[p], fresh, 1e-12) << "blur " << blur;
      }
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
      for (const SpreadPoint& point : points)
        if ((point.at - ends[i]).norm() <= radius) mass += point.mass;
      EXPECT_LE(mass, c.mass[0] + 1e-12);
    }
  }
}

}  // namespace
}  // namespace prime
