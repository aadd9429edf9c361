#include "generator/candidates.h"
#include "generator/coverage.h"
#include "engine/generator/test_scenes.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace prime {
namespace {

using testing::arc;
using testing::lane_along;
using testing::sample_at_19;
using testing::scene_on_path;
using testing::straight_line;

GeneratorSettings defaults() { return GeneratorSettings::from(default_params()); }

std::size_t count_reason(const CandidateSet& set, RejectReason r) {
  return set.rejected_by_reason[static_cast<std::size_t>(r)];
}

TEST(Candidates, SampleGridIsSpeedsTimesOffsetsPerPath) {
  // One straight 200 m lane, wide drivable area: every candidate is feasible.
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)},
                                             std::vector<DrivableArea>{{1, {{-10, -20}, {250, -20}, {250, 20}, {-10, 20}}}});
  const Scene scene = scene_on_path(map, line, 10.0, 30.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_EQ(set.paths.size(), 1u) << set.failure;
  EXPECT_EQ(set.total_candidates(), 35u * 9u);
  // Every rejection names a limit the recorded state really breaks at the recorded step.
  for (const Candidate& k : set.rejected) {
    ASSERT_GE(k.reject_step, 0);
    const TrajectoryState& st = k.states[static_cast<std::size_t>(k.reject_step)];
    if (k.reason == RejectReason::Acceleration) EXPECT_GT(std::abs(st.accel), 8.0);
    else if (k.reason == RejectReason::Curvature) EXPECT_GT(std::abs(st.kappa), 0.33);
    else ADD_FAILURE() << "unexpected reason " << to_string(k.reason);
  }
  // Along the lane (d_j = 0) only acceleration matters: the quartic from v0 = 10 to v_i with
  // zero end acceleration peaks at 1.5 |v_i - v0| / T, so exactly the end speeds more than
  // 16 m/s away from v0 fail.
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& k : *group)
      if (k.offset_index == 4) EXPECT_EQ(k.feasible(), 1.5 * std::abs(k.end_speed - 10.0) / 3.0 <= 8.0) << k.end_speed;
  EXPECT_NEAR(set.state.speed, 10.0, 0.05);
  const Candidate& c = set.feasible.front();
  ASSERT_EQ(c.states.size(), 30u);
  EXPECT_NEAR(c.states.back().t, 3.0, 1e-12);
  // End conditions reached in Cartesian space: final speed v_i, final offset d_j.
  for (const Candidate& k : set.feasible) {
    EXPECT_NEAR(k.states.back().speed, k.end_speed, 1e-6);
    EXPECT_NEAR(k.states.back().position.y(), k.end_offset, 1e-6);
  }
  // End speeds span [max(0, v0 - 6 T), min(30, v0 + 6 T)] = [0, 28].
  double lo = 1e9, hi = -1e9;
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& k : *group) {
      lo = std::min(lo, k.end_speed);
      hi = std::max(hi, k.end_speed);
    }
  EXPECT_NEAR(lo, 0.0, 1e-9);
  EXPECT_NEAR(hi, 10.0 + 18.0, 0.1);
}

TEST(Candidates, OnACircleAtZeroOffsetCurvatureIsOneOverR) {
  const double R = 50.0;
  const Polyline circle = arc(R, -std::numbers::pi / 2, std::numbers::pi);
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, circle)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, circle, 8.0, 40.0);
  GeneratorSettings settings = defaults();
  settings.sampling.offset_count = 1;  // d_j = 0 only
  settings.sampling.speed_count = 1;   // and v_i = v0
  settings.sampling.speed_span = 0.0;
  // Trust the (noise-free) positions so the estimate starts on the path, d0 = 0; with the
  // default noise model the filter lags outwards on a curve and the lateral profile that
  // brings it back adds its own curvature.
  settings.kalman.position_noise = 0.01;
  settings.kalman.accel_noise = 20.0;
  const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  for (const Candidate& c : set.feasible)
    for (const auto& st : c.states) ASSERT_NEAR(st.kappa, 1.0 / R, 0.002) << "t=" << st.t;
}

// The checks run on the sampled profiles, not on stored states (those are made on first
// read): every verdict must still be the one the states themselves give, per step and by the
// benchmark's spline audit, and a candidate copied out of its set keeps its states.
TEST(Candidates, VerdictsAgreeWithTheStatesMadeOnFirstRead) {
  const double R = 12.0;  // a bend where wide offsets and hard speeds break every limit
  const Polyline bend = arc(R, -std::numbers::pi / 2, std::numbers::pi);
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, bend)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, bend, 6.0, 10.0);
  GeneratorSettings settings = defaults();
  settings.constraints.environment = false;
  settings.sampling.state_fallback = false;
  std::vector<Candidate> kept;
  std::size_t spline_only = 0;
  // The paper's limit, and limits inside the range the candidates bend at (1/14.5 to 1/9.5
  // on the bend, more where they move across it), where the spline through the positions
  // and the states' own curvature fall on either side of the limit for some candidates.
  for (const double limit : {0.33, 0.09, 0.1, 0.11, 0.12, 0.13, 0.14}) {
    settings.constraints.max_curvature = limit;
    const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
    ASSERT_FALSE(set.feasible.empty()) << set.failure;
    ASSERT_FALSE(set.rejected.empty());
    const ConstraintSettings& cs = settings.constraints;
    auto within = [&](const TrajectoryState& st) {
      return st.speed <= cs.max_speed + 1e-9 && std::abs(st.accel) <= cs.max_accel + 1e-9 &&
             std::abs(st.kappa) <= cs.max_curvature + 1e-9;
    };
    auto audit = [&](const Candidate& c) {
      Polyline positions;
      for (const auto& st : c.states) positions.push_back(st.position);
      return max_spline_curvature(positions);
    };
    for (const Candidate& c : set.feasible) {
      ASSERT_EQ(c.states.size(), 30u);
      for (const auto& st : c.states) ASSERT_TRUE(within(st)) << "t=" << st.t << " v=" << st.speed << " a=" << st.accel;
      EXPECT_LE(audit(c), cs.max_curvature + 1e-9);
    }
    for (const Candidate& c : set.rejected) {
      ASSERT_GE(c.reject_step, 0);
      bool earlier_ok = true;
      for (int k = 0; k < c.reject_step; ++k) earlier_ok = earlier_ok && within(c.states[static_cast<std::size_t>(k)]);
      EXPECT_TRUE(earlier_ok) << "a step before the reported one already breaks a limit";
      const bool every_step_ok = std::all_of(c.states.begin(), c.states.end(), within);
      if (every_step_ok) {
        // Only the spline of the whole trajectory can have rejected it.
        ASSERT_EQ(c.reason, RejectReason::Curvature);
        EXPECT_GT(audit(c), cs.max_curvature - 1e-9);
        ++spline_only;
      }
    }
    if (limit == 0.33) kept = {set.feasible.front(), set.rejected.back()};
  }
  // The set is gone; the copies' states are not.
  EXPECT_EQ(kept[0].states.size(), 30u);
  EXPECT_NEAR(kept[0].states.back().t, 3.0, 1e-9);
  EXPECT_TRUE(std::isfinite(kept[1].states.back().position.x()));
  EXPECT_GT(spline_only, 0u) << "near a limit some candidates should be rejected by the spline check alone";
  std::printf("[ info ] candidates rejected by the spline check alone: %zu\n", spline_only);
}

TEST(Candidates, TooSharpTurnIsRejectedForCurvature) {
  // Radius 2.5 m (kappa 0.4 > 0.33) at walking pace: every candidate fails on curvature.
  const Polyline tight = arc(2.5, -std::numbers::pi / 2, 3 * std::numbers::pi / 2, 0.2);
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, tight, 1.0)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, tight, 1.0, 5.0);
  GeneratorSettings settings = defaults();
  settings.constraints.environment = false;
  settings.sampling.offset_count = 1;
  settings.sampling.state_fallback = false;  // the lane path alone
  const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
  ASSERT_GT(set.total_candidates(), 0u) << set.failure;
  EXPECT_TRUE(set.feasible.empty());
  EXPECT_GT(count_reason(set, RejectReason::Curvature), 0u);
  EXPECT_EQ(set.reachable_paths(), 0u);
  ASSERT_FALSE(set.paths.empty());
  EXPECT_FALSE(set.paths[0].reachable());
}

TEST(Candidates, HardBrakeIsRejectedForAcceleration) {
  // 17 m/s down to 0 within 3 s peaks at 1.5 * 17 / 3 = 8.5 m/s^2 > 8.
  const Polyline line = straight_line({0, 0}, {300, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, line, 17.0, 60.0);
  GeneratorSettings settings = defaults();
  settings.sampling.offset_count = 1;
  const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
  ASSERT_FALSE(set.rejected.empty());
  const Candidate* stop = nullptr;
  for (const auto& c : set.rejected)
    if (c.end_speed < 0.5) stop = &c;
  ASSERT_NE(stop, nullptr);
  EXPECT_EQ(stop->reason, RejectReason::Acceleration);
  EXPECT_GE(stop->reject_step, 0);
  EXPECT_GT(std::abs(stop->states[static_cast<std::size_t>(stop->reject_step)].accel), 8.0);
  // Gentle ones stay.
  EXPECT_FALSE(set.feasible.empty());
}

TEST(Candidates, OffsetsBeyondTheRoadAreRejectedAsOffRoad) {
  // Drivable area only 1.5 m either side of the centerline; offsets reach 2.5 m.
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)},
                                             std::vector<DrivableArea>{{1, {{-10, -1.5}, {250, -1.5}, {250, 1.5}, {-10, 1.5}}}});
  const Scene scene = scene_on_path(map, line, 10.0, 30.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  EXPECT_GT(count_reason(set, RejectReason::OffRoad), 0u);
  for (const auto& c : set.rejected) {
    if (c.reason != RejectReason::OffRoad) continue;
    EXPECT_GT(std::abs(c.end_offset), 1.4);
    EXPECT_GT(std::abs(c.states[static_cast<std::size_t>(c.reject_step)].position.y()), 1.5 - 0.2);
  }
  for (const auto& c : set.feasible) EXPECT_LT(std::abs(c.end_offset), 1.5);
}

TEST(Candidates, ParkedCarAheadBlocksTheCandidatesThroughIt) {
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  Scene scene = scene_on_path(map, line, 10.0, 30.0);
  Track parked;
  parked.id = "parked";
  parked.type = AgentType::Vehicle;
  parked.position.assign(50, Vec2(45.0, 0.0));
  parked.heading.assign(50, 0.0);
  parked.velocity.assign(50, Vec2::Zero());
  parked.valid.assign(50, 1);
  parked.has_heading = true;
  scene.tracks.push_back(parked);
  GeneratorSettings settings = defaults();
  settings.constraints.parked_as_obstacles = true;
  const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
  EXPECT_GT(count_reason(set, RejectReason::Obstacle), 0u);
  // No feasible candidate comes within the car's footprint (4.5 x 1.9 m) grown by the 1 m
  // margin.
  for (const auto& c : set.feasible)
    for (const auto& st : c.states)
      EXPECT_FALSE(std::abs(st.position.x() - 45.0) < 3.25 && std::abs(st.position.y()) < 1.95);
  EXPECT_EQ(generate_candidates(scene, sample_at_19(), defaults()).rejected_by_reason[static_cast<std::size_t>(RejectReason::Obstacle)], 0u);
}

TEST(Candidates, BadTargetsGiveAReasonNotACrash) {
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  const GeneratorSettings settings = defaults();
  {  // off the map: no lane path, so candidates on the fallback from its own state
    Scene scene = scene_on_path(map, straight_line({0, 50}, {200, 50}), 10.0, 30.0);
    const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
    EXPECT_TRUE(set.uses_state_fallback());
    EXPECT_NE(set.lane_failure.find("no lane within"), std::string::npos) << set.lane_failure;
    GeneratorSettings no_fallback = settings;
    no_fallback.sampling.state_fallback = false;
    const CandidateSet bare = generate_candidates(scene, sample_at_19(), no_fallback);
    EXPECT_TRUE(bare.feasible.empty());
    EXPECT_NE(bare.failure.find("no lane within"), std::string::npos) << bare.failure;
  }
  {  // stationary target: still on its lane, candidates from rest
    Scene scene = scene_on_path(map, line, 0.0, 30.0);
    const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
    EXPECT_FALSE(set.feasible.empty()) << set.failure;
    EXPECT_LT(set.state.speed, 0.2);
  }
  {  // one observed point
    Scene scene = scene_on_path(map, line, 10.0, 30.0);
    for (std::size_t k = 0; k < 19; ++k) scene.tracks[0].valid[k] = 0;
    const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
    EXPECT_EQ(set.state.observations, 1u);
    EXPECT_FALSE(set.feasible.empty()) << set.failure;
  }
  {  // NaN position
    Scene scene = scene_on_path(map, line, 10.0, 30.0);
    scene.tracks[0].position[10] = Vec2(std::nan(""), 0.0);
    const CandidateSet set = generate_candidates(scene, sample_at_19(), settings);
    EXPECT_TRUE(set.feasible.empty());
    EXPECT_NE(set.failure.find("non-finite"), std::string::npos) << set.failure;
  }
  {  // unknown target
    Scene scene = scene_on_path(map, line, 10.0, 30.0);
    PredictionSample s = sample_at_19();
    s.target_id = "ghost";
    EXPECT_NE(generate_candidates(scene, s, settings).failure.find("no track ghost"), std::string::npos);
  }
}

TEST(Coverage, OracleIsTheClosestEndpoint) {
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, line, 10.0, 30.0);  // ground truth: 10 m/s, d = 0
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  const auto o = oracle(set, scene, sample_at_19());
  ASSERT_TRUE(o);
  EXPECT_LT(o->fde, 0.5);
  EXPECT_LT(o->ade, o->fde + 0.5);
  EXPECT_FALSE(o->miss);
  EXPECT_NEAR(set.feasible[o->index].end_offset, 0.0, 1e-9);
}

}  // namespace
}  // namespace prime
