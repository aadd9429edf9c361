#pragma once
// Step 1 of PRIME's generator: the target's current state from its noisy, possibly gappy
// observed positions, by a constant-velocity Kalman filter. Acceleration and turn rate
// start at zero, as in the paper.
#include "params/param_spec.h"
#include "scene/scene.h"

#include <vector>

namespace prime {

struct KalmanSettings {
  double accel_noise = 3.0;     // std of the white acceleration driving the model, m/s^2
  double position_noise = 0.3;  // std of a position measurement, m
  double heading_min_speed = 0.5;  // below this, heading from the source or the displacement

  static std::vector<ParamSpec> param_specs();
  static KalmanSettings from(const ParamSet& params);
};

struct TargetState {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double speed = 0.0;
  double heading = 0.0;
  std::size_t observations = 0;  // valid points the filter used
};

// Filters the valid steps of track in [first, t0]; missing steps are predicted through.
// Throws std::invalid_argument when there is no valid, finite observation in the window or
// t0 is outside the track.
TargetState estimate_state(const Track& track, std::size_t first, std::size_t t0, double dt,
                           const KalmanSettings& settings);

}  // namespace prime
