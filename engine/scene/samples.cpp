#include "scene/samples.h"
#include "params/param_binding.h"
#include "scene/resample.h"

#include <cmath>

namespace prime {

const char* to_string(SampleOrigin o) {
  switch (o) {
    case SampleOrigin::Focal: return "focal";
    case SampleOrigin::Scored: return "scored";
    case SampleOrigin::Window: return "window";
  }
  return "window";
}

namespace {
std::vector<ParamBinding<SampleSettings>> sample_bindings() {
  using S = SampleSettings;
  return {
      {"sample.history_s", &S::history_s, 0.5, 10.0, 0.1, "s", "Observed history T_P, current step included (Argoverse 1: 2 s, Argoverse 2: 5 s)"},
      {"sample.future_s", &S::future_s, 0.5, 10.0, 0.1, "s", "Prediction horizon T_F (Argoverse 1: 3 s, Argoverse 2: 6 s)"},
      {"sample.stride_s", &S::stride_s, 0.1, 30.0, 0.1, "s", "Time between consecutive windows cut from long logs"},
      {"sample.require_full_window", &S::require_full_window, 0, 1, 1, "bool", "Only targets observed at every step of history and future"},
      {"sample.min_displacement_m", &S::min_displacement_m, 0.0, 50.0, 0.5, "m", "Leave out targets that never get this far from their first position in the window"},
      {"sample.official_targets", &S::official_targets, 0, 1, 1, "bool", "In AV2 forecasting scenarios use the focal and scored agents at the official current step"},
  };
}
}  // namespace

std::vector<ParamSpec> SampleSettings::param_specs() { return specs_of(sample_bindings()); }
SampleSettings SampleSettings::from(const ParamSet& params) { return settings_from(params, sample_bindings()); }

SampleSettings SampleSettings::preset(const std::string& name) {
  SampleSettings s;
  if (name == "av1") {
    s.history_s = 2.0;
    s.future_s = 3.0;
  } else if (name == "av2") {
    s.history_s = 5.0;
    s.future_s = 6.0;
  } else if (name == "interaction") {
    s.history_s = 1.0;
    s.future_s = 3.0;
  } else {
    throw ParamError("unknown setting '" + name + "' (expected av1, av2 or interaction)");
  }
  return s;
}

namespace {
std::size_t steps_for(double seconds, double dt) {
  return static_cast<std::size_t>(std::llround(seconds / dt));
}
}  // namespace

std::optional<Polyline> ground_truth(const Scene& scene, const PredictionSample& sample) {
  const Track* track = scene.find_track(sample.target_id);
  if (!track) return std::nullopt;
  Polyline truth;
  for (std::size_t k = sample.t0 + 1; k <= sample.last_step(); ++k) {
    if (k >= track->steps() || !track->valid[k]) return std::nullopt;
    truth.push_back(track->position[k]);
  }
  return truth;
}

SampleSelection select_samples(const Scene& scene, const SampleSettings& settings) {
  SampleSelection out;
  if (scene.num_steps == 0 || !(scene.dt > 0.0)) return out;
  if (!on_step(scene, kBenchmarkStep)) {
    out.skipped_off_grid = 1;
    return out;
  }
  const std::size_t history = std::max<std::size_t>(1, steps_for(settings.history_s, scene.dt));
  const std::size_t future = std::max<std::size_t>(1, steps_for(settings.future_s, scene.dt));
  if (history + future > scene.num_steps) return out;

  auto consider = [&](const Track& track, std::size_t t0, SampleOrigin origin) {
    const PredictionSample sample{scene.id, track.id, t0, history, future, origin};
    // Windows only count agents present at their current step; the rest were never candidates.
    if (origin == SampleOrigin::Window && !track.valid[t0]) return;
    if (origin == SampleOrigin::Window && !is_vehicle(track.type)) {
      ++out.skipped_not_vehicle;
      return;
    }
    // Without ground truth (test scenarios) only the history must be there.
    const std::size_t last_needed = scene.has_ground_truth ? sample.last_step() : t0;
    const bool complete = track.valid_over(sample.first_step(), last_needed);
    // A prediction needs at least the current position and the final ground truth.
    const bool usable = track.valid[t0] && track.valid[last_needed];
    if (!usable || (settings.require_full_window && !complete)) {
      ++out.skipped_incomplete;
      return;
    }
    if (origin != SampleOrigin::Focal &&
        track.max_displacement(sample.first_step(), last_needed) < settings.min_displacement_m) {
      ++out.skipped_static;
      return;
    }
    out.samples.push_back(sample);
  };

  const bool forecasting = settings.official_targets && scene.focal_track_id && scene.observed_steps > 0;
  if (forecasting) {
    const std::size_t t0 = scene.observed_steps - 1;
    if (t0 + 1 < history || (scene.has_ground_truth && t0 + future >= scene.num_steps)) return out;
    for (const Track& track : scene.tracks) {
      if (track.role == TrackRole::Focal) consider(track, t0, SampleOrigin::Focal);
      else if (track.role == TrackRole::Scored) consider(track, t0, SampleOrigin::Scored);
    }
    return out;
  }

  const std::size_t stride = std::max<std::size_t>(1, steps_for(settings.stride_s, scene.dt));
  for (std::size_t t0 = history - 1; t0 + future < scene.num_steps; t0 += stride) {
    for (const Track& track : scene.tracks) consider(track, t0, SampleOrigin::Window);
  }
  return out;
}

}  // namespace prime
