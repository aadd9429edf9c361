// Motion the lane paths do not hold: the reference from the target's own state beside them,
// and lanes beside the roots that only the geometry links. Each on a hand-made scene
// described where it is built.
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "engine/generator/test_scenes.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>

namespace prime {
namespace {

using testing::arc;
using testing::lane_along;
using testing::sample_at_19;
using testing::straight_line;

GeneratorSettings defaults() { return GeneratorSettings::from(default_params()); }

// A left-turn lane: straight along +x to x = 10, then a quarter circle of radius R to the
// left (centre (10, R)), then straight along +y. Road surface everywhere around.
std::shared_ptr<const LaneMap> left_turn_map(double R = 8.0) {
  Polyline line = straight_line({-60, 0}, {10, 0});
  Polyline turn = arc(R, -0.5 * std::numbers::pi, 0.0);
  for (Vec2& p : turn) p += Vec2(10.0, R);
  line.insert(line.end(), turn.begin() + 1, turn.end());
  const Polyline up = straight_line({10 + R, R}, {10 + R, 80});
  line.insert(line.end(), up.begin() + 1, up.end());
  return std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)},
                                         std::vector<DrivableArea>{{1, {{-70, -30}, {60, -30}, {60, 90}, {-70, 90}}}});
}

// A car at 5 m/s along +x that, at t0 (x = 8, just before a tight turn of radius 4 m),
// brakes at 1.5 m/s^2 and rolls on straight ahead 8 m to walking pace: it pulls deep into
// the intersection to wait there, as the drivers at the German inD intersection do. The
// lane bends away under it. (With the turn's radius 8 m, or a shorter stop, the lane's own
// candidates reach such a stop: they hold an offset of up to d_lane / 2 and bend within the
// limits, once the reference path is smooth between its stations.)
Scene waiting_to_turn() {
  double x = 8.0 - 5.0 * 1.9, v = 5.0;
  return testing::scene_with_target(left_turn_map(4.0), [&](std::size_t k) {
    if (k > 19) v = std::max(0.0, v - 0.15);
    if (k > 0) x += (k > 19 ? v : 5.0) * 0.1;
    return testing::TargetStep{Vec2(x, 0.0), 0.0, Vec2(v, 0.0)};
  });
}

TEST(StateBesideLanes, ACarWaitingInsideTheIntersectionIsCoveredByItsOwnHeading) {
  const Scene scene = waiting_to_turn();
  GeneratorSettings lanes_only = defaults();
  lanes_only.sampling.state_beside_lanes = false;
  const CandidateSet without = generate_candidates(scene, sample_at_19(), lanes_only);
  ASSERT_FALSE(without.feasible.empty());
  EXPECT_FALSE(without.uses_state_fallback());
  const auto missed = oracle(without, scene, sample_at_19());
  ASSERT_TRUE(missed);
  // On the turning lane alone the stop straight ahead is out of reach: a profile must align
  // with the lane by its end, and 8 m on the lane has turned away by more than 90 degrees.
  EXPECT_GT(missed->fde, 1.0);
  EXPECT_FALSE(without.truth.rejected());  // the constraints do not reject what it did

  const CandidateSet with = generate_candidates(scene, sample_at_19(), defaults());
  EXPECT_TRUE(with.uses_state_fallback());
  ASSERT_EQ(with.paths.size(), 2u);
  EXPECT_EQ(with.paths[0].origin, PathOrigin::Lanes);
  EXPECT_EQ(with.paths[1].origin, PathOrigin::EstimatedState);
  const auto best = oracle(with, scene, sample_at_19());
  ASSERT_TRUE(best);
  EXPECT_LT(best->fde, 1.0) << "without: " << missed->fde;
  EXPECT_GT(missed->fde, 2.0) << "with: " << best->fde;
  EXPECT_LT(best->fde, missed->fde);
  // The lane's own candidates are those of the lane path alone: the state path only adds.
  std::size_t on_lane = 0;
  for (const Candidate& c : with.feasible) on_lane += c.path == 0;
  EXPECT_EQ(on_lane, without.feasible.size());
}

TEST(StateBesideLanes, ACarFollowingItsLaneGetsNoSecondPath) {
  // The same lane, the car driving its centreline at 10 m/s far before the turn: its own
  // heading keeps its offset on the lane over all the distance the candidates drive.
  Scene scene = testing::scene_on_path(left_turn_map(), straight_line({-60, 0}, {10, 0}), 10.0, 5.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_FALSE(set.feasible.empty());
  EXPECT_FALSE(set.uses_state_fallback());
  EXPECT_EQ(set.paths.size(), 1u);
}

// Two parallel straight lanes along +x that share the boundary y = 1.75 (lane 1 centred on
// y = 0, lane 2 on y = 3.5), with no neighbour link in the map; `gap` moves lane 2 further.
std::shared_ptr<const LaneMap> unlinked_lanes(double gap) {
  LaneSegment a = lane_along(1, straight_line({-50, 0}, {250, 0}));
  LaneSegment b = lane_along(2, straight_line({-50, 3.5 + gap}, {250, 3.5 + gap}));
  return std::make_shared<const LaneMap>(std::vector<LaneSegment>{a, b},
                                         std::vector<DrivableArea>{{1, {{-60, -20}, {260, -20}, {260, 30}, {-60, 30}}}});
}

bool has_root(const CandidateSet& set, LaneId id) {
  return std::any_of(set.paths.begin(), set.paths.end(), [&](const PathSummary& p) { return p.root == id; });
}

TEST(BoundaryNeighbours, ALaneThatSharesTheBoundaryIsANeighbourThoughTheMapLinksNone) {
  // The target drives lane 1's centreline: lane 2's centreline is 3.5 m away, beyond the
  // 2.5 m root radius, so only the shared boundary makes it a root (a lane change).
  Scene scene = testing::scene_on_path(unlinked_lanes(0.0), straight_line({-50, 0}, {250, 0}), 10.0, 40.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  EXPECT_TRUE(has_root(set, 1));
  EXPECT_TRUE(has_root(set, 2));
  // A lane 3 m further across shares no boundary: no neighbour.
  scene.map = unlinked_lanes(3.0);
  EXPECT_FALSE(has_root(generate_candidates(scene, sample_at_19(), defaults()), 2));
  // Switched off with the other neighbour roots.
  scene.map = unlinked_lanes(0.0);
  GeneratorSettings off = defaults();
  off.paths.neighbour_roots = false;
  EXPECT_FALSE(has_root(generate_candidates(scene, sample_at_19(), off), 2));
}

TEST(BoundaryNeighbours, ALaneDrivenTheOtherWayIsNoNeighbour) {
  LaneSegment a = lane_along(1, straight_line({-50, 0}, {250, 0}));
  LaneSegment b = lane_along(2, straight_line({250, 3.5}, {-50, 3.5}));
  Scene scene = testing::scene_on_path(
      std::make_shared<const LaneMap>(std::vector<LaneSegment>{a, b},
                                      std::vector<DrivableArea>{{1, {{-60, -20}, {260, -20}, {260, 30}, {-60, 30}}}}),
      straight_line({-50, 0}, {250, 0}), 10.0, 40.0);
  EXPECT_FALSE(has_root(generate_candidates(scene, sample_at_19(), defaults()), 2));
}

}  // namespace
}  // namespace prime
