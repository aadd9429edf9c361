// PRIME's generator on the recorded scenes of ../shared/data.
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "generator/frenet.h"
#include "io/av2.h"
#include "io/dataset.h"
#include "io/read_error.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/param_catalog.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

namespace prime {
namespace {

TEST(GeneratorRealData, FrenetRoundTripOnCurvedRealLanesStaysWithinACentimetre) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Scene scene = io::read_av2_sensor_log((data / "av2" / "sensor" / "adcf7d18-0510-35b0-a2fa-b4cea13a6d76").string());
  std::size_t curved = 0;
  for (const auto& lane : scene.map->lanes()) {
    if (polyline_length(lane.centerline) < 15.0) continue;
    const ReferencePath path = ReferencePath::from_polyline(lane.centerline);
    double max_kappa = 0.0;
    for (const auto& st : path.stations()) max_kappa = std::max(max_kappa, std::abs(st.kappa));
    if (max_kappa < 0.03) continue;  // keep the turns: radius under ~33 m somewhere
    ++curved;
    for (double s = 1.0; s < path.length() - 1.0; s += 1.5) {
      for (double d : {-1.5, -0.4, 0.0, 0.8, 1.6}) {
        const ReferencePoint r = path.at(s);
        if (1.0 - r.kappa * d < 0.2) continue;
        CartesianState c{r.position + d * Vec2(-r.sin_heading, r.cos_heading), r.heading + 0.1, 9.0, 0.7, r.kappa};
        FrenetState f;
        ASSERT_TRUE(cartesian_to_frenet(path.project(c.position).reference, c, f));
        f.s = path.project(c.position).s;
        CartesianState back;
        ASSERT_TRUE(frenet_to_cartesian(path.at(f.s), f, back));
        EXPECT_LT((back.position - c.position).norm(), 0.01) << "lane " << lane.id << " s " << s << " d " << d;
        EXPECT_NEAR(back.speed, c.speed, 1e-6);
        EXPECT_NEAR(back.kappa, c.kappa, 1e-6);
      }
    }
  }
  EXPECT_GE(curved, 5u);
}

// Over every sample of the recorded data (Argoverse 1 horizon): targets near a lane get
// paths, and the candidate sets cover the truth.
TEST(GeneratorRealData, CandidateSetsCoverTheGroundTruth) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const ParamSet params = default_params();
  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings settings = GeneratorSettings::from(params);
  std::size_t samples = 0, near_lane = 0, near_lane_with_paths = 0, misses = 0;
  double feasible = 0, paths = 0;
  std::map<std::string, std::size_t> failures;
  std::size_t refused = 0, audit_failures = 0, checked = 0;
  for (const auto& entry : io::index_dataset(data.string()).scenes) {
    Scene scene;
    try {
      scene = io::load_scene(entry);
    } catch (const io::ReadError& e) {
      ++refused;  // a real bad input (the data README names one); the others still count
      std::printf("[ info ] refused %s\n", e.what());
      continue;
    }
    for (const auto& sample : select_samples(scene, sample_settings).samples) {
      ++samples;
      const CandidateSet set = generate_candidates(scene, sample, settings);
      const Vec2 p = scene.find_track(sample.target_id)->position[sample.t0];
      if (!scene.map->lanes_within(p, 1.5).empty()) {
        ++near_lane;
        near_lane_with_paths += !set.paths.empty();
      }
      if (!set.failure.empty()) ++failures[set.failure];
      feasible += static_cast<double>(set.feasible.size());
      paths += static_cast<double>(set.paths.size());
      const auto best = oracle(set, scene, sample);
      misses += !best || best->miss;
      // Every feasible candidate really satisfies the kinematic limits.
      for (const auto& c : set.feasible)
        for (const auto& st : c.states) {
          ASSERT_LE(st.speed, settings.constraints.max_speed);
          ASSERT_LE(std::abs(st.accel), settings.constraints.max_accel);
          ASSERT_LE(std::abs(st.kappa), settings.constraints.max_curvature);
        }
      // ... and the benchmark's cubic-spline audit, on the positions it will be scored at.
      for (std::size_t i = 0; i < set.feasible.size(); i += 17, ++checked)
        audit_failures += is_infeasible(positions_at_steps(set.feasible[i], sample.future_steps, scene.dt));
    }
  }
  ASSERT_GT(samples, 500u);
  EXPECT_LE(refused, 1u);
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(audit_failures, 0u) << "of " << checked << " feasible candidates fail the spline curvature audit";
  const double mr = static_cast<double>(misses) / static_cast<double>(samples);
  std::printf("[ info ] %zu samples: %.2f paths and %.1f feasible candidates per target, oracle MR %.2f %%\n", samples,
              paths / samples, feasible / samples, 100 * mr);
  for (const auto& [why, n] : failures) std::printf("[ info ] no candidates (%zu): %s\n", n, why.c_str());
  // A target whose centre is within 1.5 m of a centerline (well inside its lane) has a
  // compatible lane as root unless it drives against the lane or across it.
  EXPECT_GE(static_cast<double>(near_lane_with_paths), 0.99 * static_cast<double>(near_lane));
  // Measured 6.9 % with the defaults when this test was written (1003 samples; the misses
  // are mostly targets off the mapped lanes and NGSIM lane changes beyond +-2.5 m). 10 %
  // leaves room for tuning; a broken conversion or path search lands far above it.
  EXPECT_LT(mr, 0.10);
}

}  // namespace
}  // namespace prime
