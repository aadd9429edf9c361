#include "baselines/baselines.h"
#include "engine/generator/test_scenes.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

namespace prime {
namespace {

using testing::lane_along;
using testing::sample_at_19;
using testing::scene_on_path;
using testing::straight_line;

TEST(ConstantVelocity, NeverMissesOnAConstantSpeedStraightRoad) {
  const Polyline line = straight_line({0, 0}, {400, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  MetricTotals totals;
  for (double speed : {2.0, 8.0, 15.0, 25.0}) {
    const Scene scene = scene_on_path(map, line, speed, 60.0);
    const PredictionSample s = sample_at_19();
    const TargetState state = estimate_state(scene.tracks[0], s.first_step(), s.t0, scene.dt, KalmanSettings{});
    const Forecast f = constant_velocity_forecast(state, s.future_steps, scene.dt);
    ASSERT_EQ(f.trajectories[0].size(), 30u);
    totals.add(forecast_metrics(f, *ground_truth(scene, s), 6));
  }
  const MetricTotals m = totals.mean();
  EXPECT_EQ(m.miss_rate, 0.0);
  EXPECT_LT(m.min_fde, 0.05);
}

TEST(LaneFollowingRanker, RanksTheConstantSpeedLaneCentreFirst) {
  const Polyline line = straight_line({0, 0}, {400, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)}, std::vector<DrivableArea>{});
  const Scene scene = scene_on_path(map, line, 12.0, 60.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), GeneratorSettings::from(default_params()));
  const RankedCandidates r = rank_by_lane_following(set, 6, 2.0);
  ASSERT_EQ(r.chosen.size(), 6u);
  EXPECT_EQ(r.chosen.front(), r.reference);
  EXPECT_NEAR(set.feasible[r.reference].end_offset, 0.0, 1e-9);
  EXPECT_NEAR(set.feasible[r.reference].end_speed, 12.0, 0.5);
  double total = 0.0;
  for (std::size_t i = 0; i < r.probabilities.size(); ++i) {
    total += r.probabilities[i];
    if (i > 0) EXPECT_LE(r.probabilities[i], r.probabilities[i - 1] + 1e-12);
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  for (std::size_t a = 0; a < r.chosen.size(); ++a)
    for (std::size_t b = a + 1; b < r.chosen.size(); ++b)
      EXPECT_GE((set.feasible[r.chosen[a]].states.back().position - set.feasible[r.chosen[b]].states.back().position).norm(), 2.0);
  EXPECT_TRUE(rank_by_lane_following(CandidateSet{}, 6, 2.0).chosen.empty());
}

}  // namespace
}  // namespace prime
