#include "evaluator/features.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <cmath>

namespace prime {
namespace {

using testing::sample_scenes;

TEST(EvaluatorFeatures, TargetCentredFrameAndShapes) {
  ASSERT_FALSE(sample_scenes().empty());
  const ModelSettings model;
  for (const auto& s : sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, model);
    ASSERT_GT(f.num_candidates, 0u) << s.scene.id;
    EXPECT_EQ(f.tracks.size(), f.num_paths * f.num_agents * f.history_steps * kTrackChannels);
    EXPECT_EQ(f.futures.size(), f.num_candidates * f.future_steps * kFutureChannels);
    EXPECT_EQ(f.paths.size(), f.num_paths * model.path_points() * 2);
    EXPECT_EQ(f.agent_ids.at(0), s.sample.target_id);
    EXPECT_LE(f.num_agents, model.max_agents);
    EXPECT_LE(f.num_paths, model.max_paths);
    // The target's last point sits near the origin (the Kalman estimate), and the first
    // candidate step moves along +x.
    const std::size_t last = f.history_steps - 1;
    EXPECT_LT(std::hypot(f.track(0, 0, last, 0), f.track(0, 0, last, 1)), 1.5) << s.scene.id;
    for (std::size_t n = 0; n < f.num_candidates; ++n) {
      EXPECT_LT(std::abs(f.future(n, 0, 1)), 1.0);
      EXPECT_GT(f.future(n, 0, 0), -0.5);
      EXPECT_LT(f.candidate_path[n], static_cast<std::int64_t>(f.num_paths));
    }
    // s is measured from the target's station: near 0 at the current step.
    for (std::size_t j = 0; j < f.num_paths; ++j) EXPECT_LT(std::abs(f.track(j, 0, last, 2)), 1.5);
  }
}

TEST(EvaluatorFeatures, PathsHaveWaypointsEveryTwoMetres) {
  const auto& s = sample_scenes().front();
  const ModelSettings model;
  const SampleFeatures f = build_features(s.scene, s.sample, s.set, model);
  for (std::size_t j = 0; j < f.num_paths; ++j) {
    for (std::size_t w = 1; w < f.path_points; ++w) {
      const float* a = &f.paths[(j * f.path_points + w - 1) * 2];
      const float* b = &f.paths[(j * f.path_points + w) * 2];
      EXPECT_NEAR(std::hypot(b[0] - a[0], b[1] - a[1]), 2.0, 0.15);
    }
  }
}

TEST(EvaluatorFeatures, DropAugmentationKeepsLastObservedAndFillsFromNearest) {
  const auto& s = sample_scenes().front();
  const SampleFeatures clean = build_features(s.scene, s.sample, s.set, ModelSettings{});
  SampleFeatures f = clean;
  std::mt19937_64 rng(3);
  drop_track_points(f, 0.6, rng);
  std::size_t dropped = 0;
  for (std::size_t a = 0; a < f.num_agents; ++a) {
    int last_observed = -1;
    for (std::size_t t = 0; t < f.history_steps; ++t)
      if (clean.track(0, a, t, 4) == 0.0f) last_observed = static_cast<int>(t);
    ASSERT_GE(last_observed, 0);
    EXPECT_EQ(f.track(0, a, static_cast<std::size_t>(last_observed), 4), 0.0f) << "last observed point dropped";
    for (std::size_t t = 0; t < f.history_steps; ++t) {
      for (std::size_t j = 0; j < f.num_paths; ++j) EXPECT_EQ(f.track(j, a, t, 4), f.track(0, a, t, 4));
      if (f.track(0, a, t, 4) == 0.0f) {
        EXPECT_EQ(f.track(0, a, t, 0), clean.track(0, a, t, 0));
        continue;
      }
      dropped += clean.track(0, a, t, 4) == 0.0f;
      // A padded step copies some observed step of this track exactly.
      bool copies_observed = false;
      for (std::size_t u = 0; u < f.history_steps; ++u)
        copies_observed = copies_observed || (f.track(0, a, u, 4) == 0.0f && f.track(0, a, u, 0) == f.track(0, a, t, 0) &&
                                              f.track(0, a, u, 1) == f.track(0, a, t, 1));
      EXPECT_TRUE(copies_observed);
    }
  }
  EXPECT_GT(dropped, 0u);
}

TEST(EvaluatorFeatures, CollatePadsAndMasks) {
  const auto& a = sample_scenes().front();
  const auto& b = sample_scenes().back();
  const SampleFeatures fa = build_features(a.scene, a.sample, a.set, ModelSettings{});
  const SampleFeatures fb = build_features(b.scene, b.sample, b.set, ModelSettings{});
  const FeatureBatch batch = collate({&fa, &fb});
  EXPECT_EQ(batch.num_candidates, std::max(fa.num_candidates, fb.num_candidates));
  EXPECT_EQ(batch.num_agents, std::max(fa.num_agents, fb.num_agents));
  float real = 0;
  for (float m : batch.candidate_mask) real += m;
  EXPECT_EQ(real, static_cast<float>(fa.num_candidates + fb.num_candidates));
  EXPECT_EQ(batch.agent_mask[fa.num_agents - 1], 1.0f);
  if (fa.num_agents < batch.num_agents) EXPECT_EQ(batch.agent_mask[fa.num_agents], 0.0f);
}

// A target observed for 5 steps at 1 m per step along +x, ending at the origin, and two
// candidates on one path: one keeps that speed, one accelerates.
SampleFeatures straight_target_with_two_candidates() {
  SampleFeatures f;
  f.num_paths = 1;
  f.num_agents = 1;
  f.history_steps = 5;
  f.future_steps = 3;
  f.num_candidates = 2;
  f.tracks.assign(f.history_steps * kTrackChannels, 0.0f);
  for (std::size_t t = 0; t < f.history_steps; ++t) f.track(0, 0, t, 0) = static_cast<float>(t) - 4.0f;
  f.futures.assign(f.num_candidates * f.future_steps * kFutureChannels, 0.0f);
  const float steady[] = {1, 2, 3}, faster[] = {1, 3, 6};
  for (std::size_t t = 0; t < f.future_steps; ++t) {
    f.future(0, t, 0) = f.future(0, t, 2) = steady[t];
    f.future(1, t, 0) = f.future(1, t, 2) = faster[t];
    f.future(1, t, 3) = 0.5f * static_cast<float>(t + 1);
  }
  f.candidate_path = {0, 0};
  f.candidate_index = {0, 1};
  return f;
}

TEST(EvaluatorFeatures, CandidateSummaryOfAHandComputedCase) {
  const SampleFeatures f = straight_target_with_two_candidates();
  // Constant velocity: every speed covers 3 m over the 3 steps, and the end point is the
  // constant-velocity one.
  const std::array<float, kSummaryChannels> steady = {3, 0, 3, 0, 3, 3, 3, 0, 0, 0, 0};
  EXPECT_EQ(candidate_summary(f, 0), steady);
  // Accelerating from 1 to 3 m per step: 6 m out, 1.5 m to the side in d; the end speed
  // covers 9 m over the horizon, 6 more than the current one; 3 m beyond constant velocity.
  const std::array<float, kSummaryChannels> faster = {6, 0, 6, 1.5f, 3, 9, 3, 6, 3, 0, 3};
  EXPECT_EQ(candidate_summary(f, 1), faster);
  // Scaling augmentation scales the summary with the coordinates.
  SampleFeatures scaled = f;
  scale_features(scaled, 2.0);
  const auto doubled = candidate_summary(scaled, 1);
  for (std::size_t c = 0; c < kSummaryChannels; ++c) EXPECT_FLOAT_EQ(doubled[c], 2.0f * faster[c]) << c;
}

TEST(EvaluatorFeatures, CollateCarriesEachCandidatesSummaryAndZerosForPadding) {
  const SampleFeatures two = straight_target_with_two_candidates();
  const SampleFeatures one = select_candidates(two, {1});
  const FeatureBatch batch = collate({&one, &two});
  ASSERT_EQ(batch.summaries.size(), 2 * 2 * kSummaryChannels);
  const auto row = [&](std::size_t b, std::size_t n) {
    return std::vector<float>(batch.summaries.begin() + static_cast<long>((b * 2 + n) * kSummaryChannels),
                              batch.summaries.begin() + static_cast<long>((b * 2 + n + 1) * kSummaryChannels));
  };
  const auto expected = [](const SampleFeatures& f, std::size_t n) {
    const auto s = candidate_summary(f, n);
    return std::vector<float>(s.begin(), s.end());
  };
  EXPECT_EQ(row(0, 0), expected(two, 1));
  EXPECT_EQ(row(0, 1), std::vector<float>(kSummaryChannels, 0.0f));  // padding
  EXPECT_EQ(row(1, 0), expected(two, 0));
  EXPECT_EQ(row(1, 1), expected(two, 1));
}

}  // namespace
}  // namespace prime
