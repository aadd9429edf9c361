#pragma once
// Recordings come at any rate (CommonRoad: 0.04 s, 0.1 s, 0.2 s steps; inD 25 Hz); the
// benchmark's samples, metrics and every method live on one 10 Hz grid. Scenes keep their
// raw recording (the scene view shows it); samples are cut from the scene resampled here.
#include "scene/scene.h"

namespace prime {

// The benchmark grid step, seconds (Argoverse 1/2 and INTERACTION: 10 Hz).
inline constexpr double kBenchmarkStep = 0.1;

// Steps measured from real clocks jitter (an AV2 sensor log's median frame gap is
// 0.0999... s): within this fraction of the grid step a scene counts as on the grid.
inline constexpr double kStepTolerance = 0.01;

// Whether the scene's step is `step` (to kStepTolerance).
bool on_step(const Scene& scene, double step = kBenchmarkStep);

// The scene on a grid of `step` seconds starting at its first step. A grid time between
// two consecutive valid recordings of a track is interpolated, smooth in position (cubic
// Hermite with the recorded velocities, or with finite-difference tangents where the track
// has none) and in heading (along the shorter arc, unwrapped); a grid time that falls on a
// recording copies it; any other grid time (no recording on both sides of it) stays
// unobserved. Official observed steps, timestamps, map, roles and metadata carry over;
// metadata["resampled_from_dt"] records the raw step. A scene already on `step` comes
// back unchanged.
Scene resample_scene(const Scene& raw, double step = kBenchmarkStep);

}  // namespace prime
