// Low speed (lateral profiles in arc length) and targets off the lane graph (a reference
// from the estimated state), on hand-made scenes described where they are built.
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "engine/generator/test_scenes.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

#include <numbers>

namespace prime {
namespace {

using testing::arc;
using testing::lane_along;
using testing::sample_at_19;
using testing::straight_line;

GeneratorSettings defaults() { return GeneratorSettings::from(default_params()); }

// One straight lane along y = 0 from x = -50 to 250, road 20 m either side.
std::shared_ptr<const LaneMap> straight_map(double half_width = 1.75) {
  const Polyline line = straight_line({-50, 0}, {250, 0});
  return std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line, half_width)},
                                         std::vector<DrivableArea>{{1, {{-60, -20}, {260, -20}, {260, 20}, {-60, 20}}}});
}

// A target at (x0, y0) heading along +x, creeping at `speed` over the history, then
// accelerating at 2 m/s^2 along the lane: a car pulling away.
Scene pulling_away(double y0, double speed) {
  double x = 10.0 - speed * 1.9;
  return testing::scene_with_target(straight_map(), [&](std::size_t k) {
    const double v = k <= 19 ? speed : speed + 2.0 * 0.1 * static_cast<double>(k - 19);
    if (k > 0) x += v * 0.1;
    return testing::TargetStep{Vec2(x, y0), 0.0, Vec2(v, 0.0)};
  });
}

std::size_t feasible_changing_lane(const CandidateSet& set, double d0) {
  std::size_t n = 0;
  for (const Candidate& c : set.feasible) n += std::abs(c.end_offset - d0) > 1.0;
  return n;
}

// A car standing on a lane that bends at radius 12 m (curvature 0.083, a quarter of the
// limit) pulls away along it, its acceleration rising from zero at 1.5 m/s^3. Curvature is
// a property of the path: the candidates that follow the lane bend at its curvature however
// slowly they start, so none is rejected for curvature (measured through a spline in time,
// their first knot read 79 times the path's curvature and all of them failed).
TEST(LowSpeed, ACarPullingAwayFromRestAlongABendIsNotRejectedForCurvature) {
  const double R = 12.0, s0 = 10.0, jerk = 1.5;
  Polyline bend = arc(R, -0.5 * std::numbers::pi - 40.0 / R, -0.5 * std::numbers::pi + 60.0 / R);
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, bend)},
                                             std::vector<DrivableArea>{{1, {{-40, -40}, {40, -40}, {40, 40}, {-40, 40}}}});
  const Scene scene = testing::scene_with_target(map, [&](std::size_t k) {
    const double t = 0.1 * (static_cast<double>(k) - 19.0);
    const double s = t <= 0.0 ? s0 : s0 + jerk * t * t * t / 6.0, v = t <= 0.0 ? 0.0 : 0.5 * jerk * t * t;
    const double a = -0.5 * std::numbers::pi + s / R, heading = a + 0.5 * std::numbers::pi;
    return testing::TargetStep{Vec2(R * std::cos(a), R * std::sin(a)), heading, v * Vec2(std::cos(heading), std::sin(heading))};
  });
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  ASSERT_FALSE(set.paths.empty());
  EXPECT_EQ(set.paths[0].origin, PathOrigin::Lanes);
  EXPECT_TRUE(set.paths[0].arc_length_lateral);
  EXPECT_FALSE(set.truth.rejected());
  // Those that keep the target's offset on the lane (the reference is its smoothed centreline).
  const double d0 = set.references[0].reference.project(set.state.position).d;
  std::size_t on_lane = 0, bent_too_far = 0;
  for (const std::vector<Candidate>* cs : {&set.feasible, &set.rejected})
    for (const Candidate& c : *cs) {
      if (c.path != 0 || std::abs(c.end_offset - d0) > 1e-6 || c.end_speed > 8.0) continue;
      ++on_lane;
      bent_too_far += c.reason == RejectReason::Curvature;
    }
  EXPECT_GT(on_lane, 5u);
  EXPECT_EQ(bent_too_far, 0u) << "of " << on_lane << " candidates that keep to the lane's centre";
  const auto best = oracle(set, scene, sample_at_19());
  ASSERT_TRUE(best);
  EXPECT_FALSE(best->miss) << best->fde;
}

TEST(LowSpeed, ACarPullingAwayOffCentreGetsFeasibleCandidatesAndKeepsItsOffset) {
  // The case: 0.27 m/s, 0.3 m off the lane's centre.
  const Scene scene = pulling_away(0.3, 0.27);
  const GeneratorSettings s = defaults();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), s);
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  ASSERT_EQ(set.paths.size(), 1u);
  EXPECT_TRUE(set.paths[0].arc_length_lateral);
  // The current offset is one of the end offsets, and keeping it is feasible.
  bool keeps = false;
  for (const Candidate& c : set.feasible) keeps = keeps || std::abs(c.end_offset - set.feasible.front().states.front().d) < 0.05;
  EXPECT_TRUE(keeps);
  // No reverse, no curvature beyond the limit anywhere, stopping or starting.
  for (const Candidate& c : set.feasible)
    for (const TrajectoryState& st : c.states) {
      ASSERT_LE(std::abs(st.kappa), s.constraints.max_curvature);
      ASSERT_GE(st.speed, 0.0);
    }
  // Nor a sideways move the steps do not see: a profile that stops within the first step
  // (at 0.32 m/s, after a centimetre) keeps its offset, since no path bends that fast. By the
  // first step no candidate is further from the target than it can drive within the limits.
  const double reach = (set.state.speed + s.constraints.max_accel * 0.1) * 0.1;
  for (const Candidate& c : set.feasible)
    ASSERT_LE((c.states.front().position - set.state.position).norm(), reach + 0.01)
        << "end offset " << c.end_offset << ", stop at " << c.stop_time << " s";
  // d(s) spreads a lane change over the distance driven; d(t) bends hard while the car
  // still creeps, so in time no candidate moves a metre sideways.
  GeneratorSettings in_time = s;
  in_time.sampling.low_speed = 0.0;
  in_time.sampling.stop_profiles = false;  // profiles that stop are d(s) too
  const CandidateSet timed = generate_candidates(scene, sample_at_19(), in_time);
  EXPECT_FALSE(timed.paths[0].arc_length_lateral);
  EXPECT_GT(feasible_changing_lane(set, 0.3), 0u);
  EXPECT_EQ(feasible_changing_lane(timed, 0.3), 0u);
  EXPECT_GT(set.feasible.size(), timed.feasible.size());
  // And the truth (straight on at 0.3 m, accelerating) is covered.
  const auto best = oracle(set, scene, sample_at_19());
  ASSERT_TRUE(best);
  EXPECT_LT(best->fde, 1.0);
}

TEST(LowSpeed, AStandingCarGetsCandidatesThatStayPhysical) {
  const Scene scene = pulling_away(-0.4, 0.0);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  for (const Candidate& c : set.feasible) {
    double s_prev = set.paths[c.path].target_s;
    for (const TrajectoryState& st : c.states) {
      EXPECT_GE(st.s, s_prev - 1e-9);  // never backwards
      s_prev = st.s;
      EXPECT_TRUE(std::isfinite(st.kappa));
    }
  }
}

// A car standing at (10, 0.5) pointing 0.4 rad left of its straight lane (it pulled in at
// an angle), pulling away along its heading at 1 m/s^2 from t0.
Scene standing_at_an_angle() {
  const double heading = 0.4;
  const Vec2 forward(std::cos(heading), std::sin(heading));
  double travelled = 0.0;
  return testing::scene_with_target(straight_map(), [&](std::size_t k) {
    const double v = k <= 19 ? 0.0 : 0.1 * static_cast<double>(k - 19);
    travelled += 0.1 * v;
    return testing::TargetStep{Vec2(10.0, 0.5) + travelled * forward, heading, v * forward};
  });
}

TEST(LowSpeed, ACarAtAnAngleToItsLaneTurnsOntoItWithinTheCurvatureLimitHoweverLittleItDrives) {
  // Turning 0.4 rad onto the lane within the few metres a slow profile drives bends at more
  // than any car can; over the turn-in distance, the profile that holds its offset bends at
  // most turn_in_share of the limit (on this straight lane, its path's only bend), so it is
  // never rejected for curvature, and feasible where it drives a few metres only, partway
  // through the turn at the horizon.
  const Scene scene = standing_at_an_angle();
  const GeneratorSettings s = defaults();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), s);
  ASSERT_FALSE(set.paths.empty());
  ASSERT_EQ(set.paths[0].origin, PathOrigin::Lanes);
  ASSERT_TRUE(set.paths[0].arc_length_lateral);
  const double d0 = 0.5;
  std::size_t holding = 0, short_feasible = 0;
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& c : *group) {
      if (c.path != 0 || std::abs(c.end_offset - d0) > 1e-9) continue;
      ++holding;
      EXPECT_NE(c.reason, RejectReason::Curvature) << "end speed " << c.end_speed;
      short_feasible += c.feasible() && c.states.back().s - set.paths[0].target_s < 5.0;
      for (const TrajectoryState& st : c.states)
        ASSERT_LE(std::abs(st.kappa), s.sampling.turn_in_share * s.constraints.max_curvature + 1e-6)
            << "end speed " << c.end_speed << " at t " << st.t;
    }
  EXPECT_EQ(holding, s.sampling.speed_count);
  EXPECT_GT(short_feasible, 0u);
  // The slowest profiles start along the car's own heading, not the lane's.
  for (const Candidate& c : set.feasible)
    if (c.path == 0 && c.states.back().s - set.paths[0].target_s < 1.0)
      EXPECT_NEAR(c.states.front().heading, 0.4, 0.05) << "end offset " << c.end_offset;
}

// A target driving a circle of radius 25 m around (0, 60) at 8 m/s, off the road surface.
Scene circling_off_the_map() {
  const double R = 25.0, v = 8.0;
  return testing::scene_with_target(straight_map(), [&](std::size_t k) {
    const double a = -0.5 * std::numbers::pi + v * 0.1 * (static_cast<double>(k) - 19.0) / R;
    return testing::TargetStep{Vec2(R * std::cos(a), 60.0 + R * std::sin(a)), a + 0.5 * std::numbers::pi,
                               Vec2(-v * std::sin(a), v * std::cos(a))};
  });
}

// A car at 8 m/s that brakes to a stop 1.6 s after t0 (5 m/s^2) and waits: it ends 6.4 m
// ahead, where no profile reaching its end speed at T_F = 3 s ends (those stop at
// s0 + v0 T / 2 = 12 m at the least). The stopping profiles (end speeds below zero) cover
// it, come to rest and stay there: no reverse, no sideways slide once stopped.
TEST(StopProfiles, ACarStoppingWithinTheHorizonIsCovered) {
  Scene scene = pulling_away(0.0, 8.0);
  Track& t = scene.tracks[0];
  double x = t.position[19].x(), v = 8.0;
  for (std::size_t k = 20; k < 50; ++k) {
    v = std::max(0.0, v - 5.0 * 0.1);
    x += v * 0.1;
    t.position[k] = {x, 0.0};
    t.velocity[k] = {v, 0.0};
  }
  GeneratorSettings with = defaults();
  GeneratorSettings without = with;
  without.sampling.stop_profiles = false;
  const auto covered = generate_candidates(scene, sample_at_19(), with);
  const auto uncovered = generate_candidates(scene, sample_at_19(), without);
  const auto best = oracle(covered, scene, sample_at_19());
  const auto best_without = oracle(uncovered, scene, sample_at_19());
  ASSERT_TRUE(best && best_without);
  EXPECT_LT(best->fde, 1.0);
  EXPECT_GT(best_without->fde, 2.0);
  const Candidate& c = covered.feasible[best->index];
  ASSERT_GT(c.stop_time, 0.0);
  EXPECT_EQ(c.end_speed, 0.0);
  for (std::size_t k = 1; k < c.states.size(); ++k) {
    EXPECT_GE(c.states[k].s, c.states[k - 1].s - 1e-12) << "reverse at t=" << c.states[k].t;
    if (c.states[k].t >= c.stop_time) {
      EXPECT_EQ(c.states[k].speed, 0.0);
      EXPECT_NEAR((c.states[k].position - c.states[k - 1].position).norm(), 0.0, 1e-9);
    }
  }
}

TEST(StateFallback, ATargetOffTheLaneGraphGetsCandidatesOnAnArcFromItsState) {
  const Scene scene = circling_off_the_map();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  EXPECT_TRUE(set.failure.empty());
  EXPECT_NE(set.lane_failure.find("no lane within"), std::string::npos) << set.lane_failure;
  // Two references from its state, both marked as such and on no lane: the arc, and the
  // turn that straightens out within the horizon.
  ASSERT_EQ(set.paths.size(), 2u);
  for (const PathSummary& p : set.paths) {
    EXPECT_EQ(p.origin, PathOrigin::EstimatedState);
    EXPECT_TRUE(p.lanes.empty());
  }
  EXPECT_TRUE(set.uses_state_fallback());
  // Off the known road surface the map cannot judge off-road.
  EXPECT_FALSE(set.road_surface_checked);
  EXPECT_NEAR(set.state.yaw_rate, 8.0 / 25.0, 0.03);
  // The arc follows the turn: its curvature near the target is 1 / 25.
  const ReferencePoint r = set.references[0].reference.at(set.paths[0].target_s + 5.0);
  EXPECT_NEAR(r.kappa, 1.0 / 25.0, 0.005);
  const auto best = oracle(set, scene, sample_at_19());
  ASSERT_TRUE(best);
  EXPECT_FALSE(best->miss) << best->fde;
  // Switched off, the target has nothing, as before.
  GeneratorSettings off = defaults();
  off.sampling.state_fallback = false;
  EXPECT_TRUE(generate_candidates(scene, sample_at_19(), off).feasible.empty());
}

// A target off the road surface on a circle of radius 15 m at 10 m/s, until t0; then its turn
// rate falls linearly to zero over 1.5 s and it drives straight on: a car finishing a turn.
Scene leaving_a_turn_off_the_map() {
  const double R = 15.0, v = 10.0, dt = 0.1;
  Vec2 p(0.0, 60.0 - R);
  double heading = 0.0;
  return testing::scene_with_target(straight_map(), [=](std::size_t k) mutable {
    if (k == 0) {
      const double a = -0.5 * std::numbers::pi - v * dt * 19.0 / R;  // where it was 1.9 s before t0
      p = Vec2(R * std::cos(a), 60.0 + R * std::sin(a));
      heading = a + 0.5 * std::numbers::pi;
    } else {
      const double t_after = dt * (static_cast<double>(k) - 19.0);  // of the step's end
      const double kappa = t_after <= 0.0 ? 1.0 / R : std::max(0.0, 1.0 - (t_after - 0.5 * dt) / 1.5) / R;
      const double turn = kappa * v * dt;
      p += v * dt * Vec2(std::cos(heading + 0.5 * turn), std::sin(heading + 0.5 * turn));
      heading += turn;
    }
    return testing::TargetStep{p, heading, v * Vec2(std::cos(heading), std::sin(heading))};
  });
}

TEST(StateFallback, ACarStraighteningOutOfATurnOffTheLaneGraphIsCovered) {
  const Scene scene = leaving_a_turn_off_the_map();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_EQ(set.paths.size(), 2u) << set.failure;
  EXPECT_NEAR(set.state.yaw_rate / set.state.speed, 1.0 / 15.0, 0.01);
  EXPECT_FALSE(set.truth.rejected());
  // The arc keeps turning: none of its candidates ends within 2 m of where the car does.
  std::vector<Candidate> on_arc;
  for (const Candidate& c : set.feasible)
    if (c.path == 0) on_arc.push_back(c);
  ASSERT_FALSE(on_arc.empty());
  CandidateSet arc_only = set;
  arc_only.feasible = on_arc;
  const auto missed = oracle(arc_only, scene, sample_at_19());
  ASSERT_TRUE(missed);
  EXPECT_TRUE(missed->miss) << missed->fde;
  // The reference that straightens out holds it.
  const auto best = oracle(set, scene, sample_at_19());
  ASSERT_TRUE(best);
  EXPECT_FALSE(best->miss) << best->fde;
  EXPECT_EQ(set.feasible[best->index].path, 1u);
  std::printf("[ info ] oracle FDE on the arc %.2f m, with the straightening reference %.2f m\n", missed->fde, best->fde);
}

TEST(LaneAssociation, ATargetInsideAWideLanePolygonFindsItsLane) {
  // An 9 m wide lane (a bus bay, a wide urban lane): the target drives 3.5 m from its
  // centerline, farther than the 2.5 m root radius, but inside the lane.
  Scene scene = pulling_away(3.5, 10.0);
  scene.map = straight_map(4.5);
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_EQ(set.paths.size(), 1u) << set.lane_failure;
  EXPECT_EQ(set.paths[0].origin, PathOrigin::Lanes);
  // Against the lane's direction it is not associated.
  Scene wrong_way = scene;
  for (std::size_t k = 0; k < 50; ++k) {
    wrong_way.tracks[0].position[k].x() = 200.0 - scene.tracks[0].position[k].x();
    wrong_way.tracks[0].heading[k] = std::numbers::pi;
  }
  const CandidateSet other = generate_candidates(wrong_way, sample_at_19(), defaults());
  EXPECT_NE(other.lane_failure.find("compatible heading"), std::string::npos) << other.lane_failure;
  for (const PathSummary& p : other.paths) EXPECT_EQ(p.origin, PathOrigin::EstimatedState);
}

}  // namespace
}  // namespace prime
