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
// Over the last second of valid observations: heading change over elapsed time, from the
// recorded headings where the source has them (and they move with the track), else from the
// directions of the first and second half's displacements.
double turn_rate(const Track& track, const std::vector<std::size_t>& steps, double dt, const KalmanSettings& settings) {
  if (steps.size() < 3) return 0.0;
  const std::size_t last = steps.back();
  std::size_t first_i = steps.size() - 1;
  while (first_i > 0 && static_cast<double>(last - steps[first_i - 1]) * dt <= 1.0 + 1e-9) --first_i;
  const std::size_t first = steps[first_i];
  const double elapsed = static_cast<double>(last - first) * dt;
  if (elapsed < 3.0 * dt) return 0.0;
  const double path_speed = (track.position[last] - track.position[first]).norm() / elapsed;
  if (path_speed < 2.0 * settings.heading_min_speed) return 0.0;
  if (track.has_heading) return wrap_angle(track.heading[last] - track.heading[first]) / elapsed;
  const std::size_t mid = steps[(first_i + steps.size() - 1) / 2];
  const Vec2 a = track.position[mid] - track.position[first];
  const Vec2 b = track.position[last] - track.position[mid];
  if (a.norm() < 0.3 || b.norm() < 0.3) return 0.0;
  // The two chords' directions are the headings at about a quarter and three quarters.
  return wrap_angle(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x())) / (0.5 * elapsed);
}

// The filter's model, shared by the estimate and the smoother: state (x, y, vx, vy), constant
// velocity with discrete white-noise acceleration, positions observed with position_noise.
struct ConstantVelocityModel {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  Eigen::Matrix2d R;
  ConstantVelocityModel(double dt, const KalmanSettings& settings) {
    F(0, 2) = F(1, 3) = dt;
    const double q = settings.accel_noise * settings.accel_noise;
    Q(0, 0) = Q(1, 1) = q * dt * dt * dt * dt / 4.0;
    Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * dt * dt * dt / 2.0;
    Q(2, 2) = Q(3, 3) = q * dt * dt;
    H(0, 0) = H(1, 1) = 1.0;
    R = Eigen::Matrix2d::Identity() * (settings.position_noise * settings.position_noise);
  }
};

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
  const ConstantVelocityModel model(dt, settings);
  const Mat4& F = model.F;
  const Mat4& Q = model.Q;
  const auto& H = model.H;
  const Eigen::Matrix2d& R = model.R;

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
  out.yaw_rate = turn_rate(track, steps, dt, settings);
  return out;
}

}  // namespace prime

namespace prime {

SmoothedTrack smooth_track(const Track& track, std::size_t first, std::size_t last, double dt,
                           const KalmanSettings& settings) {
  if (last >= track.steps() || first > last) throw std::invalid_argument("smooth_track: window outside the track");
  if (!(dt > 0.0)) throw std::invalid_argument("smooth_track: dt must be positive");
  std::size_t start = last + 1;
  for (std::size_t k = first; k <= last; ++k) {
    if (!track.valid[k]) continue;
    const Vec2& p = track.position[k];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw std::invalid_argument("smooth_track: track " + track.id + " has a non-finite position at step " +
                                  std::to_string(k));
    if (start > last) start = k;
  }
  if (start > last) throw std::invalid_argument("smooth_track: track " + track.id + " has no observation in the window");

  using Vec4 = Eigen::Vector4d;
  using Mat4 = Eigen::Matrix4d;
  const double r2 = settings.position_noise * settings.position_noise;
  const ConstantVelocityModel model(dt, settings);
  const Mat4& F = model.F;
  const Mat4& Q = model.Q;
  const auto& H = model.H;
  const Eigen::Matrix2d& R = model.R;

  const std::size_t n = last - start + 1;
  std::vector<Vec4> xf(n), xp(n);
  std::vector<Mat4> Pf(n), Pp(n);
  Vec4 x;
  x << track.position[start], 0.0, 0.0;
  Mat4 P = Mat4::Zero();
  P(0, 0) = P(1, 1) = r2;
  P(2, 2) = P(3, 3) = 100.0;
  xp[0] = x;
  Pp[0] = P;
  xf[0] = x;
  Pf[0] = P;
  for (std::size_t i = 1; i < n; ++i) {
    x = F * x;
    P = F * P * F.transpose() + Q;
    xp[i] = x;
    Pp[i] = P;
    const std::size_t k = start + i;
    if (track.valid[k]) {
      const Eigen::Vector2d innovation = track.position[k] - H * x;
      const Eigen::Matrix2d S = H * P * H.transpose() + R;
      const Eigen::Matrix<double, 4, 2> K = P * H.transpose() * S.inverse();
      x += K * innovation;
      P = (Mat4::Identity() - K * H) * P;
    }
    xf[i] = x;
    Pf[i] = P;
  }
  std::vector<Vec4> xs = xf;
  for (std::size_t i = n - 1; i-- > 0;) {
    const Mat4 C = Pf[i] * F.transpose() * Pp[i + 1].inverse();
    xs[i] = xf[i] + C * (xs[i + 1] - xp[i + 1]);
  }
  SmoothedTrack out;
  out.first = first;
  // Steps before the first observation hold it, still.
  for (std::size_t k = first; k < start; ++k) {
    out.position.push_back(xs[0].head<2>());
    out.velocity.push_back(Vec2::Zero());
  }
  for (std::size_t i = 0; i < n; ++i) {
    out.position.push_back(xs[i].head<2>());
    out.velocity.push_back(xs[i].tail<2>());
  }
  return out;
}

}  // namespace prime
