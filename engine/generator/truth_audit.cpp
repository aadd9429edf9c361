#include "generator/truth_audit.h"

#include "generator/feasibility.h"

#include <cmath>
#include <stdexcept>

namespace prime {

TruthAudit audit_truth(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
  TruthAudit audit;
  const Track* target = scene.find_track(sample.target_id);
  if (!target || !scene.map || sample.future_steps == 0 || sample.last_step() >= target->steps()) return audit;
  for (std::size_t k = sample.t0 + 1; k <= sample.last_step(); ++k)
    if (!target->valid[k]) return audit;
  SmoothedTrack smooth;
  try {
    smooth = smooth_track(*target, sample.first_step(), sample.last_step(), scene.dt, settings.kalman);
  } catch (const std::invalid_argument&) {
    return audit;
  }
  audit.available = true;
  const ConstraintSettings& cs = settings.constraints;
  const std::size_t n = sample.future_steps;
  const double dt = scene.dt;
  auto at = [&](std::size_t m) { return sample.t0 + m - smooth.first; };  // m = 0 .. n (0 = t0)

  std::array<TruthFailure, kRejectReasons.size() + 1> found{};
  auto note = [&](RejectReason r, std::size_t step, double value, double limit) {
    TruthFailure& f = found[static_cast<std::size_t>(r)];
    if (f.reason == RejectReason::None) f = {r, static_cast<int>(step), dt * static_cast<double>(step + 1), value, limit};
    f.worst = std::max(f.worst, value);
  };
  std::vector<Vec2> positions(n);
  for (std::size_t m = 1; m <= n; ++m) positions[m - 1] = smooth.position[at(m)];

  if (cs.environment) {
    const std::vector<ObstacleBox> obstacles = static_obstacles(scene, sample, cs);
    // As for the candidates: off the known surface at t0, the map cannot judge off-road.
    const bool check_surface = !target->valid[sample.t0] || scene.map->on_road_surface(target->position[sample.t0]);
    for (std::size_t m = 1; m <= n; ++m) {
      // The recorded position, not the smoothed one: where the car really was.
      const Vec2& p = target->position[sample.t0 + m];
      if (check_surface && off_mapped_road(*scene.map, p)) note(RejectReason::OffRoad, m - 1, 1.0, 0.0);
      for (const ObstacleBox& box : obstacles)
        if (box.contains(p)) note(RejectReason::Obstacle, m - 1, 1.0, 0.0);
    }
  }
  const Vec2 forward0 = target->has_heading && target->valid[sample.t0]
                            ? Vec2(std::cos(target->heading[sample.t0]), std::sin(target->heading[sample.t0]))
                            : Vec2::Zero();
  double backed = 0.0;  // distance driven backwards faster than kReverseSpeed, as for candidates
  for (std::size_t m = 1; m <= n; ++m) {
    const Vec2& v = smooth.velocity[at(m)];
    const double speed = v.norm();
    // Reverse: against the recorded heading where the source has one.
    double along = 0.0;
    if (target->has_heading) {
      const double h = target->heading[sample.t0 + m];
      along = v.dot(Vec2(std::cos(h), std::sin(h)));
    } else if (forward0.squaredNorm() > 0) {
      along = v.dot(forward0);
    }
    if (along < -kReverseSpeed) {
      backed += -along * dt;
      if (backed > cs.reverse_distance) note(RejectReason::Reverse, m - 1, backed, cs.reverse_distance);
    }
    if (speed > cs.max_speed) note(RejectReason::Speed, m - 1, speed, cs.max_speed);
    // Acceleration along the direction of travel, central differences of the smoothed speed.
    const std::size_t lo = m - 1, hi = std::min(n, m + 1);
    const double accel = (smooth.velocity[at(hi)].norm() - smooth.velocity[at(lo)].norm()) / (dt * static_cast<double>(hi - lo));
    if (std::abs(accel) > cs.max_accel) note(RejectReason::Acceleration, m - 1, std::abs(accel), cs.max_accel);
  }
  // Curvature as the candidates' check measures it: on the positions at the benchmark's step,
  // but only where the truth moves at least the filter's position noise per step. Below that
  // the smoothed track's second differences are of the order of the noise, and the measured
  // curvature (noise / step^2: tens to hundreds of 1/m for a car creeping at a light) says
  // nothing of what the driver steered; the generator plans such motion on the path, d(s).
  SplineScratch scratch;
  std::vector<double> kappa(n);
  spline_curvature(positions.data(), n, kappa.data(), scratch);
  const double min_step = settings.kalman.position_noise;
  for (std::size_t m = 0; m < n; ++m)
    if (kappa[m] > cs.max_curvature && smooth.velocity[at(m + 1)].norm() * dt >= min_step)
      note(RejectReason::Curvature, m, kappa[m], cs.max_curvature);

  for (RejectReason r : kRejectReasons)
    if (found[static_cast<std::size_t>(r)].reason != RejectReason::None) audit.failures.push_back(found[static_cast<std::size_t>(r)]);
  return audit;
}

}  // namespace prime
