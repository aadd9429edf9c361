#pragma once
// Exact conversion between a vehicle's Cartesian state and its Frenet state on a reference
// path, using the reference's heading, curvature and curvature derivative at the foot point.
#include "generator/reference_path.h"

#include <cmath>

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

// atan within 2e-6 rad (a minimax polynomial on [0, 1], reflected beyond): the heading of
// every sampled state needs one, and libm's atan costs as much as the rest of a conversion.
inline double fast_atan(double x) {
  const double ax = std::abs(x);
  const bool reflect = ax > 1.0;
  const double t = reflect ? 1.0 / ax : ax;
  const double t2 = t * t;
  double p = t * (0.99997726 + t2 * (-0.33262347 + t2 * (0.19354346 + t2 * (-0.11643287 + t2 * (0.05265332 + t2 * -0.01172120)))));
  if (reflect) p = 1.57079632679489661923 - p;
  return std::copysign(p, x);
}

// `ref` must be the foot point of state.position (ReferencePath::project). Returns false
// (leaving `out` untouched) where the state is singular: on the reference's centre of
// curvature (1 - kappa_r d <= 0) or moving sideways (|heading - theta_r| >= 90 degrees).
bool cartesian_to_frenet(const ReferencePoint& ref, const CartesianState& state, FrenetState& out);

// `ref` must be the reference point at state.s. Returns false (leaving `out` untouched) on
// the reference's centre of curvature (1 - kappa_r d <= 0). Inline: it runs for every state
// of every candidate, and inlining lets the sampler's loop keep the reference in registers.
// Notation: d' and d'' are derivatives of d with respect to s (not time); the time
// derivatives follow from d_d = d' s_d and d_dd = d'' s_d^2 + d' s_dd.
// The same conversion from the lateral offset as a function of arc length: d, its slope
// d' = dd/ds and its bend d'' = d^2d/ds^2 (Werling et al. 2010 at low speed). Heading and
// curvature then depend on the path alone, so a vanishing speed cannot blow them up.
// With hyp = sqrt((1 - kappa_r d)^2 + d'^2) and A = d'' (1 - kappa_r d) + (kappa_r d)' d':
//   kappa = (A / hyp^2 + kappa_r) / hyp,   delta' = A / hyp^2,
//   accel = s_dd hyp + s_d^2 (d' delta' - (kappa_r d)') hyp / (1 - kappa_r d),
//   heading = theta_r + atan(d' / (1 - kappa_r d)),   speed = |s_d| hyp.
// (The textbook form through cos delta = (1 - kappa_r d) / hyp and tan delta, rearranged so
// that a conversion costs one square root and two divisions; the generator's constraint
// checks compare the same quantities in squared form without a division, StepLimits in
// candidates.cpp.)
// WithHeading = false leaves out.heading alone: no check reads it, and its atan costs a
// third of a conversion.
template <bool WithHeading = true>
inline bool frenet_to_cartesian_arc(const ReferencePoint& ref, double s_d, double s_dd, double d, double dp,
                                    double dpp, CartesianState& out) {
  const double one_minus = 1.0 - ref.kappa * d;
  if (!(one_minus > 1e-6)) return false;
  const double kappa_r_d_prime = ref.dkappa * d + ref.kappa * dp;
  const double hyp2 = one_minus * one_minus + dp * dp;
  const double hyp = std::sqrt(hyp2);
  const double inv_hyp = 1.0 / hyp;
  const double inv_one_minus = 1.0 / one_minus;
  const double delta_prime = (dpp * one_minus + kappa_r_d_prime * dp) * inv_hyp * inv_hyp;

  out.position = ref.position + d * Vec2(-ref.sin_heading, ref.cos_heading);
  if constexpr (WithHeading) out.heading = wrap_angle(ref.heading + fast_atan(dp * inv_one_minus));
  out.kappa = (delta_prime + ref.kappa) * inv_hyp;
  out.speed = std::abs(s_d) * hyp;
  out.accel = s_dd * hyp + s_d * s_d * (dp * delta_prime - kappa_r_d_prime) * hyp * inv_one_minus;
  return true;
}

inline bool frenet_to_cartesian(const ReferencePoint& ref, const FrenetState& st, CartesianState& out) {
  // d' from time derivatives; a (nearly) stopped vehicle has no defined lateral slope, and
  // by continuity of the sampled profiles it moves along the path.
  const double s_d = st.s_d;
  double dp = 0.0, dpp = 0.0;
  if (std::abs(s_d) > 1e-6) {
    dp = st.d_d / s_d;
    dpp = (st.d_dd - dp * st.s_dd) / (s_d * s_d);
  }
  if (!frenet_to_cartesian_arc(ref, s_d, st.s_dd, st.d, dp, dpp, out)) return false;
  // |s_d| sqrt((1 - kappa_r d)^2 + d'^2) in general; a stopped car may still slide sideways.
  if (!(std::abs(s_d) > 1e-6)) out.speed = std::abs(st.d_d);
  return true;
}

}  // namespace prime
