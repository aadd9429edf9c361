#include "generator/frenet.h"

#include <cmath>

namespace prime {

// Notation as in frenet.h: d' and d'' are derivatives of d with respect to s.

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
