#pragma once
// Prediction samples: which agent to predict, from which step, over which horizon.
#include "params/param_spec.h"
#include "scene/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace prime {

enum class SampleOrigin { Focal, Scored, Window };
const char* to_string(SampleOrigin o);

struct PredictionSample {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;            // index of the current step (last observed)
  std::size_t history_steps = 0; // observed steps including t0: [t0 - history_steps + 1, t0]
  std::size_t future_steps = 0;  // predicted steps: [t0 + 1, t0 + future_steps]
  SampleOrigin origin = SampleOrigin::Window;

  std::size_t first_step() const { return t0 + 1 - history_steps; }
  std::size_t last_step() const { return t0 + future_steps; }
};

struct SampleSettings {
  double history_s = 2.0;   // T_P
  double future_s = 3.0;    // T_F
  double stride_s = 1.0;    // between windows cut from long logs
  bool require_full_window = true;
  double min_displacement_m = 3.0;
  bool official_targets = true;

  static std::vector<ParamSpec> param_specs();
  static SampleSettings from(const ParamSet& params);
  // The benchmark settings, all at 10 Hz: "av1" (2 s + 3 s), "av2" (5 s + 6 s) and
  // "interaction" (1 s + 3 s).
  static SampleSettings preset(const std::string& name);
};

struct SampleSelection {
  std::vector<PredictionSample> samples;
  // Candidate windows left out, by reason, so reports can say what was dropped.
  std::size_t skipped_not_vehicle = 0;
  std::size_t skipped_incomplete = 0;
  std::size_t skipped_static = 0;
  // 1 when the scene is not on the benchmark's 10 Hz grid: no samples are cut from it;
  // cut them from resample_scene(scene) (scene/resample.h) instead.
  std::size_t skipped_off_grid = 0;
};

// The target's positions at steps t0 + 1 .. t0 + future_steps, or nothing when the track
// is missing or any of those steps is unobserved (metrics need the whole truth).
std::optional<Polyline> ground_truth(const Scene& scene, const PredictionSample& sample);

// Samples are in steps of the benchmark grid (kBenchmarkStep, 10 Hz): a scene recorded at
// another rate gives none (skipped_off_grid); pass resample_scene(scene) instead.
// AV2 forecasting scenes (those with a focal track and official observed steps) give their
// focal and scored agents at the official current step; only the focal track is kept even
// when it barely moves, since the benchmark itself chose it. Other scenes give one sample
// per vehicle and window, windows every stride_s.
SampleSelection select_samples(const Scene& scene, const SampleSettings& settings);

}  // namespace prime
