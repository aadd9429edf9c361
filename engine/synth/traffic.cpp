#include "synth/traffic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace prime::synth {

const char* to_string(Maneuver m) {
  switch (m) {
    case Maneuver::KeepLane: return "keep_lane";
    case Maneuver::ChangeLaneLeft: return "change_lane_left";
    case Maneuver::ChangeLaneRight: return "change_lane_right";
    case Maneuver::TurnLeft: return "turn_left";
    case Maneuver::TurnRight: return "turn_right";
    case Maneuver::BrakeToStop: return "brake_to_stop";
    case Maneuver::AccelerateFromRest: return "accelerate_from_rest";
    case Maneuver::UTurn: return "u_turn";
    case Maneuver::Walk: return "walk";
    case Maneuver::Stand: return "stand";
    case Maneuver::Cycle: return "cycle";
  }
  return "keep_lane";
}

const std::vector<Maneuver>& driving_maneuvers() {
  static const std::vector<Maneuver> all{Maneuver::KeepLane,  Maneuver::ChangeLaneLeft, Maneuver::ChangeLaneRight,
                                         Maneuver::TurnLeft,  Maneuver::TurnRight,      Maneuver::BrakeToStop,
                                         Maneuver::AccelerateFromRest, Maneuver::UTurn};
  return all;
}

namespace {

constexpr double kPathSpacing = 0.05;

double smoothstep5(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

void finish_arc(RoutePath& path) {
  path.arc = cumulative_arc_length(path.points);
}

std::size_t segment_index(const RoutePath& path, double s) {
  // Index i of the segment [i, i+1] holding s.
  const auto it = std::upper_bound(path.arc.begin(), path.arc.end(), s);
  std::size_t i = static_cast<std::size_t>(it - path.arc.begin());
  i = i == 0 ? 0 : i - 1;
  return std::min(i, path.points.size() - 2);
}

double heading_at(const RoutePath& path, double s) {
  const std::size_t i = segment_index(path, s);
  const Vec2 d = path.points[i + 1] - path.points[i];
  return std::atan2(d.y(), d.x());
}

double interpolate_per_metre(const std::vector<double>& values, double s) {
  if (values.empty()) return 0.0;
  const double x = std::clamp(s, 0.0, static_cast<double>(values.size() - 1));
  const auto i = static_cast<std::size_t>(x);
  if (i + 1 >= values.size()) return values.back();
  const double u = x - static_cast<double>(i);
  return values[i] * (1.0 - u) + values[i + 1] * u;
}

}  // namespace

std::optional<double> RoutePath::arc_at_station(std::size_t route_index, double s) const {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (lane[i] == route_index && station[i] >= s - 1e-9) return arc[i];
  return std::nullopt;
}

RoutePath build_route_path(const RoadNetwork& net, const std::vector<LaneId>& route,
                           const std::optional<LaneChange>& change) {
  if (route.empty()) throw std::invalid_argument("build_route_path: empty route");
  RoutePath path;
  for (std::size_t k = 0; k < route.size(); ++k) {
    const SynthLane* lane = net.find(route[k]);
    if (!lane) throw std::invalid_argument("build_route_path: unknown lane " + std::to_string(route[k]));
    const ReferenceCurve& curve = net.curves[lane->curve];
    const bool changing = change && change->curve == lane->curve;
    const double span = lane->s_end - lane->s_begin;
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(span / kPathSpacing - 1e-9)));
    for (std::size_t i = 0; i <= n; ++i) {
      const double s = lane->s_begin + span * static_cast<double>(i) / static_cast<double>(n);
      const double offset =
          changing ? change->from_offset +
                         (change->to_offset - change->from_offset) * smoothstep5((s - change->s_begin) / change->length)
                   : lane->offset;
      const Vec2 p = curve.offset_point(s, offset);
      if (!path.points.empty() && (p - path.points.back()).norm() < 1e-3) continue;
      path.points.push_back(p);
      path.station.push_back(s);
      path.lane.push_back(k);
    }
  }
  finish_arc(path);
  path.lane_end.assign(route.size(), 0.0);
  for (std::size_t i = 0; i < path.points.size(); ++i) path.lane_end[path.lane[i]] = path.arc[i];
  return path;
}

void shift_path(RoutePath& path, double offset) {
  const std::size_t n = path.points.size();
  if (n < 2) return;
  Polyline shifted(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 t = (path.points[std::min(i + 1, n - 1)] - path.points[i == 0 ? 0 : i - 1]).normalized();
    shifted[i] = path.points[i] + offset * Vec2(-t.y(), t.x());
  }
  path.points = std::move(shifted);
  finish_arc(path);
  for (std::size_t i = 0; i < n; ++i) path.lane_end[path.lane[i]] = path.arc[i];
}

RoutePath polyline_path(const Polyline& line) {
  RoutePath path;
  const auto arc = cumulative_arc_length(line);
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(arc.back() / kPathSpacing)));
  for (std::size_t i = 0; i <= n; ++i) {
    const double s = arc.back() * static_cast<double>(i) / static_cast<double>(n);
    path.points.push_back(point_at(line, arc, s));
    path.station.push_back(s);
    path.lane.push_back(0);
  }
  finish_arc(path);
  path.lane_end = {path.length()};
  return path;
}

std::vector<double> speed_profile(const RoutePath& path, double desired_speed, double max_lateral_accel,
                                  double decel) {
  const auto n = static_cast<std::size_t>(std::floor(path.length())) + 1;
  std::vector<double> limit(n, desired_speed);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    const double s0 = std::max(0.0, s - 1.5), s1 = std::min(path.length(), s + 1.5);
    if (s1 - s0 < 0.5) continue;
    const double curvature = std::abs(wrap_angle(heading_at(path, s1) - heading_at(path, s0))) / (s1 - s0);
    if (curvature > 1e-6) limit[i] = std::min(limit[i], std::sqrt(max_lateral_accel / curvature));
  }
  for (std::size_t i = n - 1; i-- > 0;) limit[i] = std::min(limit[i], std::sqrt(limit[i + 1] * limit[i + 1] + 2.0 * decel));
  return limit;
}

namespace {

struct AgentState {
  double s = 0.0;
  double v = 0.0;
  bool entered = false;
  bool exited = false;
  std::vector<std::int8_t> hold_decision;  // -1 undecided, 0 obey, 1 drive through
};

// The nearest agent ahead on `plan`'s path: gap (bumper to bumper) and its speed along it.
struct Leader {
  double gap = std::numeric_limits<double>::infinity();
  double speed = 0.0;
};

bool is_pedestrian(const AgentPlan& p) { return p.type == AgentType::Pedestrian; }

}  // namespace

std::vector<AgentMotion> simulate(const std::vector<AgentPlan>& plans, std::size_t steps, double dt) {
  const std::size_t n = plans.size();
  std::vector<AgentMotion> motions(n);
  std::vector<AgentState> state(n);
  std::vector<std::vector<double>> limits(n);
  for (std::size_t i = 0; i < n; ++i) {
    const AgentPlan& p = plans[i];
    motions[i].position.assign(steps, Vec2::Zero());
    motions[i].heading.assign(steps, 0.0);
    motions[i].speed.assign(steps, 0.0);
    motions[i].path_s.assign(steps, 0.0);
    motions[i].present.assign(steps, 0);
    state[i].s = p.start_s;
    state[i].v = p.start_speed;
    state[i].hold_decision.assign(p.holds.size(), -1);
    if (p.car_following) limits[i] = speed_profile(p.path, p.desired_speed, p.max_lateral_accel, p.comfortable_decel);
  }
  std::vector<double> accel(n, 0.0);
  for (std::size_t k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      AgentState& st = state[i];
      if (st.exited) continue;
      if (k < plans[i].entry_step) continue;
      if (st.entered && st.s >= plans[i].path.length() - 1e-6) {
        st.exited = true;
        continue;
      }
      st.entered = true;
      AgentMotion& m = motions[i];
      m.present[k] = 1;
      m.path_s[k] = st.s;
      m.position[k] = point_at(plans[i].path.points, plans[i].path.arc, st.s);
      m.heading[k] = heading_at(plans[i].path, st.s);
      m.speed[k] = st.v;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const AgentPlan& p = plans[i];
      AgentState& st = state[i];
      if (!motions[i].present[k]) continue;
      if (!p.car_following) {
        bool paused = p.desired_speed <= 0.0;
        for (const auto& [from, until] : p.pauses) paused = paused || (k >= from && k < until);
        const double target = paused ? 0.0 : p.desired_speed;
        accel[i] = std::clamp((target - st.v) / 0.8, -p.comfortable_decel, p.max_accel);
        continue;
      }
      Leader leader;
      for (std::size_t h = 0; h < p.holds.size(); ++h) {
        const Hold& hold = p.holds[h];
        if (k < hold.from_step || k >= hold.until_step) continue;
        const double gap = hold.s - st.s - 0.5 * p.length;
        if (st.hold_decision[h] < 0) {
          const double room = gap - p.min_gap;
          st.hold_decision[h] = (gap < 0.0 || room < st.v * st.v / (2.0 * 3.0)) ? 1 : 0;
        }
        if (st.hold_decision[h] == 0 && gap < leader.gap) leader = {gap, 0.0};
      }
      const double lookahead = std::max(40.0, 4.0 * st.v + 20.0);
      const std::size_t first = segment_index(p.path, st.s);
      const std::size_t last = segment_index(p.path, st.s + lookahead) + 1;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i || !motions[j].present[k] || is_pedestrian(plans[j])) continue;
        const Vec2& q = motions[j].position[k];
        if ((q - motions[i].position[k]).norm() > lookahead + 10.0) continue;
        // Coarse scan a metre at a time, then refine around the best station.
        std::size_t best = first;
        double best_d = std::numeric_limits<double>::infinity();
        for (std::size_t t = first; t <= last; t += 20) {
          const double d = (p.path.points[t] - q).squaredNorm();
          if (d < best_d) best_d = d, best = t;
        }
        const std::size_t lo = best > first + 20 ? best - 20 : first;
        const std::size_t hi = std::min(last, best + 20);
        for (std::size_t t = lo; t <= hi; ++t) {
          const double d = (p.path.points[t] - q).squaredNorm();
          if (d < best_d) best_d = d, best = t;
        }
        const double lateral_limit = 0.5 * (p.width + plans[j].width) + 0.4;
        if (std::sqrt(best_d) > lateral_limit) continue;
        const double along = p.path.arc[best];
        if (along <= st.s) continue;
        const double diff = wrap_angle(motions[j].heading[k] - heading_at(p.path, along));
        if (std::abs(diff) > 1.0) continue;
        const double gap = along - st.s - 0.5 * (p.length + plans[j].length);
        if (gap < leader.gap) leader = {gap, state[j].v * std::cos(diff)};
      }
      const double v0 = std::max(0.1, interpolate_per_metre(limits[i], st.s));
      double a = p.max_accel * (1.0 - std::pow(st.v / v0, 4));
      // IDM only reacts to the limit where it is; drivers brake for the curve they see
      // coming, so take the deceleration that meets every lower limit ahead in time.
      const double horizon = st.v * st.v / (2.0 * 1.0) + 5.0;
      for (double d = 1.0; d <= horizon && st.s + d < p.path.length(); d += 1.0) {
        const double v_ahead = interpolate_per_metre(limits[i], st.s + d);
        if (v_ahead < st.v) a = std::min(a, (v_ahead * v_ahead - st.v * st.v) / (2.0 * d));
      }
      if (std::isfinite(leader.gap)) {
        const double dv = st.v - leader.speed;
        const double wanted = p.min_gap + std::max(0.0, st.v * p.headway_s +
                                                            st.v * dv / (2.0 * std::sqrt(p.max_accel * p.comfortable_decel)));
        a -= p.max_accel * std::pow(wanted / std::max(leader.gap, 0.1), 2);
      }
      accel[i] = std::clamp(a, -6.0, p.max_accel);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!motions[i].present[k]) continue;
      AgentState& st = state[i];
      const double a = accel[i];
      const double v_next = st.v + a * dt;
      if (v_next <= 0.0) {
        // Comes to rest within the step rather than rolling backwards.
        if (a < 0.0) st.s += st.v * st.v / (-2.0 * a);
        st.v = 0.0;
      } else {
        st.s += st.v * dt + 0.5 * a * dt * dt;
        st.v = v_next;
      }
      st.s = std::min(st.s, plans[i].path.length());
    }
  }
  return motions;
}

namespace {

struct Box {
  Vec2 centre;
  Vec2 axis_u, axis_v;  // unit, along and across
  double half_l, half_w;
};

bool overlap(const Box& a, const Box& b) {
  for (const Vec2& axis : {a.axis_u, a.axis_v, b.axis_u, b.axis_v}) {
    auto radius = [&](const Box& x) {
      return x.half_l * std::abs(x.axis_u.dot(axis)) + x.half_w * std::abs(x.axis_v.dot(axis));
    };
    if (std::abs((b.centre - a.centre).dot(axis)) > radius(a) + radius(b)) return false;
  }
  return true;
}

}  // namespace

std::optional<std::pair<std::size_t, std::size_t>> find_collision(const std::vector<AgentPlan>& plans,
                                                                  const std::vector<AgentMotion>& motions) {
  constexpr double kMargin = 0.3;
  if (motions.empty()) return std::nullopt;
  const std::size_t steps = motions.front().present.size();
  for (std::size_t k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < plans.size(); ++i) {
      if (!motions[i].present[k] || is_pedestrian(plans[i])) continue;
      auto box_of = [&](std::size_t a) {
        const double h = motions[a].heading[k];
        return Box{motions[a].position[k], {std::cos(h), std::sin(h)}, {-std::sin(h), std::cos(h)},
                   0.5 * plans[a].length + kMargin, 0.5 * plans[a].width + kMargin};
      };
      const Box bi = box_of(i);
      for (std::size_t j = i + 1; j < plans.size(); ++j) {
        if (!motions[j].present[k] || is_pedestrian(plans[j])) continue;
        if ((motions[j].position[k] - bi.centre).norm() > 0.5 * (plans[i].length + plans[j].length) + 2.0) continue;
        if (overlap(bi, box_of(j))) return std::make_pair(i, j);
      }
    }
  }
  return std::nullopt;
}

std::vector<AgentMotion> simulate_without_collisions(std::vector<AgentPlan>& plans, std::size_t steps, double dt) {
  for (;;) {
    auto motions = simulate(plans, steps, dt);
    const auto hit = find_collision(plans, motions);
    if (!hit) return motions;
    const auto [i, j] = *hit;
    const std::size_t drop = plans[i].priority > plans[j].priority ? i : j;
    plans.erase(plans.begin() + static_cast<long>(drop));
  }
}

}  // namespace prime::synth
