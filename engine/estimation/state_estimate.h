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
  // Turn rate over the last second of the history (rad/s, positive turning left), from the
  // recorded headings where the source has them, else from the displacements; 0 below
  // twice heading_min_speed, where neither is reliable. Only the fallback path uses it.
  double yaw_rate = 0.0;
  std::size_t observations = 0;  // valid points the filter used
};

// Filters the valid steps of track in [first, t0]; missing steps are predicted through.
// Throws std::invalid_argument when there is no valid, finite observation in the window or
// t0 is outside the track.
TargetState estimate_state(const Track& track, std::size_t first, std::size_t t0, double dt,
                           const KalmanSettings& settings);

// The same constant-velocity model run forward and then backward (Rauch-Tung-Striebel) over
// the valid steps of track in [first, last]: the track as the state estimate sees it, with
// the same noise assumptions, at every step of the window (gaps filled by the model). Used
// to audit the ground truth with the generator's own checks. Throws std::invalid_argument
// like estimate_state.
struct SmoothedTrack {
  std::size_t first = 0;
  std::vector<Vec2> position, velocity;  // one per step in [first, last]
};
SmoothedTrack smooth_track(const Track& track, std::size_t first, std::size_t last, double dt,
                           const KalmanSettings& settings);

}  // namespace prime
