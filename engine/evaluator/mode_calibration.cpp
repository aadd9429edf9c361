#include "evaluator/mode_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace prime {

namespace {

// The features of pick k: (log m, -log s), so both powers enter with a plus sign; m
// relative to the case's largest mass (the probabilities are normalised anyway).
double log_mass(double m, double largest) { return std::log(std::max(m, kModeMassFloor * largest)); }
double neg_log_spread(double s) { return -std::log(std::max(s, kModeSpreadFloorM)); }

double largest_of(const std::vector<double>& v) {
  double top = 0.0;
  for (double x : v) top = std::max(top, x);
  return top > 0.0 ? top : 1.0;
}

// Softmax of a log m + b (-log s) over one case's picks.
std::vector<double> softmax(const std::vector<double>& mass, const std::vector<double>& spread, double a, double b) {
  std::vector<double> z(mass.size());
  const double largest = largest_of(mass);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < mass.size(); ++k) {
    z[k] = a * log_mass(mass[k], largest) + b * neg_log_spread(spread[k]);
    top = std::max(top, z[k]);
  }
  double sum = 0.0;
  for (double& v : z) sum += (v = std::exp(v - top));
  for (double& v : z) v /= sum;
  return z;
}

bool usable(const ModeCase& c) { return c.mass.size() >= 2; }

}  // namespace

std::vector<double> mode_probabilities(const std::vector<double>& mass, const std::vector<double>& spread,
                                       double mass_power, double spread_power) {
  if (mass.size() != spread.size())
    throw std::invalid_argument("mode_probabilities: " + std::to_string(mass.size()) + " masses for " +
                                std::to_string(spread.size()) + " spreads");
  if (mass.empty()) return {};
  return softmax(mass, spread, mass_power, spread_power);
}

double mode_spread(const std::vector<Vec2>& endpoints, const std::vector<double>& scores, const Vec2& pick) {
  double s = 0.0;
  for (std::size_t n = 0; n < std::min(endpoints.size(), scores.size()); ++n) s += scores[n] * (endpoints[n] - pick).norm();
  return s;
}

double mode_log_loss(const std::vector<ModeCase>& cases, double mass_power, double spread_power) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& c : cases) {
    if (!usable(c)) continue;
    const std::vector<double> p = softmax(c.mass, c.spread, mass_power, spread_power);
    sum -= std::log(std::max(p.at(c.nearest), 1e-300));
    ++n;
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

ModeCalibration fit_mode_calibration(const std::vector<ModeCase>& cases, double start_mass_power,
                                     double start_spread_power) {
  std::size_t n = 0;
  for (const auto& c : cases) {
    if (c.mass.size() != c.spread.size())
      throw std::invalid_argument("fit_mode_calibration: a case has " + std::to_string(c.mass.size()) + " masses for " +
                                  std::to_string(c.spread.size()) + " spreads");
    if (!usable(c)) continue;
    if (c.nearest >= c.mass.size())
      throw std::invalid_argument("fit_mode_calibration: nearest pick " + std::to_string(c.nearest) + " of " +
                                  std::to_string(c.mass.size()));
    ++n;
  }
  if (n == 0) throw std::invalid_argument("fit_mode_calibration: no case with two or more picks");
  ModeCalibration out;
  out.cases = n;
  double w[2] = {start_mass_power, start_spread_power};
  out.loss_before = mode_log_loss(cases, w[0], w[1]);
  double loss = out.loss_before;
  for (out.iterations = 0; out.iterations < 100; ++out.iterations) {
    // Gradient and Hessian of the mean loss: sum over cases of E_p[x] - x_nearest and Cov_p[x].
    double g[2] = {0, 0}, h[3] = {0, 0, 0};  // h: xx, xy, yy
    for (const auto& c : cases) {
      if (!usable(c)) continue;
      const std::vector<double> p = softmax(c.mass, c.spread, w[0], w[1]);
      const double largest = largest_of(c.mass);
      double mean[2] = {0, 0}, second[3] = {0, 0, 0};
      for (std::size_t k = 0; k < p.size(); ++k) {
        const double x = log_mass(c.mass[k], largest), y = neg_log_spread(c.spread[k]);
        mean[0] += p[k] * x;
        mean[1] += p[k] * y;
        second[0] += p[k] * x * x;
        second[1] += p[k] * x * y;
        second[2] += p[k] * y * y;
      }
      g[0] += mean[0] - log_mass(c.mass[c.nearest], largest);
      g[1] += mean[1] - neg_log_spread(c.spread[c.nearest]);
      h[0] += second[0] - mean[0] * mean[0];
      h[1] += second[1] - mean[0] * mean[1];
      h[2] += second[2] - mean[1] * mean[1];
    }
    for (double& v : g) v /= static_cast<double>(n);
    for (double& v : h) v /= static_cast<double>(n);
    if (std::hypot(g[0], g[1]) < 1e-9) {
      out.converged = true;
      break;
    }
    // Newton step where the Hessian is positive definite, else the gradient's.
    double step[2] = {-g[0], -g[1]};
    const double det = h[0] * h[2] - h[1] * h[1];
    if (h[0] > 0 && det > 1e-12 * std::max(1.0, h[0] * h[2])) {
      step[0] = -(h[2] * g[0] - h[1] * g[1]) / det;
      step[1] = -(h[0] * g[1] - h[1] * g[0]) / det;
    }
    double t = 1.0, next = loss;
    for (int halvings = 0; halvings < 40; ++halvings, t *= 0.5) {
      next = mode_log_loss(cases, w[0] + t * step[0], w[1] + t * step[1]);
      if (next <= loss) break;
    }
    if (!(next <= loss)) {  // no descent along the step: as good as it gets in floating point
      out.converged = true;
      break;
    }
    w[0] += t * step[0];
    w[1] += t * step[1];
    const bool flat = loss - next < 1e-15;
    loss = next;
    if (flat) {
      out.converged = true;
      break;
    }
  }
  out.mass_power = w[0];
  out.spread_power = w[1];
  out.loss_after = loss;
  return out;
}

}  // namespace prime
