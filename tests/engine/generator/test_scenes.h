#pragma once
// Hand-made maps and scenes for generator tests, each described where it is built.
#include "map/lane_map.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <cmath>
#include <memory>
#include <numbers>

namespace prime::testing {

// Lane `id` along a polyline with boundaries half_width to either side.
inline LaneSegment lane_along(LaneId id, const Polyline& center, double half_width = 1.75) {
  LaneSegment l;
  l.id = id;
  l.centerline = center;
  for (std::size_t i = 0; i < center.size(); ++i) {
    const Vec2 dir = (i + 1 < center.size() ? center[i + 1] - center[i] : center[i] - center[i - 1]).normalized();
    const Vec2 left(-dir.y(), dir.x());
    l.left_boundary.push_back(center[i] + half_width * left);
    l.right_boundary.push_back(center[i] - half_width * left);
  }
  return l;
}

// Counter-clockwise arc of radius R around the origin from angle a0 to a1.
inline Polyline arc(double R, double a0, double a1, double step_m = 1.0) {
  Polyline p;
  const int n = std::max(2, static_cast<int>(std::ceil(R * std::abs(a1 - a0) / step_m)) + 1);
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / (n - 1);
    p.emplace_back(R * std::cos(a), R * std::sin(a));
  }
  return p;
}

inline Polyline straight_line(Vec2 a, Vec2 b, double step_m = 1.0) {
  const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / step_m)) + 1);
  Polyline p;
  for (int i = 0; i < n; ++i) p.push_back(a + (b - a) * (static_cast<double>(i) / (n - 1)));
  return p;
}

// One state of the target of a hand-made scene.
struct TargetStep {
  Vec2 position;
  double heading = 0.0;
  Vec2 velocity;
};

// A scene of one vehicle "target" on `map`, 20 observed + 30 future steps at dt 0.1 (t0 =
// 19), every step recorded: `step(k)` gives step k's state and is called for k = 0..49 in
// order, so it may carry state from one step to the next.
template <class StepOf>
Scene scene_with_target(std::shared_ptr<const LaneMap> map, StepOf step) {
  Scene scene;
  scene.id = "hand-made";
  scene.map = std::move(map);
  scene.dt = 0.1;
  scene.num_steps = 50;
  Track t;
  t.id = "target";
  t.type = AgentType::Vehicle;
  for (std::size_t k = 0; k < 50; ++k) {
    const TargetStep st = step(k);
    t.position.push_back(st.position);
    t.heading.push_back(st.heading);
    t.velocity.push_back(st.velocity);
    t.valid.push_back(1);
  }
  t.has_heading = true;
  scene.tracks.push_back(t);
  return scene;
}

// A target driving along `path` at constant `speed`, current step t0 = 19 at arc length s_at_t0.
inline Scene scene_on_path(std::shared_ptr<const LaneMap> map, const Polyline& path, double speed, double s_at_t0) {
  const auto arc_len = cumulative_arc_length(path);
  return scene_with_target(std::move(map), [&](std::size_t k) {
    const double s = s_at_t0 + speed * 0.1 * (static_cast<double>(k) - 19.0);
    const Vec2 p = point_at(path, arc_len, s);
    const Vec2 q = point_at(path, arc_len, s + 0.1);
    return TargetStep{p, std::atan2(q.y() - p.y(), q.x() - p.x()), speed * (q - p).normalized()};
  });
}

inline PredictionSample sample_at_19() { return {"hand-made", "target", 19, 20, 30, SampleOrigin::Window}; }

}  // namespace prime::testing
