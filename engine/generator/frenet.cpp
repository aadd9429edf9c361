#include "generator/frenet.h"

#include <cmath>

namespace prime {

// Notation: d' and d'' are derivatives of d with respect to s (not time); the time
// derivatives follow from d_d = d' s_d and d_dd = d'' s_d^2 + d' s_dd.

bool frenet_to_cartesian(const ReferencePoint& ref, const FrenetState& st, CartesianState& out) {
  const double one_minus = 1.0 - ref.kappa * st.d;
  if (!(one_minus > 1e-6)) return false;
  const double cos_r = ref.cos_heading, sin_r = ref.sin_heading;
  // d' from time derivatives; a (nearly) stopped vehicle has no defined lateral slope, and
  // by continuity of the sampled profiles it moves along the path.
  const double s_d = st.s_d;
  double dp = 0.0, dpp = 0.0;
  if (std::abs(s_d) > 1e-6) {
    dp = st.d_d / s_d;
    dpp = (st.d_dd - dp * st.s_dd) / (s_d * s_d);
  }
  // delta = atan2(d', 1 - kappa_r d) with one_minus > 0, so cos and tan follow without trig.
  const double hyp = std::sqrt(one_minus * one_minus + dp * dp);
  const double cos_delta = one_minus / hyp;
  const double tan_delta = dp / one_minus;
  const double delta = std::atan(tan_delta);
  const double kappa_r_d_prime = ref.dkappa * st.d + ref.kappa * dp;

  out.position = ref.position + st.d * Vec2(-sin_r, cos_r);
  out.heading = wrap_angle(ref.heading + delta);
  out.kappa = (((dpp + kappa_r_d_prime * tan_delta) * cos_delta * cos_delta) / one_minus + ref.kappa) *
              cos_delta / one_minus;
  out.speed = std::sqrt(one_minus * one_minus * s_d * s_d + st.d_d * st.d_d);
  const double delta_prime = one_minus / cos_delta * out.kappa - ref.kappa;
  out.accel = st.s_dd * one_minus / cos_delta + s_d * s_d / cos_delta * (dp * delta_prime - kappa_r_d_prime);
  return true;
}

bool cartesian_to_frenet(const ReferencePoint& ref, const CartesianState& st, FrenetState& out) {
  const double cos_r = ref.cos_heading, sin_r = ref.sin_heading;
  const Vec2 off = st.position - ref.position;
  const double d = cos_r * off.y() - sin_r * off.x();
  const double one_minus = 1.0 - ref.kappa * d;
  if (!(one_minus > 1e-6)) return false;
  const double delta = wrap_angle(st.heading - ref.heading);
  const double cos_delta = std::cos(delta);
  if (!(cos_delta > 1e-9)) return false;
  const double tan_delta = std::tan(delta);
  const double dp = one_minus * tan_delta;
  const double kappa_r_d_prime = ref.dkappa * d + ref.kappa * dp;
  const double dpp = -kappa_r_d_prime * tan_delta +
                     one_minus / (cos_delta * cos_delta) * (st.kappa * one_minus / cos_delta - ref.kappa);
  const double s_d = st.speed * cos_delta / one_minus;
  const double delta_prime = one_minus / cos_delta * st.kappa - ref.kappa;
  const double s_dd = (st.accel * cos_delta - s_d * s_d * (dp * delta_prime - kappa_r_d_prime)) / one_minus;

  out.s = ref.s;
  out.s_d = s_d;
  out.s_dd = s_dd;
  out.d = d;
  out.d_d = dp * s_d;
  out.d_dd = dpp * s_d * s_d + dp * s_dd;
  return true;
}

}  // namespace prime
