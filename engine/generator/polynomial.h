#pragma once
// The longitudinal (quartic) and lateral (quintic) profiles of PRIME's trajectory sampler,
// each fixed by its boundary conditions over [0, T].
#include <array>

namespace prime {

// p(t) = sum c_k t^k, with value, first and second derivative.
template <int Degree>
struct TimePolynomial {
  std::array<double, Degree + 1> c{};

  double value(double t) const {
    double v = 0.0;
    for (int k = Degree; k >= 0; --k) v = v * t + c[k];
    return v;
  }
  double d1(double t) const {
    double v = 0.0;
    for (int k = Degree; k >= 1; --k) v = v * t + k * c[k];
    return v;
  }
  double d2(double t) const {
    double v = 0.0;
    for (int k = Degree; k >= 2; --k) v = v * t + k * (k - 1) * c[k];
    return v;
  }
  double d3(double t) const {
    double v = 0.0;
    for (int k = Degree; k >= 3; --k) v = v * t + k * (k - 1) * (k - 2) * c[k];
    return v;
  }
};

using QuarticPolynomial = TimePolynomial<4>;
using QuinticPolynomial = TimePolynomial<5>;

// s(0) = s0, s'(0) = v0, s''(0) = a0, s'(T) = v1, s''(T) = a1 (free end position).
QuarticPolynomial quartic_from_boundary(double s0, double v0, double a0, double v1, double a1, double T);

// d(0), d'(0), d''(0), d(T), d'(T), d''(T).
QuinticPolynomial quintic_from_boundary(double d0, double v0, double a0, double d1, double v1, double a1,
                                        double T);

}  // namespace prime
