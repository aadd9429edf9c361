// Any recording rate onto the benchmark's 10 Hz grid: positions and headings interpolated
// smoothly between recordings, unobserved where no recording brackets a grid time.
#include "scene/resample.h"
#include "scene/samples.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace prime {
namespace {

// A car on a circle of radius 30 m at 10 m/s, recorded every `dt` seconds for `duration` s.
Scene circle_scene(double dt, double duration) {
  Scene s;
  s.id = "circle";
  s.dt = dt;
  s.num_steps = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  Track t;
  t.id = "car";
  t.type = AgentType::Vehicle;
  t.has_heading = t.has_velocity = true;
  const double r = 30.0, v = 10.0;
  for (std::size_t k = 0; k < s.num_steps; ++k) {
    const double a = v * dt * static_cast<double>(k) / r;
    t.position.emplace_back(r * std::sin(a), r - r * std::cos(a));
    t.velocity.emplace_back(v * std::cos(a), v * std::sin(a));
    t.heading.push_back(std::remainder(a, 2 * std::numbers::pi));
    t.valid.push_back(1);
  }
  s.tracks.push_back(t);
  return s;
}

Vec2 circle_at(double time) {
  const double a = 10.0 * time / 30.0;
  return {30.0 * std::sin(a), 30.0 - 30.0 * std::cos(a)};
}

TEST(Resample, SceneOnTheGridComesBackUnchanged) {
  const Scene raw = circle_scene(0.1, 6.0);
  const Scene grid = resample_scene(raw);
  EXPECT_EQ(grid.num_steps, raw.num_steps);
  EXPECT_EQ(grid.tracks[0].position, raw.tracks[0].position);
  EXPECT_EQ(grid.metadata.count("resampled_from_dt"), 0u);
}

TEST(Resample, FastAndSlowRecordingsLandOnTheTenHertzGrid) {
  for (const double dt : {0.04, 0.2, 1.0 / 30.0}) {
    SCOPED_TRACE(dt);
    const Scene raw = circle_scene(dt, 6.0);
    const Scene grid = resample_scene(raw);
    EXPECT_DOUBLE_EQ(grid.dt, 0.1);
    EXPECT_EQ(grid.num_steps, 61u);
    const Track& t = grid.tracks[0];
    for (std::size_t g = 0; g < grid.num_steps; ++g) {
      ASSERT_TRUE(t.valid[g]) << g;
      // Cubic Hermite with the recorded velocities: millimetres even at 5 Hz on a 30 m circle.
      EXPECT_LT((t.position[g] - circle_at(0.1 * static_cast<double>(g))).norm(), 2e-3) << g;
      EXPECT_NEAR(std::remainder(t.heading[g] - 10.0 * 0.1 * static_cast<double>(g) / 30.0, 2 * std::numbers::pi), 0.0, 1e-9);
      EXPECT_NEAR(t.velocity[g].norm(), 10.0, 0.05);
    }
    EXPECT_EQ(grid.metadata.at("resampled_from_dt").empty(), false);
  }
}

TEST(Resample, WithoutVelocitiesTheTangentsComeFromNeighbours) {
  Scene raw = circle_scene(0.2, 6.0);
  raw.tracks[0].has_velocity = false;
  const Scene grid = resample_scene(raw);
  for (std::size_t g = 0; g < grid.num_steps; ++g)
    EXPECT_LT((grid.tracks[0].position[g] - circle_at(0.1 * static_cast<double>(g))).norm(), 0.02) << g;
}

TEST(Resample, HeadingTakesTheShorterArcAcrossPi) {
  Scene raw = circle_scene(0.2, 0.2);
  raw.tracks[0].heading = {std::numbers::pi - 0.1, -std::numbers::pi + 0.1};
  const Scene grid = resample_scene(raw);
  ASSERT_EQ(grid.num_steps, 3u);
  EXPECT_NEAR(std::fabs(grid.tracks[0].heading[1]), std::numbers::pi, 1e-9);
}

TEST(Resample, GridTimesWithoutARecordingOnBothSidesStayUnobserved) {
  Scene raw = circle_scene(0.04, 2.0);  // 51 recordings
  Track& t = raw.tracks[0];
  for (std::size_t k = 10; k <= 14; ++k) t.valid[k] = 0;  // a 0.2 s dropout: 0.40 s .. 0.56 s
  const Scene grid = resample_scene(raw);
  const Track& r = grid.tracks[0];
  EXPECT_TRUE(r.valid[3]);   // 0.3 s lies between recordings 7 and 8
  EXPECT_FALSE(r.valid[4]);  // 0.4 s is recording 10: missing
  EXPECT_FALSE(r.valid[5]);  // 0.5 s lies between 12 and 13: both missing
  EXPECT_TRUE(r.valid[6]);   // 0.6 s is recording 15
}

TEST(Resample, OfficialHistoryAndTimestampsCarryOver) {
  Scene raw = circle_scene(0.04, 4.0);
  raw.observed_steps = 51;  // 2 s
  for (std::size_t k = 0; k < raw.num_steps; ++k) raw.timestamps_ns.push_back(static_cast<std::int64_t>(k) * 40'000'000);
  const Scene grid = resample_scene(raw);
  EXPECT_EQ(grid.observed_steps, 21u);
  ASSERT_EQ(grid.timestamps_ns.size(), grid.num_steps);
  EXPECT_EQ(grid.timestamps_ns[7], 700'000'000);
}

TEST(Resample, SamplesAreCutOnTheGridNeverFromARawOffGridScene) {
  const Scene raw = circle_scene(0.04, 8.0);
  const SampleSettings av1 = SampleSettings::preset("av1");
  const SampleSelection off = select_samples(raw, av1);
  EXPECT_TRUE(off.samples.empty());
  EXPECT_EQ(off.skipped_off_grid, 1u);
  const SampleSelection on = select_samples(resample_scene(raw), av1);
  ASSERT_FALSE(on.samples.empty());
  EXPECT_EQ(on.samples[0].history_steps, 20u);
  EXPECT_EQ(on.samples[0].future_steps, 30u);
}

TEST(SampleSettingsPreset, InteractionIsOneSecondObservedAndThreeFuture) {
  const SampleSettings s = SampleSettings::preset("interaction");
  EXPECT_DOUBLE_EQ(s.history_s, 1.0);
  EXPECT_DOUBLE_EQ(s.future_s, 3.0);
  EXPECT_THROW(SampleSettings::preset("nuscenes"), ParamError);
}

}  // namespace
}  // namespace prime
