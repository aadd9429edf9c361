// The learning-only regressor's pure parts: its inputs (target frame, history padding,
// paths independent of the constraints), augmentation, truth, and the winner-takes-all
// selection that decides which mode learns from a sample.
#include "baselines/regressor.h"
#include "engine/generator/test_scenes.h"
#include "evaluator/features.h"
#include "pipeline/param_catalog.h"
#include "synth/scene_generator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace prime {
namespace {

using testing::lane_along;
using testing::sample_at_19;
using testing::scene_on_path;
using testing::straight_line;

// One straight lane along +x from (0, 0) to (400, 0); the target drives it at 12 m/s and is
// at x = 60 at t0 = 19.
struct StraightRoad {
  Polyline line = straight_line({0, 0}, {400, 0});
  std::shared_ptr<const LaneMap> map = std::make_shared<const LaneMap>(
      std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  Scene scene = scene_on_path(map, line, 12.0, 60.0);
  PredictionSample sample = sample_at_19();
};

GeneratorSettings default_generator() { return GeneratorSettings::from(default_params()); }

TEST(RegressorSettings, EveryTunableIsDeclaredWithItsDefault) {
  const auto specs = RegressorSettings::param_specs();
  ASSERT_EQ(specs.size(), RegressorSettings{}.values().size());
  for (const auto& spec : specs) EXPECT_EQ(spec.name.rfind("regressor.", 0), 0u) << spec.name;
  const RegressorSettings from_defaults = RegressorSettings::from(default_params());
  EXPECT_EQ(from_defaults.values(), RegressorSettings{}.values());
  EXPECT_EQ(from_defaults.modes, 6u);

  ParamSet params = default_params();
  params.set("regressor.modes", 3);
  params.set("regressor.mlp_hidden", 256);
  const RegressorSettings changed = RegressorSettings::from(params);
  EXPECT_EQ(changed.modes, 3u);
  EXPECT_EQ(changed.mlp_hidden, 256u);
}

TEST(RegressorFeatures, TargetFrameHasTheLastObservedPointAtTheOriginAndXAlongTheHeading) {
  const StraightRoad road;
  const CandidateSet set = generate_candidates(road.scene, road.sample, default_generator());
  ASSERT_FALSE(set.feasible.empty());
  const ModelSettings inputs;
  const RegressorFeatures f = build_regressor_features(road.scene, road.sample, set, inputs);
  ASSERT_EQ(f.history_steps, 20u);
  EXPECT_EQ(f.origin, road.scene.tracks[0].position[19]);
  EXPECT_EQ(f.at(19, 0), 0.0f);
  EXPECT_EQ(f.at(19, 1), 0.0f);
  for (std::size_t t = 0; t < 20; ++t) {
    EXPECT_EQ(f.at(t, 2), 0.0f) << t;  // every step observed
    // 1.2 m per step behind the origin, on the x axis.
    EXPECT_NEAR(f.at(t, 0), -1.2 * (19.0 - static_cast<double>(t)), 1e-3) << t;
    EXPECT_NEAR(f.at(t, 1), 0.0, 1e-3) << t;
  }
  // The lane: waypoints every 2 m from 20 m behind to 120 m ahead of the target's station.
  ASSERT_EQ(f.num_paths, 1u);
  ASSERT_EQ(f.path_points, 71u);
  ASSERT_EQ(f.paths.size(), 71u * 2);
  EXPECT_NEAR(f.paths[0], -20.0, 0.05);
  EXPECT_NEAR(f.paths[10 * 2], 0.0, 0.05);
  EXPECT_NEAR(f.paths[70 * 2], 120.0, 0.05);
  for (std::size_t w = 0; w < 71; ++w) EXPECT_NEAR(f.paths[w * 2 + 1], 0.0, 0.05) << w;
  // to_world undoes to_local.
  const Vec2 p(3.0, -4.0);
  EXPECT_LT((f.to_local(f.to_world(p)) - p).norm(), 1e-9);
}

TEST(RegressorFeatures, OnASynthSceneTheFrameIsTheLastObservedPointWithTheFiltersHeading) {
  // Tracker noise moves the Kalman estimate away from the last point; the frame still sits
  // on the point itself.
  const synth::SynthScene made = synth::generate_scene(7, 2);
  const auto samples = select_samples(made.scene, SampleSettings::from(default_params())).samples;
  ASSERT_FALSE(samples.empty());
  const PredictionSample& sample = samples.front();
  const CandidateSet set = generate_candidates(made.scene, sample, default_generator());
  const RegressorFeatures f = build_regressor_features(made.scene, sample, set, ModelSettings{});
  const Track* target = made.scene.find_track(sample.target_id);
  ASSERT_NE(target, nullptr);
  ASSERT_TRUE(target->valid[sample.t0]);
  EXPECT_EQ(f.origin, target->position[sample.t0]);
  EXPECT_EQ(f.heading, set.state.heading);
  EXPECT_NE(f.origin, set.state.position);
  const std::size_t last = f.history_steps - 1;
  EXPECT_EQ(f.at(last, 0), 0.0f);
  EXPECT_EQ(f.at(last, 1), 0.0f);
  EXPECT_EQ(f.at(last, 2), 0.0f);
  EXPECT_EQ(f.num_paths, std::min(set.paths.size(), ModelSettings{}.max_paths));
}

TEST(RegressorFeatures, PathsStayWhenEveryCandidateIsRejected) {
  const StraightRoad road;
  // A speed limit of 1 m/s rejects every candidate of a target doing 12 m/s.
  GeneratorSettings strict = default_generator();
  strict.constraints.max_speed = 1.0;
  strict.sampling.state_fallback = false;  // the lane path alone, no fallback from the state
  const CandidateSet set = generate_candidates(road.scene, road.sample, strict);
  ASSERT_TRUE(set.feasible.empty());
  ASSERT_FALSE(set.rejected.empty());
  ASSERT_EQ(set.paths.size(), 1u);
  EXPECT_FALSE(set.paths[0].reachable());
  // PRIME's evaluator has nothing to score; the regressor still sees the lane.
  EXPECT_EQ(build_features(road.scene, road.sample, set, ModelSettings{}).num_paths, 0u);
  const RegressorFeatures f = build_regressor_features(road.scene, road.sample, set, ModelSettings{});
  ASSERT_EQ(f.num_paths, 1u);
  EXPECT_EQ(f.path_index, std::vector<std::size_t>{0});
  EXPECT_NEAR(f.paths[10 * 2], 0.0, 0.05);
}

TEST(RegressorFeatures, PathsBeyondMaxPathsAreLeftOut) {
  const StraightRoad road;
  const CandidateSet one = generate_candidates(road.scene, road.sample, default_generator());
  CandidateSet three = one;
  for (int i = 0; i < 2; ++i) {
    three.paths.push_back(one.paths[0]);
    three.references.push_back(one.references[0]);
  }
  ModelSettings inputs;
  inputs.max_paths = 2;
  const RegressorFeatures f = build_regressor_features(road.scene, road.sample, three, inputs);
  EXPECT_EQ(f.num_paths, 2u);
  EXPECT_EQ(f.paths.size(), 2u * f.path_points * 2);
}

TEST(RegressorFeatures, WithoutAnyPathOrStateTheHistoryAloneRemains) {
  // An empty set: the generator failed before its filter (no state, no path).
  const StraightRoad road;
  const CandidateSet nothing;
  const RegressorFeatures f = build_regressor_features(road.scene, road.sample, nothing, ModelSettings{});
  EXPECT_EQ(f.num_paths, 0u);
  EXPECT_TRUE(f.paths.empty());
  EXPECT_EQ(f.origin, road.scene.tracks[0].position[19]);
  // Heading from the observed displacement: along +x.
  EXPECT_NEAR(f.heading, 0.0, 1e-9);
  EXPECT_NEAR(f.at(0, 0), -1.2 * 19.0, 1e-3);
}

TEST(RegressorFeatures, UnobservedStepsTakeTheNearestObservedPointFlagged) {
  StraightRoad road;
  Track& t = road.scene.tracks[0];
  t.valid[0] = t.valid[1] = 0;  // first two unobserved: filled from step 2
  t.valid[10] = 0;              // ties take the earlier neighbour (9)
  t.valid[19] = 0;              // t0 itself unobserved: the frame sits on step 18
  const CandidateSet set = generate_candidates(road.scene, road.sample, default_generator());
  const RegressorFeatures f = build_regressor_features(road.scene, road.sample, set, ModelSettings{});
  EXPECT_EQ(f.origin, t.position[18]);
  EXPECT_EQ(f.at(18, 0), 0.0f);
  for (std::size_t s : {0u, 1u, 10u, 19u}) EXPECT_EQ(f.at(s, 2), 1.0f) << s;
  EXPECT_EQ(f.at(2, 2), 0.0f);
  EXPECT_EQ(f.at(0, 0), f.at(2, 0));
  EXPECT_EQ(f.at(1, 1), f.at(2, 1));
  EXPECT_EQ(f.at(10, 0), f.at(9, 0));
  EXPECT_EQ(f.at(19, 0), f.at(18, 0));
}

TEST(RegressorFeatures, DropAugmentationKeepsTheLastObservedPointAndRefillsFromObservedOnes) {
  const StraightRoad road;
  const CandidateSet set = generate_candidates(road.scene, road.sample, default_generator());
  const RegressorFeatures clean = build_regressor_features(road.scene, road.sample, set, ModelSettings{});

  RegressorFeatures all = clean;
  std::mt19937_64 rng(3);
  drop_history_points(all, 1.0, rng);  // rate 1: everything but the last observed point goes
  for (std::size_t t = 0; t < 19; ++t) {
    EXPECT_EQ(all.at(t, 2), 1.0f) << t;
    EXPECT_EQ(all.at(t, 0), 0.0f) << t;  // filled from the last point, the origin
  }
  EXPECT_EQ(all.at(19, 2), 0.0f);

  RegressorFeatures some = clean, again = clean;
  std::mt19937_64 r1(11), r2(11);
  drop_history_points(some, 0.5, r1);
  drop_history_points(again, 0.5, r2);
  EXPECT_EQ(some.history, again.history);  // the same draws give the same drops
  std::size_t dropped = 0;
  for (std::size_t t = 0; t < 20; ++t) {
    if (some.at(t, 2) == 0.0f) {
      EXPECT_EQ(some.at(t, 0), clean.at(t, 0)) << t;  // kept points are untouched
      continue;
    }
    ++dropped;
    // A refilled point is one of the clean points, never an invented one.
    bool found = false;
    for (std::size_t u = 0; u < 20; ++u) found = found || (some.at(t, 0) == clean.at(u, 0) && some.at(u, 2) == 0.0f);
    EXPECT_TRUE(found) << t;
  }
  EXPECT_GT(dropped, 3u);
  EXPECT_LT(dropped, 17u);
  EXPECT_EQ(some.paths, clean.paths);
}

TEST(RegressorExample, TruthIsTheFutureInTheTargetFrameAndScalesWithTheInputs) {
  const StraightRoad road;
  const CandidateSet set = generate_candidates(road.scene, road.sample, default_generator());
  auto ex = make_regressor_example(road.scene, road.sample, set, ModelSettings{});
  ASSERT_TRUE(ex.has_value());
  ASSERT_EQ(ex->future_steps(), 30u);
  for (std::size_t t = 0; t < 30; ++t) {
    EXPECT_EQ(ex->truth_valid[t], 1u);
    EXPECT_NEAR(ex->truth[2 * t], 1.2 * static_cast<double>(t + 1), 1e-3) << t;
    EXPECT_NEAR(ex->truth[2 * t + 1], 0.0, 1e-3) << t;
  }
  RegressorExample scaled = *ex;
  scale_example(scaled, 2.0);
  EXPECT_FLOAT_EQ(scaled.truth[2 * 29], 2.0f * ex->truth[2 * 29]);
  EXPECT_FLOAT_EQ(scaled.features.at(0, 0), 2.0f * ex->features.at(0, 0));
  EXPECT_FLOAT_EQ(scaled.features.paths[0], 2.0f * ex->features.paths[0]);

  // No truth at the final step: no example.
  StraightRoad cut;
  cut.scene.tracks[0].valid[49] = 0;
  EXPECT_FALSE(make_regressor_example(cut.scene, cut.sample, set, ModelSettings{}).has_value());
}

// Three modes over two steps; truth (1, 0), (2, 0).
//   mode 0: (1, 1), (2, 1)   ADE 1.0   endpoint 1.0 away
//   mode 1: (1, 0), (2, 3)   ADE 1.5   endpoint 3.0 away; exact at step 0
//   mode 2: (1, 0.8), (2, 0.9) ADE 0.85 endpoint 0.9 away
const std::vector<float> kModes = {1, 1, 2, 1, /**/ 1, 0, 2, 3, /**/ 1, 0.8f, 2, 0.9f};
const std::vector<float> kTruth = {1, 0, 2, 0};

TEST(RegressorWinnerTakesAll, TheWinnerIsTheModeWithTheSmallestAde) {
  const std::vector<double> ade = mode_ade(kModes, 3, kTruth, {1, 1});
  EXPECT_NEAR(ade[0], 1.0, 1e-6);
  EXPECT_NEAR(ade[1], 1.5, 1e-6);
  EXPECT_NEAR(ade[2], 0.85, 1e-6);
  EXPECT_EQ(wta_winner(kModes, 3, kTruth, {1, 1}), 2u);
  // Only step 0 valid: mode 1 is exact there and wins.
  EXPECT_EQ(wta_winner(kModes, 3, kTruth, {1, 0}), 1u);
  // Ties go to the first mode.
  const std::vector<float> same = {0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(wta_winner(same, 2, kTruth, {1, 1}), 0u);
}

TEST(RegressorWinnerTakesAll, ErrorsTakeTheBestEndpointAndItsAde) {
  const ForecastErrors e = mode_errors(kModes, 3, kTruth, {1, 1}, 2.0);
  EXPECT_NEAR(e.fde, 0.9, 1e-6);
  EXPECT_NEAR(e.ade, 0.85, 1e-6);
  EXPECT_FALSE(e.miss);
  // Only the first two modes: mode 0's endpoint (1.0) is best; ADE is mode 0's.
  const std::vector<float> two(kModes.begin(), kModes.begin() + 8);
  const ForecastErrors f = mode_errors(two, 2, kTruth, {1, 1}, 0.5);
  EXPECT_NEAR(f.fde, 1.0, 1e-6);
  EXPECT_NEAR(f.ade, 1.0, 1e-6);
  EXPECT_TRUE(f.miss);
}

}  // namespace
}  // namespace prime
