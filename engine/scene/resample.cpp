#include "scene/resample.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace prime {

namespace {

double shorter_arc(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// Tangent (m per raw step) at valid step k: the recorded velocity where the track has one,
// otherwise a finite difference over the valid neighbours.
Vec2 tangent(const Track& t, std::size_t k, double raw_dt) {
  if (t.has_velocity) return t.velocity[k] * raw_dt;
  const bool prev = k > 0 && t.valid[k - 1];
  const bool next = k + 1 < t.steps() && t.valid[k + 1];
  if (prev && next) return 0.5 * (t.position[k + 1] - t.position[k - 1]);
  if (next) return t.position[k + 1] - t.position[k];
  if (prev) return t.position[k] - t.position[k - 1];
  return Vec2::Zero();
}

}  // namespace

bool on_step(const Scene& scene, double step) { return std::fabs(scene.dt - step) <= kStepTolerance * step; }

Scene resample_scene(const Scene& raw, double step) {
  if (on_step(raw, step) || raw.num_steps == 0 || !(raw.dt > 0.0) || !(step > 0.0)) return raw;
  constexpr double kEps = 1e-9;
  const double ratio = step / raw.dt;  // raw steps per grid step
  const auto steps_within = [&](std::size_t raw_steps) {
    return static_cast<std::size_t>(std::floor(static_cast<double>(raw_steps - 1) * raw.dt / step + kEps)) + 1;
  };

  Scene out;
  out.id = raw.id;
  out.source = raw.source;
  out.map = raw.map;
  out.dt = step;
  out.num_steps = steps_within(raw.num_steps);
  out.focal_track_id = raw.focal_track_id;
  out.observed_steps = raw.observed_steps == 0 ? 0 : steps_within(raw.observed_steps);
  out.has_ground_truth = raw.has_ground_truth;
  out.metadata = raw.metadata;
  std::ostringstream dt_text;
  dt_text << raw.dt;
  out.metadata["resampled_from_dt"] = dt_text.str();
  out.warnings = raw.warnings;

  if (raw.timestamps_ns.size() == raw.num_steps) {
    out.timestamps_ns.resize(out.num_steps);
    for (std::size_t g = 0; g < out.num_steps; ++g) {
      const double u = static_cast<double>(g) * ratio;
      const auto k0 = std::min(static_cast<std::size_t>(std::floor(u + kEps)), raw.num_steps - 1);
      const std::size_t k1 = std::min(k0 + 1, raw.num_steps - 1);
      const double f = std::clamp(u - static_cast<double>(k0), 0.0, 1.0);
      out.timestamps_ns[g] = raw.timestamps_ns[k0] +
                             static_cast<std::int64_t>(std::llround(f * static_cast<double>(raw.timestamps_ns[k1] - raw.timestamps_ns[k0])));
    }
  }

  for (const Track& t : raw.tracks) {
    Track r;
    r.id = t.id;
    r.type = t.type;
    r.category = t.category;
    r.role = t.role;
    r.has_heading = t.has_heading;
    r.has_velocity = t.has_velocity;
    r.size = t.size;
    r.position.assign(out.num_steps, Vec2::Zero());
    r.heading.assign(out.num_steps, 0.0);
    r.velocity.assign(out.num_steps, Vec2::Zero());
    r.valid.assign(out.num_steps, 0);
    for (std::size_t g = 0; g < out.num_steps; ++g) {
      const double u = static_cast<double>(g) * ratio;
      const double k_near = std::round(u);
      if (std::fabs(u - k_near) <= kEps * std::max(1.0, u)) {  // on a recording
        const auto k = static_cast<std::size_t>(k_near);
        if (k < t.steps() && t.valid[k]) {
          r.valid[g] = 1;
          r.position[g] = t.position[k];
          r.heading[g] = t.heading[k];
          r.velocity[g] = t.velocity[k];
        }
        continue;
      }
      const auto k0 = static_cast<std::size_t>(std::floor(u));
      const std::size_t k1 = k0 + 1;
      if (k1 >= t.steps() || !t.valid[k0] || !t.valid[k1]) continue;  // no recording on both sides
      const double s = u - static_cast<double>(k0);
      const Vec2 p0 = t.position[k0], p1 = t.position[k1];
      const Vec2 m0 = tangent(t, k0, raw.dt), m1 = tangent(t, k1, raw.dt);
      const double s2 = s * s, s3 = s2 * s;
      r.position[g] = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
      // Velocity: the derivative of the same curve (per raw step, to m/s).
      const Vec2 dp = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 + (3 * s2 - 2 * s) * m1;
      r.velocity[g] = dp / raw.dt;
      r.heading[g] = shorter_arc(t.heading[k0] + s * shorter_arc(t.heading[k1] - t.heading[k0]));
      r.valid[g] = 1;
    }
    out.tracks.push_back(std::move(r));
  }
  return out;
}

}  // namespace prime
