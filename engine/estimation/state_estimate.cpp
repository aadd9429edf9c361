#include "estimation/state_estimate.h"
#include "params/param_binding.h"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace prime {

namespace {
std::vector<ParamBinding<KalmanSettings>> kalman_bindings() {
  using S = KalmanSettings;
  return {
      {"estimation.accel_noise", &S::accel_noise, 0.1, 20.0, 0.1, "m/s^2", "Kalman process noise: std of the unmodelled acceleration"},
      {"estimation.position_noise", &S::position_noise, 0.01, 5.0, 0.01, "m", "Kalman measurement noise: std of an observed position"},
      {"estimation.heading_min_speed", &S::heading_min_speed, 0.0, 5.0, 0.1, "m/s", "Below this speed the heading comes from the source or the displacement, not the velocity"},
  };
}
}  // namespace

std::vector<ParamSpec> KalmanSettings::param_specs() { return specs_of(kalman_bindings()); }
KalmanSettings KalmanSettings::from(const ParamSet& params) { return settings_from(params, kalman_bindings()); }

TargetState estimate_state(const Track& track, std::size_t first, std::size_t t0, double dt,
                           const KalmanSettings& settings) {
  if (t0 >= track.steps() || first > t0) throw std::invalid_argument("estimate_state: window outside the track");
  if (!(dt > 0.0)) throw std::invalid_argument("estimate_state: dt must be positive");
  std::vector<std::size_t> steps;
  for (std::size_t k = first; k <= t0; ++k) {
    if (!track.valid[k]) continue;
    const Vec2& p = track.position[k];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw std::invalid_argument("estimate_state: track " + track.id + " has a non-finite position at step " +
                                  std::to_string(k));
    steps.push_back(k);
  }
  if (steps.empty()) throw std::invalid_argument("estimate_state: track " + track.id + " has no observation in the window");

  using Vec4 = Eigen::Vector4d;
  using Mat4 = Eigen::Matrix4d;
  Vec4 x;
  x << track.position[steps[0]], 0.0, 0.0;
  Mat4 P = Mat4::Zero();
  const double r2 = settings.position_noise * settings.position_noise;
  P(0, 0) = P(1, 1) = r2;
  P(2, 2) = P(3, 3) = 100.0;  // speed unknown at first: up to ~10 m/s either way
  Mat4 F = Mat4::Identity();
  F(0, 2) = F(1, 3) = dt;
  // Discrete white-noise acceleration model.
  const double q = settings.accel_noise * settings.accel_noise;
  Mat4 Q = Mat4::Zero();
  Q(0, 0) = Q(1, 1) = q * dt * dt * dt * dt / 4.0;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt * dt * dt / 2.0;
  Q(2, 2) = Q(3, 3) = q * dt * dt;
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H(0, 0) = H(1, 1) = 1.0;
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * r2;

  for (std::size_t k = steps[0] + 1; k <= t0; ++k) {
    x = F * x;
    P = F * P * F.transpose() + Q;
    if (!track.valid[k]) continue;
    const Eigen::Vector2d innovation = track.position[k] - H * x;
    const Eigen::Matrix2d S = H * P * H.transpose() + R;
    const Eigen::Matrix<double, 4, 2> K = P * H.transpose() * S.inverse();
    x += K * innovation;
    P = (Mat4::Identity() - K * H) * P;
  }

  TargetState out;
  out.position = x.head<2>();
  out.velocity = x.tail<2>();
  out.speed = out.velocity.norm();
  out.observations = steps.size();
  if (out.speed >= settings.heading_min_speed || steps.size() < 2) {
    out.heading = std::atan2(out.velocity.y(), out.velocity.x());
  }
  if (out.speed < settings.heading_min_speed) {
    const Vec2 moved = track.position[steps.back()] - track.position[steps.front()];
    if (track.has_heading && track.valid[t0]) out.heading = track.heading[t0];
    else if (moved.norm() > 0.5) out.heading = std::atan2(moved.y(), moved.x());
  }
  return out;
}

}  // namespace prime
