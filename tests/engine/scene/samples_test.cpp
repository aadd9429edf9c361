#include "scene/samples.h"

#include <gtest/gtest.h>

namespace prime {
namespace {

// A track moving east at `speed` m/s, observed on steps [first, last].
Track moving(const std::string& id, std::size_t steps, double speed, std::size_t first, std::size_t last,
             AgentType type = AgentType::Vehicle) {
  Track t;
  t.id = id;
  t.type = type;
  t.position.assign(steps, Vec2::Zero());
  t.heading.assign(steps, 0.0);
  t.velocity.assign(steps, Vec2::Zero());
  t.valid.assign(steps, 0);
  for (std::size_t k = first; k <= last && k < steps; ++k) {
    t.position[k] = {speed * 0.1 * static_cast<double>(k), 0.0};
    t.valid[k] = 1;
  }
  return t;
}

Scene log_scene(std::size_t steps) {
  Scene s;
  s.id = "log";
  s.dt = 0.1;
  s.num_steps = steps;
  return s;
}

TEST(SampleSelection, WindowsOfTheArgoverse1SettingAreCutWithStride) {
  // 156 steps (15.5 s): windows need 20 + 30 steps, t0 from 19 to 125 every 10 steps.
  Scene scene = log_scene(156);
  scene.tracks.push_back(moving("car", 156, 10.0, 0, 155));
  const auto sel = select_samples(scene, SampleSettings::preset("av1"));
  ASSERT_EQ(sel.samples.size(), 11u);
  EXPECT_EQ(sel.samples.front().t0, 19u);
  EXPECT_EQ(sel.samples.back().t0, 119u);
  EXPECT_EQ(sel.samples.front().history_steps, 20u);
  EXPECT_EQ(sel.samples.front().future_steps, 30u);
  EXPECT_EQ(sel.samples.front().first_step(), 0u);
  EXPECT_EQ(sel.samples.front().last_step(), 49u);
}

TEST(SampleSelection, Argoverse2SettingNeedsElevenSeconds) {
  Scene scene = log_scene(110);
  scene.tracks.push_back(moving("car", 110, 10.0, 0, 109));
  const auto sel = select_samples(scene, SampleSettings::preset("av2"));
  ASSERT_EQ(sel.samples.size(), 1u);
  EXPECT_EQ(sel.samples[0].t0, 49u);
  EXPECT_EQ(sel.samples[0].future_steps, 60u);
  EXPECT_TRUE(select_samples(log_scene(100), SampleSettings::preset("av2")).samples.empty());
}

TEST(SampleSelection, ParkedCarsAndIncompleteTracksAreCountedNotKept) {
  Scene scene = log_scene(50);
  scene.tracks.push_back(moving("parked", 50, 0.0, 0, 49));
  scene.tracks.push_back(moving("late", 50, 10.0, 10, 49));  // present at t0 = 19, not at 0
  scene.tracks.push_back(moving("walker", 50, 1.5, 0, 49, AgentType::Pedestrian));
  scene.tracks.push_back(moving("car", 50, 10.0, 0, 49));
  const auto sel = select_samples(scene, SampleSettings::preset("av1"));
  ASSERT_EQ(sel.samples.size(), 1u);
  EXPECT_EQ(sel.samples[0].target_id, "car");
  EXPECT_EQ(sel.skipped_static, 1u);
  EXPECT_EQ(sel.skipped_incomplete, 1u);
  EXPECT_EQ(sel.skipped_not_vehicle, 1u);

  SampleSettings lenient = SampleSettings::preset("av1");
  lenient.require_full_window = false;
  lenient.min_displacement_m = 0.0;
  EXPECT_EQ(select_samples(scene, lenient).samples.size(), 3u);
}

TEST(SampleSelection, ForecastingScenariosUseOfficialTargetsAtTheOfficialStep) {
  Scene scene = log_scene(110);
  scene.observed_steps = 50;
  scene.focal_track_id = "focal";
  Track focal = moving("focal", 110, 0.0, 0, 109);  // stationary focal: still kept
  focal.role = TrackRole::Focal;
  Track scored = moving("scored", 110, 8.0, 0, 109);
  scored.role = TrackRole::Scored;
  Track other = moving("other", 110, 8.0, 0, 109);
  other.role = TrackRole::Unscored;
  scene.tracks = {focal, scored, other};
  const auto sel = select_samples(scene, SampleSettings::preset("av2"));
  ASSERT_EQ(sel.samples.size(), 2u);
  EXPECT_EQ(sel.samples[0].target_id, "focal");
  EXPECT_EQ(sel.samples[0].origin, SampleOrigin::Focal);
  EXPECT_EQ(sel.samples[0].t0, 49u);
  EXPECT_EQ(sel.samples[1].origin, SampleOrigin::Scored);
  // Argoverse 1 horizon on an AV2 scenario: same current step, shorter windows.
  const auto av1 = select_samples(scene, SampleSettings::preset("av1"));
  ASSERT_EQ(av1.samples.size(), 2u);
  EXPECT_EQ(av1.samples[0].first_step(), 30u);
  EXPECT_EQ(av1.samples[0].last_step(), 79u);
}

TEST(SampleSelection, SettingsComeFromDeclaredParams) {
  ParamSet params(SampleSettings::param_specs());
  params.set("sample.history_s", 5.0);
  params.set("sample.min_displacement_m", 0.0);
  const SampleSettings s = SampleSettings::from(params);
  EXPECT_EQ(s.history_s, 5.0);
  EXPECT_EQ(s.min_displacement_m, 0.0);
  EXPECT_THROW(SampleSettings::preset("av3"), ParamError);
}

}  // namespace
}  // namespace prime
