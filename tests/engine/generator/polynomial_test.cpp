#include "generator/polynomial.h"

#include <gtest/gtest.h>

namespace prime {
namespace {

TEST(Polynomial, QuarticHitsItsFiveBoundaryConditions) {
  for (double T : {1.0, 3.0, 6.0}) {
    const QuarticPolynomial q = quartic_from_boundary(12.5, 8.0, -1.5, 3.0, 0.7, T);
    EXPECT_NEAR(q.value(0), 12.5, 1e-9);
    EXPECT_NEAR(q.d1(0), 8.0, 1e-9);
    EXPECT_NEAR(q.d2(0), -1.5, 1e-9);
    EXPECT_NEAR(q.d1(T), 3.0, 1e-9);
    EXPECT_NEAR(q.d2(T), 0.7, 1e-9);
  }
}

TEST(Polynomial, QuinticHitsItsSixBoundaryConditions) {
  for (double T : {1.0, 3.0, 6.0}) {
    const QuinticPolynomial q = quintic_from_boundary(0.4, -0.3, 0.2, -2.5, 0.1, -0.05, T);
    EXPECT_NEAR(q.value(0), 0.4, 1e-9);
    EXPECT_NEAR(q.d1(0), -0.3, 1e-9);
    EXPECT_NEAR(q.d2(0), 0.2, 1e-9);
    EXPECT_NEAR(q.value(T), -2.5, 1e-9);
    EXPECT_NEAR(q.d1(T), 0.1, 1e-9);
    EXPECT_NEAR(q.d2(T), -0.05, 1e-9);
  }
}

TEST(Polynomial, DerivativesAgreeWithFiniteDifferences) {
  const QuinticPolynomial q = quintic_from_boundary(1, 2, 3, 4, 5, 6, 2.0);
  const double h = 1e-5;
  for (double t : {0.3, 1.1, 1.9}) {
    EXPECT_NEAR(q.d1(t), (q.value(t + h) - q.value(t - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(q.d2(t), (q.d1(t + h) - q.d1(t - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(q.d3(t), (q.d2(t + h) - q.d2(t - h)) / (2 * h), 1e-5);
  }
  EXPECT_THROW(quartic_from_boundary(0, 0, 0, 0, 0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace prime
