#include "generator/polynomial.h"

#include <stdexcept>

namespace prime {

QuarticPolynomial quartic_from_boundary(double s0, double v0, double a0, double v1, double a1, double T) {
  if (!(T > 0.0)) throw std::invalid_argument("quartic_from_boundary: T must be positive");
  QuarticPolynomial p;
  p.c[0] = s0;
  p.c[1] = v0;
  p.c[2] = 0.5 * a0;
  // Remaining unknowns c3, c4 from the two end conditions:
  //   3 c3 T^2 + 4 c4 T^3 = v1 - v0 - a0 T
  //   6 c3 T   + 12 c4 T^2 = a1 - a0
  const double rv = v1 - v0 - a0 * T;
  const double ra = a1 - a0;
  p.c[3] = (3.0 * rv - ra * T) / (3.0 * T * T);
  p.c[4] = (ra * T - 2.0 * rv) / (4.0 * T * T * T);
  return p;
}

QuinticPolynomial quintic_from_boundary(double d0, double v0, double a0, double d1, double v1, double a1,
                                        double T) {
  if (!(T > 0.0)) throw std::invalid_argument("quintic_from_boundary: T must be positive");
  QuinticPolynomial p;
  p.c[0] = d0;
  p.c[1] = v0;
  p.c[2] = 0.5 * a0;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  // Residuals of the end conditions after the known low-order terms.
  const double rd = d1 - (d0 + v0 * T + 0.5 * a0 * T2);
  const double rv = v1 - (v0 + a0 * T);
  const double ra = a1 - a0;
  // Closed-form solution of [T3 T4 T5; 3T2 4T3 5T4; 6T 12T2 20T3] c = [rd rv ra].
  p.c[3] = (10.0 * rd - 4.0 * rv * T + 0.5 * ra * T2) / T3;
  p.c[4] = (-15.0 * rd + 7.0 * rv * T - ra * T2) / T4;
  p.c[5] = (6.0 * rd - 3.0 * rv * T + 0.5 * ra * T2) / T5;
  return p;
}

}  // namespace prime
