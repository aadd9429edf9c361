#pragma once
// Exact conversion between a vehicle's Cartesian state and its Frenet state on a reference
// path, using the reference's heading, curvature and curvature derivative at the foot point.
#include "generator/reference_path.h"

namespace prime {

// Time derivatives along (s) and across (d) the reference path.
struct FrenetState {
  double s = 0.0, s_d = 0.0, s_dd = 0.0;
  double d = 0.0, d_d = 0.0, d_dd = 0.0;
};

struct CartesianState {
  Vec2 position = Vec2::Zero();
  double heading = 0.0;
  double speed = 0.0;
  double accel = 0.0;   // along the direction of travel
  double kappa = 0.0;   // signed path curvature
};

// `ref` must be the reference point at state.s. Returns false (leaving `out` untouched)
// where the state is singular: on the reference's centre of curvature (1 - kappa_r d <= 0)
// or moving sideways (|heading - theta_r| >= 90 degrees).
bool frenet_to_cartesian(const ReferencePoint& ref, const FrenetState& state, CartesianState& out);

// `ref` must be the foot point of state.position (ReferencePath::project).
bool cartesian_to_frenet(const ReferencePoint& ref, const CartesianState& state, FrenetState& out);

}  // namespace prime
