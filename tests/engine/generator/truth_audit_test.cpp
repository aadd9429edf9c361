// The truth audit, the shared spline curvature and the miss taxonomy on hand-made scenes.
#include "generator/coverage.h"
#include "generator/feasibility.h"
#include "generator/truth_audit.h"
#include "engine/generator/test_scenes.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/param_catalog.h"

#include <gtest/gtest.h>

#include <random>

namespace prime {
namespace {

using testing::arc;
using testing::lane_along;
using testing::sample_at_19;
using testing::scene_on_path;
using testing::straight_line;

GeneratorSettings defaults() { return GeneratorSettings::from(default_params()); }

std::shared_ptr<const LaneMap> straight_map() {
  const Polyline line = straight_line({-50, 0}, {250, 0});
  return std::make_shared<const LaneMap>(std::vector<LaneSegment>{lane_along(1, line)},
                                         std::vector<DrivableArea>{{1, {{-60, -30}, {260, -30}, {260, 30}, {-60, 30}}}});
}

TEST(SplineCurvature, EqualsTheBenchmarksAuditOnAnyPoints) {
  // The O(n) solve must give the audit's number exactly, for every length the audit sees.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  SplineScratch scratch;
  std::vector<double> kappa(64);
  for (std::size_t n : {3u, 4u, 5u, 6u, 11u, 30u, 60u}) {
    for (int trial = 0; trial < 20; ++trial) {
      Polyline pts;
      for (std::size_t i = 0; i < n; ++i) pts.emplace_back(1.2 * static_cast<double>(i) + noise(rng), 0.1 * static_cast<double>(i * i) * 0.1 + noise(rng));
      // Some with a stop inside (repeated points, which the path leaves out), some creeping
      // millimetres per step (steps of very different lengths).
      if (trial % 4 == 1)
        for (std::size_t i = n / 2; i < n; ++i) pts[i] = pts[n / 2] + Vec2(1e-4 * static_cast<double>(i % 3), 0.0);
      if (trial % 4 == 2)
        for (std::size_t i = 0; i < n; ++i) pts[i] = Vec2(0.002 * static_cast<double>(i * i), 1e-4 * static_cast<double>(i * i * i)) + 0.001 * pts[i];
      const SplineCurvatureMax fast = max_spline_curvature_of(pts.data(), n, scratch, kappa.data());
      EXPECT_NEAR(fast.kappa, max_spline_curvature(pts), 1e-9 * std::max(1.0, fast.kappa)) << "n=" << n << " trial " << trial;
    }
  }
  // A circle of radius 10 sampled every metre: 0.1 everywhere.
  const Polyline circle = arc(10.0, 0.0, 3.0, 1.0);
  EXPECT_NEAR(max_spline_curvature_of(circle.data(), circle.size(), scratch, kappa.data()).kappa, 0.1, 0.002);
}

// Curvature is a property of the path: a car pulling away from rest along a circle of
// radius 10 m, its acceleration rising from zero at a steady jerk (as the generator's
// quartic profiles and real drivers start; steps growing as t^3), drives
// curvature 0.1, and the audit says so at every knot. Parametrised by time instead, the
// spline read 7.9 1/m at the first knot (79 times the path's, at any jerk): over the limit.
TEST(SplineCurvature, ACarPullingAwayFromRestOnACircleBendsAtItsRadius) {
  for (double jerk : {0.5, 1.0, 2.5}) {
    Polyline pulling_away;
    for (int k = 1; k <= 30; ++k) {
      const double t = 0.1 * k, s = jerk * t * t * t / 6.0;
      pulling_away.emplace_back(10.0 * std::sin(s / 10.0), 10.0 - 10.0 * std::cos(s / 10.0));
    }
    EXPECT_NEAR(max_spline_curvature(pulling_away), 0.1, 0.01) << "jerk " << jerk;
    EXPECT_FALSE(is_infeasible(pulling_away));
    SplineScratch scratch;
    std::vector<double> kappa(30);
    spline_curvature(pulling_away.data(), 30, kappa.data(), scratch);
    // Points within a millimetre of the last one kept add no path (0); the others bend at 0.1.
    std::size_t defined = 0;
    for (double k : kappa) {
      if (k == 0.0) continue;
      ++defined;
      EXPECT_NEAR(k, 0.1, 0.01) << "jerk " << jerk;
    }
    EXPECT_GE(defined, 20u);
  }
}

TEST(TruthAudit, SteadyDrivingOnTheLanePassesEveryCheck) {
  const Scene scene = scene_on_path(straight_map(), straight_line({-50, 0}, {250, 0}), 12.0, 60.0);
  const TruthAudit audit = audit_truth(scene, sample_at_19(), defaults());
  ASSERT_TRUE(audit.available);
  EXPECT_FALSE(audit.rejected()) << to_string(audit.failures.front().reason);
}

TEST(TruthAudit, TheTruthOfATightTurnIsRejectedForCurvatureAtItsStep) {
  // A car drives a circle of radius 2.5 m at 4 m/s from t0 on: curvature 0.4 > 0.33.
  Scene scene = scene_on_path(straight_map(), straight_line({-50, 0}, {250, 0}), 4.0, 60.0);
  Track& t = scene.tracks[0];
  const Vec2 start = t.position[19];
  for (std::size_t k = 20; k < 50; ++k) {
    const double a = 4.0 * 0.1 * static_cast<double>(k - 19) / 2.5;  // angle = s / R
    t.position[k] = start + Vec2(2.5 * std::sin(a), 2.5 * (1.0 - std::cos(a)));
    t.heading[k] = a;
  }
  const TruthAudit audit = audit_truth(scene, sample_at_19(), defaults());
  ASSERT_TRUE(audit.available);
  const TruthFailure* f = audit.find(RejectReason::Curvature);
  ASSERT_NE(f, nullptr);
  EXPECT_GT(f->worst, 0.4);
  EXPECT_NEAR(f->limit, 0.33, 1e-12);
  EXPECT_GE(f->step, 0);
  EXPECT_NEAR(f->t, 0.1 * (f->step + 1), 1e-12);
  // The generator's own set carries the same audit, for the inspector.
  const CandidateSet set = generate_candidates(scene, sample_at_19(), defaults());
  ASSERT_NE(set.truth.find(RejectReason::Curvature), nullptr);
  // The same drive with the limit raised above 0.4 passes.
  GeneratorSettings loose = defaults();
  loose.constraints.max_curvature = 0.8;
  EXPECT_EQ(audit_truth(scene, sample_at_19(), loose).find(RejectReason::Curvature), nullptr);
}

// A car creeping at 0.5 m/s (5 cm per step) with a few centimetres of tracking jitter: its
// smoothed positions bend far beyond 0.33 1/m from noise alone, which is no steering; the
// audit judges curvature only where the truth moves at least the filter's position noise
// per step. The same jitter at 10 m/s is no bend at all.
TEST(TruthAudit, TrackingJitterOfACreepingCarIsNotCurvature) {
  for (double speed : {0.5, 10.0}) {
    Scene scene = scene_on_path(straight_map(), straight_line({-50, 0}, {250, 0}), speed, 60.0);
    Track& t = scene.tracks[0];
    for (std::size_t k = 0; k < t.steps(); ++k) t.position[k].y() += (k % 3 == 0 ? 0.04 : k % 3 == 1 ? -0.03 : 0.0);
    const TruthAudit audit = audit_truth(scene, sample_at_19(), defaults());
    ASSERT_TRUE(audit.available);
    EXPECT_EQ(audit.find(RejectReason::Curvature), nullptr) << "speed " << speed;
    EXPECT_EQ(audit.find(RejectReason::Reverse), nullptr) << "speed " << speed;
  }
}

TEST(TruthAudit, TooFastAndOffTheRoadAreNamed) {
  GeneratorSettings s = defaults();
  s.constraints.max_speed = 10.0;
  const Scene fast = scene_on_path(straight_map(), straight_line({-50, 0}, {250, 0}), 12.0, 60.0);
  const TruthAudit a = audit_truth(fast, sample_at_19(), s);
  ASSERT_NE(a.find(RejectReason::Speed), nullptr);
  EXPECT_NEAR(a.find(RejectReason::Speed)->worst, 12.0, 0.2);
  EXPECT_EQ(a.find(RejectReason::OffRoad), nullptr);
  // Leaves the road surface (|y| > 30) in its future, for the field between this road and a
  // parallel one at y = 60 .. 70: inside the map, off its roads.
  const auto two_roads = std::make_shared<const LaneMap>(
      std::vector<LaneSegment>{lane_along(1, straight_line({-50, 0}, {250, 0}))},
      std::vector<DrivableArea>{{1, {{-60, -30}, {260, -30}, {260, 30}, {-60, 30}}}, {2, {{-60, 60}, {260, 60}, {260, 70}, {-60, 70}}}});
  Scene off = scene_on_path(two_roads, straight_line({-50, 0}, {250, 0}), 12.0, 60.0);
  for (std::size_t k = 40; k < 50; ++k) off.tracks[0].position[k].y() += 40.0;
  const TruthAudit b = audit_truth(off, sample_at_19(), defaults());
  ASSERT_NE(b.find(RejectReason::OffRoad), nullptr);
  EXPECT_EQ(b.find(RejectReason::OffRoad)->step, 40 - 20);
  // The same move beyond the map's extent (nothing mapped past y = 30) is unknown, not
  // off-road: a map cut out around a recording ends where its cars drive on.
  off.map = straight_map();
  EXPECT_EQ(audit_truth(off, sample_at_19(), defaults()).find(RejectReason::OffRoad), nullptr);
}

TEST(TruthAudit, BackingUpAMetreOrTwoIsDrivingFartherIsReverse) {
  // At 2 m/s along +x until t0, then stopping and backing up at 1 m/s for `back_s` seconds.
  auto backing = [](double back_s) {
    double x = 20.0;
    return testing::scene_with_target(straight_map(), [&, back_s](std::size_t k) {
      double v = 2.0;
      if (k > 19) v = k <= 25 ? 0.0 : (0.1 * static_cast<double>(k - 25) <= back_s ? -1.0 : 0.0);
      if (k > 0) x += 0.1 * v;
      return testing::TargetStep{Vec2(x, 0.0), 0.0, Vec2(v, 0.0)};
    });
  };
  const GeneratorSettings s = defaults();
  ASSERT_EQ(s.constraints.reverse_distance, 2.0);
  const TruthAudit short_back = audit_truth(backing(1.2), sample_at_19(), s);
  ASSERT_TRUE(short_back.available);
  EXPECT_EQ(short_back.find(RejectReason::Reverse), nullptr);
  const TruthAudit long_back = audit_truth(backing(2.4), sample_at_19(), s);
  ASSERT_NE(long_back.find(RejectReason::Reverse), nullptr);
  EXPECT_GT(long_back.find(RejectReason::Reverse)->worst, s.constraints.reverse_distance);
  EXPECT_EQ(long_back.find(RejectReason::Reverse)->limit, s.constraints.reverse_distance);
  // With no allowance, the short one is reverse too.
  GeneratorSettings strict = s;
  strict.constraints.reverse_distance = 0.0;
  EXPECT_NE(audit_truth(backing(1.2), sample_at_19(), strict).find(RejectReason::Reverse), nullptr);
}

TEST(TruthAudit, NoRecordedFutureMeansNotAvailable) {
  Scene scene = scene_on_path(straight_map(), straight_line({-50, 0}, {250, 0}), 12.0, 60.0);
  scene.tracks[0].valid[35] = 0;
  EXPECT_FALSE(audit_truth(scene, sample_at_19(), defaults()).available);
}

TEST(MissTaxonomy, EachStageThatLosesTheTruthIsNamed) {
  const GeneratorSettings s = defaults();
  const Polyline line = straight_line({-50, 0}, {250, 0});
  {  // hit: not a miss
    const Scene scene = scene_on_path(straight_map(), line, 10.0, 60.0);
    const CandidateSet set = generate_candidates(scene, sample_at_19(), s);
    EXPECT_EQ(diagnose_miss(set, scene, sample_at_19(), s.sampling).stage, MissStage::NotMissed);
  }
  {  // the truth ends 12 m to the side of the only lane: no path holds it
    Scene scene = scene_on_path(straight_map(), line, 10.0, 60.0);
    for (std::size_t k = 20; k < 50; ++k) scene.tracks[0].position[k].y() += 12.0 * static_cast<double>(k - 19) / 30.0;
    const CandidateSet set = generate_candidates(scene, sample_at_19(), s);
    const MissDiagnosis m = diagnose_miss(set, scene, sample_at_19(), s.sampling);
    EXPECT_EQ(m.stage, MissStage::NoPath);
    EXPECT_NEAR(m.nearest_path_offset, 12.0, 0.1);
  }
  {  // on the lane, but 30 m further than any sampled speed reaches: no profile
    Scene scene = scene_on_path(straight_map(), line, 10.0, 60.0);
    scene.tracks[0].position[49].x() += 30.0;
    const CandidateSet set = generate_candidates(scene, sample_at_19(), s);
    EXPECT_EQ(diagnose_miss(set, scene, sample_at_19(), s.sampling).stage, MissStage::NoProfile);
  }
  {  // reachable only by braking harder than the limit: every reaching candidate rejected
    Scene scene = scene_on_path(straight_map(), line, 20.0, 60.0);
    scene.tracks[0].position[49].x() = scene.tracks[0].position[19].x() + 32.0;  // v ~ 1.3 m/s at T
    GeneratorSettings strict = s;
    strict.constraints.max_accel = 3.0;
    const CandidateSet set = generate_candidates(scene, sample_at_19(), strict);
    const MissDiagnosis m = diagnose_miss(set, scene, sample_at_19(), strict.sampling);
    EXPECT_EQ(m.stage, MissStage::Rejected);
    EXPECT_EQ(m.reason, RejectReason::Acceleration);
    EXPECT_GT(m.reaching, 0u);
  }
}

}  // namespace
}  // namespace prime
