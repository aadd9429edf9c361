#include "evaluator/evaluator.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <algorithm>
#include <numeric>

namespace prime {
namespace {

using testing::sample_scenes;

// Two samples where the second has more candidates and at least as many agents and
// paths, so batching pads the first in every dimension that can be padded.
std::pair<SampleFeatures, SampleFeatures> small_and_large(const ModelSettings& model) {
  std::vector<SampleFeatures> all;
  for (const auto& s : sample_scenes()) all.push_back(build_features(s.scene, s.sample, s.set, model));
  std::pair<std::size_t, std::size_t> best{0, 0};
  std::size_t best_gap = 0;
  for (std::size_t a = 0; a < all.size(); ++a)
    for (std::size_t b = 0; b < all.size(); ++b) {
      if (all[b].num_candidates <= all[a].num_candidates || all[b].num_agents < all[a].num_agents ||
          all[b].num_paths < all[a].num_paths)
        continue;
      const std::size_t gap = (all[b].num_agents - all[a].num_agents) * 1000 + (all[b].num_paths - all[a].num_paths) * 100 +
                              (all[b].num_candidates - all[a].num_candidates) / 100;
      if (gap > best_gap) best_gap = gap, best = {a, b};
    }
  return {all[best.first], all[best.second]};
}

TEST(EvaluatorNetwork, ParameterCountsOfTheFourVariants) {
  ModelSettings full;
  ModelSettings no_f2f = full, no_sd = full, base = full;
  no_f2f.use_f2f = false;
  no_sd.use_frenet = false;
  base.use_f2f = base.use_frenet = false;
  const std::size_t n_base = Evaluator(base).parameter_count(), n_f2f = Evaluator(no_sd).parameter_count(),
                    n_sd = Evaluator(no_f2f).parameter_count(), n_full = Evaluator(full).parameter_count();
  std::printf("parameters: base %zu, +F2F %zu, +SD %zu, full %zu (paper: 0.69M, 0.72M, 0.99M, 1.02M)\n", n_base, n_f2f,
              n_sd, n_full);
  RecordProperty("parameters_full", std::to_string(n_full));
  EXPECT_LT(n_base, n_f2f);
  EXPECT_LT(n_f2f, n_full);
  EXPECT_LT(n_sd, n_full);
  EXPECT_GT(n_full, 900000u);
  EXPECT_LT(n_full, 1150000u);
}

TEST(EvaluatorNetwork, SoftmaxOverCandidatesSumsToOne) {
  const Evaluator model(testing::tiny_model(), 7);
  for (const auto& s : sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, model.settings());
    const std::vector<float> p = model.score(f);
    ASSERT_EQ(p.size(), f.num_candidates);
    EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-4);
    EXPECT_TRUE(std::all_of(p.begin(), p.end(), [](float x) { return x >= 0.0f; }));
  }
}

void expect_padding_invariant(const ModelSettings& settings) {
  const Evaluator model(settings, 3);
  const auto [small, large] = small_and_large(settings);
  ASSERT_LT(small.num_candidates, large.num_candidates);
  ASSERT_LT(small.num_agents, large.num_agents);
  const std::vector<float> alone = model.score(small);
  const auto batched = model.score_batch({&small, &large});
  ASSERT_EQ(batched[0].size(), alone.size());
  for (std::size_t i = 0; i < alone.size(); ++i) EXPECT_NEAR(batched[0][i], alone[i], 1e-6 + 1e-4 * alone[i]);
  const auto swapped = model.score_batch({&large, &small});
  for (std::size_t i = 0; i < alone.size(); ++i) EXPECT_NEAR(swapped[1][i], alone[i], 1e-6 + 1e-4 * alone[i]);
}

TEST(EvaluatorNetwork, PaddedAgentsAndCandidatesNeverChangeRealScores) {
  expect_padding_invariant(testing::tiny_model());
  ModelSettings no_sd = testing::tiny_model();
  no_sd.use_frenet = false;
  no_sd.use_f2f = false;
  expect_padding_invariant(no_sd);
}

TEST(EvaluatorNetwork, DefaultArchitectureScoresARealisticScene) {
  const Evaluator model(ModelSettings{}, 1);
  const auto& s = sample_scenes().front();
  const Prediction p = model.predict(s.scene, s.sample, s.set, PredictSettings{});
  ASSERT_FALSE(p.trajectories.empty());
  double sum = 0;
  for (const auto& t : p.trajectories) sum += t.probability;
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_NEAR(std::accumulate(p.scores.begin(), p.scores.end(), 0.0), 1.0, 1e-4);
}

}  // namespace
}  // namespace prime
