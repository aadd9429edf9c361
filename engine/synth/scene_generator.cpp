#include "synth/scene_generator.h"

#include "params/param_binding.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace prime::synth {

namespace {
const std::vector<ParamBinding<SynthOptions>>& synth_bindings() {
  using S = SynthOptions;
  static const std::vector<ParamBinding<S>> bindings = {
      {"synth.position_sigma_m", &S::position_sigma_m, 0.0, 0.5, 0.005, "m",
       "standard deviation of the tracker's position jitter, per axis"},
      {"synth.position_correlation", &S::position_correlation, 0.0, 0.99, 0.01, "",
       "step-to-step correlation of the jitter (trackers smooth, so it is not white)"},
      {"synth.heading_sigma_rad", &S::heading_sigma_rad, 0.0, 0.5, 0.005, "rad", "heading noise (pedestrians 5x)"},
      {"synth.velocity_sigma_mps", &S::velocity_sigma_mps, 0.0, 2.0, 0.01, "m/s", "velocity noise, per axis"},
      {"synth.drop_rate", &S::drop_rate, 0.0, 0.5, 0.005, "",
       "chance that a detection of an unscored or fragment track is missing at a step"},
      {"synth.defects", &S::inject_defects, 0.0, 1.0, 1.0, "bool",
       "inject tracker defects (id switches, position oscillation), listed in scene_meta.json"},
      {"synth.background_vehicles", &S::background_vehicles, 0.0, 20.0, 1.0, "count",
       "typical number of vehicles besides the focal one"},
      {"synth.pedestrians", &S::pedestrians, 0.0, 10.0, 1.0, "count", "most pedestrians per scene"},
  };
  return bindings;
}
}  // namespace

std::vector<ParamSpec> SynthOptions::param_specs() { return specs_of(synth_bindings()); }
SynthOptions SynthOptions::from(const ParamSet& params) { return settings_from(params, synth_bindings()); }

const std::vector<Maneuver>& focal_maneuvers(RoadType road) {
  using M = Maneuver;
  static const std::vector<M> straight{M::KeepLane, M::ChangeLaneLeft, M::ChangeLaneRight, M::BrakeToStop,
                                       M::AccelerateFromRest};
  static const std::vector<M> curved{M::ChangeLaneLeft, M::KeepLane, M::ChangeLaneRight};
  static const std::vector<M> t_junction{M::TurnLeft, M::TurnRight, M::KeepLane, M::BrakeToStop,
                                         M::AccelerateFromRest};
  static const std::vector<M> four_way{M::TurnRight, M::TurnLeft, M::AccelerateFromRest, M::KeepLane,
                                       M::BrakeToStop};
  static const std::vector<M> u_turn{M::UTurn, M::KeepLane, M::UTurn, M::ChangeLaneRight};
  switch (road) {
    case RoadType::Straight: return straight;
    case RoadType::Curved: return curved;
    case RoadType::TJunction: return t_junction;
    case RoadType::FourWay: return four_way;
    case RoadType::UTurn: return u_turn;
  }
  return straight;
}

RoadType road_for_index(std::uint64_t index) {
  const auto& types = all_road_types();
  return types[index % types.size()];
}

Maneuver focal_maneuver_for_index(std::uint64_t index) {
  const auto& list = focal_maneuvers(road_for_index(index));
  return list[(index / all_road_types().size()) % list.size()];
}

namespace {

std::string uuid_from(std::uint64_t hi, std::uint64_t lo) {
  hi = (hi & 0xffffffffffff0fffULL) | 0x0000000000004000ULL;  // version 4
  lo = (lo & 0x3fffffffffffffffULL) | 0x8000000000000000ULL;  // RFC 4122 variant
  char text[37];
  std::snprintf(text, sizeof text, "%08llx-%04llx-%04llx-%04llx-%012llx",
                static_cast<unsigned long long>(hi >> 32), static_cast<unsigned long long>((hi >> 16) & 0xffff),
                static_cast<unsigned long long>(hi & 0xffff), static_cast<unsigned long long>(lo >> 48),
                static_cast<unsigned long long>(lo & 0xffffffffffffULL));
  return text;
}

constexpr std::uint64_t kSaltLayout = 11, kSaltIds = 12, kSaltTraffic = 100, kSaltNoise = 200;

bool is_junction(RoadType t) { return t == RoadType::TJunction || t == RoadType::FourWay; }

// Steps are 0..kSceneSteps-1; a hold that never ends.
constexpr std::size_t kForever = kSceneSteps + 1;

// An active stop line: traffic on these lanes is held during [from, until).
struct ActiveStop {
  std::size_t group = 0;
  std::size_t from = 0;
  std::size_t until = 0;
};

// Arc lengths along the focal's path that decide whether its maneuver came out as planned.
struct FocalEvent {
  double begin_s = 0.0;  // maneuver starts (junction entry, lane change start)
  double end_s = 0.0;    // maneuver done (junction exit, lane change end)
};

class TrafficPlanner {
 public:
  TrafficPlanner(const RoadNetwork& net, Rng& rng, const SynthOptions& options)
      : net_(net), rng_(rng), options_(options) {}

  std::vector<AgentPlan> plans;
  FocalEvent focal_event;

  bool plan_focal(Maneuver m) {
    std::optional<AgentPlan> focal;
    switch (m) {
      case Maneuver::KeepLane:
        focal = is_junction(net_.type) ? plan_through(Turn::Straight) : plan_keep_lane();
        break;
      case Maneuver::TurnLeft: focal = plan_through(Turn::Left); break;
      case Maneuver::TurnRight: focal = plan_through(Turn::Right); break;
      case Maneuver::UTurn: focal = plan_through(Turn::UTurn); break;
      case Maneuver::ChangeLaneLeft: focal = plan_lane_change(true); break;
      case Maneuver::ChangeLaneRight: focal = plan_lane_change(false); break;
      case Maneuver::BrakeToStop:
      case Maneuver::AccelerateFromRest: focal = plan_stop(m); break;
      default: break;
    }
    if (!focal) return false;
    focal->maneuver = m;
    focal->priority = 0;
    plans.insert(plans.begin(), std::move(*focal));
    return true;
  }

  void add_background_vehicles() {
    const int typical = static_cast<int>(options_.background_vehicles);
    const int count = typical <= 0 ? 0 : rng_.integer(std::max(1, typical - 1), typical + 2);
    for (int n = 0; n < count; ++n) {
      for (int attempt = 0; attempt < 15; ++attempt) {
        if (auto plan = plan_background()) {
          plans.push_back(std::move(*plan));
          break;
        }
      }
    }
  }

  void add_pedestrians() {
    if (net_.sidewalks.empty() || options_.pedestrians == 0) return;
    const int count = rng_.integer(0, static_cast<int>(options_.pedestrians));
    for (int n = 0; n < count; ++n) {
      Polyline walk = rng_.pick(net_.sidewalks);
      if (rng_.chance(0.5)) std::reverse(walk.begin(), walk.end());
      AgentPlan p;
      p.type = AgentType::Pedestrian;
      p.category = "pedestrian";
      p.car_following = false;
      p.path = polyline_path(walk);
      p.length = p.width = 0.6;
      p.max_accel = p.comfortable_decel = 1.5;
      const bool standing = rng_.chance(0.15);
      p.maneuver = standing ? Maneuver::Stand : Maneuver::Walk;
      p.desired_speed = standing ? 0.0 : rng_.uniform(1.0, 1.6);
      p.start_speed = p.desired_speed;
      p.start_s = rng_.uniform(0.0, std::max(0.0, p.path.length() - p.desired_speed * 11.0 - 1.0));
      if (!standing && rng_.chance(0.3)) {
        const auto from = static_cast<std::size_t>(rng_.integer(10, 80));
        p.pauses.push_back({from, from + static_cast<std::size_t>(rng_.integer(15, 40))});
      }
      plans.push_back(std::move(p));
    }
  }

  void add_cyclist() {
    if (!rng_.chance(0.5)) return;
    // Outermost lanes only: the cyclist keeps to the kerb, straight on.
    std::vector<LaneId> sources;
    for (LaneId id : source_lanes())
      if (!net_.find(id)->segment.right_neighbour) sources.push_back(id);
    if (sources.empty()) return;
    const LaneId start = rng_.pick(sources);
    AgentPlan p;
    p.type = AgentType::Cyclist;
    p.category = "cyclist";
    p.maneuver = Maneuver::Cycle;
    p.route = extend({start}, [&](const std::vector<LaneId>& next) { return prefer(next, Turn::Straight); });
    p.path = build_route_path(net_, p.route, std::nullopt);
    shift_path(p.path, -(0.5 * net_.find(start)->width - 0.7));
    p.length = 1.8;
    p.width = 0.7;
    p.desired_speed = rng_.uniform(3.5, 6.0);
    p.max_accel = 0.8;
    p.comfortable_decel = 1.5;
    p.headway_s = 1.0;
    p.min_gap = 1.5;
    p.start_s = rng_.uniform(0.0, std::max(0.0, p.path.length() - 70.0));
    p.start_speed = p.desired_speed * rng_.uniform(0.8, 1.0);
    if (!spaced_from_others(p)) return;
    add_holds(p);
    plans.push_back(std::move(p));
  }

  // Stop lines in force, so every vehicle whose route crosses one is held too.
  std::vector<ActiveStop> active_stops;

 private:
  std::vector<LaneId> source_lanes() const {
    std::vector<LaneId> out;
    for (const auto& lane : net_.lanes)
      if (lane.segment.predecessors.empty() && !lane.segment.is_intersection) out.push_back(lane.segment.id);
    return out;
  }

  template <class Choose>
  std::vector<LaneId> extend(std::vector<LaneId> route, Choose choose) const {
    for (;;) {
      const auto& next = net_.find(route.back())->segment.successors;
      if (next.empty() || route.size() > 40) return route;
      route.push_back(choose(next));
    }
  }

  // Walks predecessors back to where the lane chain enters the map.
  std::vector<LaneId> chain_back(LaneId lane) const {
    std::vector<LaneId> back{lane};
    for (;;) {
      const auto& prev = net_.find(back.back())->segment.predecessors;
      if (prev.empty() || back.size() > 40) break;
      back.push_back(prev.front());
    }
    std::reverse(back.begin(), back.end());
    return back;
  }

  LaneId prefer(const std::vector<LaneId>& next, Turn turn) const {
    for (LaneId id : next)
      if (net_.find(id)->turn == turn) return id;
    for (LaneId id : next)
      if (net_.find(id)->turn == Turn::None || net_.find(id)->turn == Turn::Straight) return id;
    return next.front();
  }

  LaneId random_choice(const std::vector<LaneId>& next) {
    if (next.size() == 1) return next.front();
    std::vector<double> weights;
    for (LaneId id : next) {
      switch (net_.find(id)->turn) {
        case Turn::Straight:
        case Turn::None: weights.push_back(0.5); break;
        case Turn::UTurn: weights.push_back(0.3); break;
        default: weights.push_back(0.25); break;
      }
    }
    double u = rng_.uniform01() * std::accumulate(weights.begin(), weights.end(), 0.0);
    for (std::size_t i = 0; i < next.size(); ++i) {
      if (u < weights[i]) return next[i];
      u -= weights[i];
    }
    return next.back();
  }

  AgentPlan vehicle(std::vector<LaneId> route, std::optional<LaneChange> change, bool may_be_bus) {
    AgentPlan p;
    p.route = std::move(route);
    p.lane_change = change;
    p.path = build_route_path(net_, p.route, change);
    if (may_be_bus && rng_.chance(0.1)) {
      p.type = AgentType::Bus;
      p.category = "bus";
      p.length = rng_.uniform(11.5, 12.5);
      p.width = 2.5;
      p.max_accel = rng_.uniform(0.8, 1.2);
      p.comfortable_decel = rng_.uniform(1.5, 2.0);
      p.headway_s = rng_.uniform(1.5, 2.0);
      p.min_gap = rng_.uniform(2.5, 3.0);
      p.max_lateral_accel = 1.8;
    } else {
      p.length = rng_.uniform(4.3, 5.0);
      p.width = rng_.uniform(1.8, 2.0);
      p.max_accel = rng_.uniform(1.2, 2.0);
      p.comfortable_decel = rng_.uniform(1.8, 2.6);
      p.headway_s = rng_.uniform(1.0, 1.8);
      p.min_gap = rng_.uniform(1.8, 2.8);
      p.max_lateral_accel = rng_.uniform(2.0, 2.8);
    }
    p.maneuver = maneuver_of_route(p);
    return p;
  }

  Maneuver maneuver_of_route(const AgentPlan& p) const {
    if (p.lane_change) {
      const bool left = p.lane_change->to_offset > p.lane_change->from_offset;
      return left ? Maneuver::ChangeLaneLeft : Maneuver::ChangeLaneRight;
    }
    for (LaneId id : p.route) {
      switch (net_.find(id)->turn) {
        case Turn::Left: return Maneuver::TurnLeft;
        case Turn::Right: return Maneuver::TurnRight;
        case Turn::UTurn: return Maneuver::UTurn;
        default: break;
      }
    }
    return Maneuver::KeepLane;
  }

  // Starts `p` cruising at `speed`, no faster than its path allows where it starts.
  void set_start(AgentPlan& p, double s, double speed) {
    p.start_s = std::clamp(s, 0.0, p.path.length());
    const auto limit = speed_profile(p.path, p.desired_speed, p.max_lateral_accel, p.comfortable_decel);
    p.start_speed = std::min(speed, limit[std::min(limit.size() - 1, static_cast<std::size_t>(p.start_s))]);
  }

  void add_holds(AgentPlan& p) const {
    for (const ActiveStop& stop : active_stops) {
      const auto& group = net_.stop_lines[stop.group];
      for (std::size_t k = 0; k < p.route.size(); ++k) {
        if (std::find(group.begin(), group.end(), p.route[k]) == group.end()) continue;
        const double line = p.path.lane_end[k] + 1.0;
        if (line > p.start_s) p.holds.push_back({line, stop.from, stop.until});
      }
    }
  }

  bool spaced_from_others(const AgentPlan& p) const {
    if (p.entry_step > 0) {
      for (const auto& q : plans)
        if (q.entry_step > 0 && !q.route.empty() && q.route.front() == p.route.front() &&
            std::abs(static_cast<double>(q.entry_step) - static_cast<double>(p.entry_step)) < 30.0)
          return false;
      return true;
    }
    const Vec2 at = point_at(p.path.points, p.path.arc, p.start_s);
    for (const auto& q : plans) {
      if (q.entry_step > 0 || q.type == AgentType::Pedestrian) continue;
      const Vec2 other = point_at(q.path.points, q.path.arc, q.start_s);
      const double needed = 0.5 * (p.length + q.length) + 6.0 + 0.8 * std::max(p.start_speed, q.start_speed);
      if ((at - other).norm() < needed) return false;
    }
    return true;
  }

  std::optional<AgentPlan> plan_keep_lane() {
    auto sources = source_lanes();
    const LaneId start = rng_.pick(sources);
    AgentPlan p = vehicle(extend({start}, [&](const auto& next) { return prefer(next, Turn::None); }), std::nullopt, false);
    p.desired_speed = rng_.uniform(10.0, 15.0);
    const double room = p.path.length() - p.desired_speed * 11.0 - 15.0;
    if (room < 0.0) return std::nullopt;
    set_start(p, rng_.uniform(0.0, std::min(room, 40.0)), p.desired_speed * rng_.uniform(0.9, 1.0));
    focal_event = {p.start_s, p.start_s};
    add_holds(p);
    return p;
  }

  // Through a junction connector (or the U-turn opening) with the given turn, entering it
  // 4-6 s into the scene so the history shows the approach and the future the maneuver.
  std::optional<AgentPlan> plan_through(Turn turn) {
    auto sources = source_lanes();
    for (std::size_t tries = 0; tries < sources.size() * 2; ++tries) {
      const LaneId start = rng_.pick(sources);
      auto route = extend({start}, [&](const auto& next) { return prefer(next, turn); });
      std::size_t c = 0;
      while (c < route.size() && net_.find(route[c])->turn != turn) ++c;
      if (c == route.size() || c == 0) continue;
      AgentPlan p = vehicle(route, std::nullopt, false);
      p.desired_speed = turn == Turn::UTurn ? rng_.uniform(8.0, 12.0) : rng_.uniform(9.0, 14.0);
      const double entry = p.path.lane_end[c - 1];
      const double lead = 0.85 * p.desired_speed * rng_.uniform(4.0, 6.0);
      set_start(p, entry - lead, p.desired_speed * rng_.uniform(0.85, 1.0));
      focal_event = {entry, p.path.lane_end[c]};
      add_holds(p);
      return p;
    }
    return std::nullopt;
  }

  // A lane change along lane chain `start`..., starting `t_change` s after `start_s`.
  std::optional<AgentPlan> lane_change_plan(LaneId start, bool left, double start_s, double speed,
                                            double t_change, bool may_be_bus) {
    const auto chain = extend({start}, [&](const auto& next) { return prefer(next, Turn::None); });
    for (LaneId id : chain)
      if (net_.find(id)->curve != net_.find(start)->curve) return std::nullopt;
    const RoutePath straight = build_route_path(net_, chain, std::nullopt);
    const double change_at = start_s + speed * t_change;
    const double length = std::clamp(speed * rng_.uniform(3.5, 5.0), 30.0, 70.0);
    if (change_at + length + 10.0 > straight.length()) return std::nullopt;
    const std::size_t i = static_cast<std::size_t>(
        std::lower_bound(straight.arc.begin(), straight.arc.end(), change_at) - straight.arc.begin());
    const double s_begin = straight.station[std::min(i, straight.station.size() - 1)];
    const double s_mid = s_begin + 0.5 * length;
    std::vector<LaneId> route;
    double to_offset = 0.0;
    for (LaneId id : chain) {
      const SynthLane* lane = net_.find(id);
      if (lane->s_end <= s_mid) {
        route.push_back(id);
        continue;
      }
      const auto& neighbour = left ? lane->segment.left_neighbour : lane->segment.right_neighbour;
      if (!neighbour || neighbour->direction != DrivingDirection::Same) return std::nullopt;
      route.push_back(neighbour->id);
      to_offset = net_.find(neighbour->id)->offset;
    }
    const SynthLane* first = net_.find(start);
    const LaneChange change{first->curve, s_begin, length, first->offset, to_offset};
    AgentPlan p = vehicle(route, change, may_be_bus);
    p.desired_speed = speed;
    set_start(p, start_s, speed * rng_.uniform(0.9, 1.0));
    // Stations grow along a path on one curve, so the first station past each end marks it.
    lane_change_begin_ = lane_change_end_ = p.path.length();
    bool begun = false;
    for (std::size_t k = 0; k < p.path.points.size(); ++k) {
      if (!begun && p.path.station[k] >= s_begin) {
        lane_change_begin_ = p.path.arc[k];
        begun = true;
      }
      if (p.path.station[k] >= s_begin + length) {
        lane_change_end_ = p.path.arc[k];
        break;
      }
    }
    add_holds(p);
    return p;
  }

  std::optional<AgentPlan> plan_lane_change(bool left) {
    std::vector<LaneId> candidates;
    for (LaneId id : source_lanes()) {
      const auto& n = left ? net_.find(id)->segment.left_neighbour : net_.find(id)->segment.right_neighbour;
      if (n && n->direction == DrivingDirection::Same) candidates.push_back(id);
    }
    if (candidates.empty()) return std::nullopt;
    for (int tries = 0; tries < 6; ++tries) {
      const double speed = rng_.uniform(10.0, 15.0);
      auto p = lane_change_plan(rng_.pick(candidates), left, rng_.uniform(5.0, 25.0), speed, rng_.uniform(4.2, 5.5), false);
      if (p) {
        focal_event = {lane_change_begin_, lane_change_end_};
        return p;
      }
    }
    return std::nullopt;
  }

  // Up to a stop line: braking to a stop at a red light, or waiting at one that turns green.
  std::optional<AgentPlan> plan_stop(Maneuver m) {
    if (net_.stop_lines.empty()) return std::nullopt;
    const auto group = static_cast<std::size_t>(rng_.below(net_.stop_lines.size()));
    const LaneId stop_lane = rng_.pick(net_.stop_lines[group]);
    auto route = chain_back(stop_lane);
    const std::size_t k_stop = route.size() - 1;
    route = extend(route, [&](const auto& next) { return random_choice(next); });
    AgentPlan p = vehicle(route, std::nullopt, false);
    const std::size_t release = m == Maneuver::AccelerateFromRest ? static_cast<std::size_t>(rng_.integer(40, 56)) : kForever;
    active_stops.push_back({group, 0, release});
    // The crosswalk of the straight road stops both directions at once.
    if (net_.type == RoadType::Straight)
      for (std::size_t g = 0; g < net_.stop_lines.size(); ++g)
        if (g != group) active_stops.push_back({g, 0, release});
    const double line = p.path.lane_end[k_stop] + 1.0;
    p.desired_speed = rng_.uniform(9.0, 13.0);
    if (m == Maneuver::BrakeToStop) {
      const double distance = p.desired_speed * rng_.uniform(2.5, 4.0) +
                              p.desired_speed * p.desired_speed / (2.0 * p.comfortable_decel) + p.min_gap + 0.5 * p.length;
      set_start(p, line - distance, p.desired_speed * rng_.uniform(0.9, 1.0));
    } else {
      p.start_s = std::max(0.0, line - p.min_gap - 0.5 * p.length);
      p.start_speed = 0.0;
      // A short queue waiting behind.
      const int queue = rng_.integer(0, 2);
      double s = p.start_s;
      for (int q = 0; q < queue; ++q) {
        AgentPlan b = vehicle(route, std::nullopt, true);
        b.desired_speed = rng_.uniform(9.0, 13.0);
        s -= 0.5 * (p.length + b.length) + b.min_gap + rng_.uniform(0.2, 1.0);
        if (s < 0.0) break;
        b.start_s = s;
        b.start_speed = 0.0;
        add_holds(b);
        queued_.push_back(std::move(b));
      }
    }
    focal_event = {line, line};
    add_holds(p);
    return p;
  }

  std::optional<AgentPlan> plan_background() {
    if (!queued_.empty()) {
      AgentPlan b = std::move(queued_.front());
      queued_.erase(queued_.begin());
      return b;
    }
    const LaneId start = rng_.pick(source_lanes());
    const double speed = rng_.uniform(8.0, 15.0);
    std::optional<AgentPlan> p;
    const bool straight_road = !is_junction(net_.type);
    if (straight_road && rng_.chance(0.2)) {
      const bool left = rng_.chance(0.5);
      p = lane_change_plan(start, left, rng_.uniform(0.0, 40.0), speed, rng_.uniform(1.0, 7.0), true);
    }
    if (!p) {
      p = vehicle(extend({start}, [&](const auto& next) { return random_choice(next); }), std::nullopt, true);
      p->desired_speed = speed;
      if (rng_.chance(0.25)) {
        p->entry_step = static_cast<std::size_t>(rng_.integer(5, 80));
        set_start(*p, 0.0, speed * rng_.uniform(0.8, 1.0));
      } else {
        set_start(*p, rng_.uniform(0.0, std::max(0.0, p->path.length() - 30.0)), speed * rng_.uniform(0.8, 1.0));
      }
    }
    if (p->type == AgentType::Bus) p->desired_speed = std::min(p->desired_speed, 11.0);
    if (!spaced_from_others(*p)) return std::nullopt;
    add_holds(*p);
    return p;
  }

  const RoadNetwork& net_;
  Rng& rng_;
  const SynthOptions& options_;
  std::vector<AgentPlan> queued_;
  double lane_change_begin_ = 0.0;
  double lane_change_end_ = 0.0;
};

bool focal_came_out_as_planned(Maneuver m, const FocalEvent& event, const AgentMotion& motion) {
  const std::size_t last = kSceneSteps - 1, now = kObservedSteps - 1;
  if (std::count(motion.present.begin(), motion.present.end(), 1) != static_cast<long>(kSceneSteps)) return false;
  const auto& s = motion.path_s;
  const auto& v = motion.speed;
  switch (m) {
    case Maneuver::KeepLane: return s[last] - s[0] > 30.0 && (event.end_s <= event.begin_s || s[last] >= event.end_s);
    case Maneuver::TurnLeft:
    case Maneuver::TurnRight:
    case Maneuver::UTurn:
    case Maneuver::ChangeLaneLeft:
    case Maneuver::ChangeLaneRight: return s[20] < event.begin_s && s[now] < event.end_s && s[last] >= event.end_s;
    case Maneuver::BrakeToStop: return v[0] >= 5.0 && v[now] >= 2.0 && v[last] < 0.2;
    case Maneuver::AccelerateFromRest: return v[0] < 0.05 && v[40] < 0.05 && v[last] >= 3.0;
    default: return true;
  }
}

// What the motion shows, for agents whose plan did not fix it (background traffic stopped
// by a red light brakes to a stop; one waiting at it accelerates from rest).
Maneuver observed_maneuver(const AgentPlan& plan, const AgentMotion& motion) {
  if (plan.type == AgentType::Pedestrian || plan.type == AgentType::Cyclist) return plan.maneuver;
  std::optional<std::size_t> first, last;
  for (std::size_t k = 0; k < motion.present.size(); ++k)
    if (motion.present[k]) {
      if (!first) first = k;
      last = k;
    }
  if (!first) return plan.maneuver;
  const double v0 = motion.speed[*first], v1 = motion.speed[*last];
  if (v0 < 0.3 && v1 > 2.0) return Maneuver::AccelerateFromRest;
  if (v0 > 3.0 && v1 < 0.3) return Maneuver::BrakeToStop;
  return plan.maneuver;
}

// Rounds to `per_unit` steps per unit (10000: 0.1 mm). Dividing the integer count by the
// power of ten gives the double nearest the decimal, so it prints with the short digits.
double quantize(double x, double per_unit) { return std::round(x * per_unit) / per_unit + 0.0; }

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string compact_json(const std::map<std::string, std::string>& m) {
  std::string out = "{";
  for (const auto& [k, v] : m) out += (out.size() > 1 ? "," : "") + ("\"" + json_escape(k) + "\":\"" + json_escape(v) + "\"");
  return out + "}";
}

// Keys in sorted order and shortest number text, as nlohmann::json::dump() writes them:
// the dataset loader flattens scene_meta.json that way, so a loaded synthetic scene has
// the same metadata strings as the generated one.
std::string compact_json(const std::vector<Defect>& defects) {
  auto list = [](const auto& items, auto text) {
    std::string out = "[";
    for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "," : "") + text(items[i]);
    return out + "]";
  };
  std::string out = "[";
  for (const Defect& d : defects) {
    if (out.size() > 1) out += ",";
    out += "{";
    if (d.type == "position_oscillation") {
      char buf[32];
      const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, d.amplitude_m);
      out += "\"amplitude_m\":" + std::string(buf, ec == std::errc() ? end : buf) + ",";
    }
    out += "\"last_step\":" + std::to_string(d.last_step) + ",\"step\":" + std::to_string(d.step) + ",";
    if (d.type == "dropped_detections")
      out += "\"steps\":" + list(d.steps, [](std::size_t k) { return std::to_string(k); }) + ",";
    out += "\"tracks\":" + list(d.tracks, [](const std::string& id) { return "\"" + json_escape(id) + "\""; });
    out += ",\"type\":\"" + d.type + "\"}";
  }
  return out + "]";
}

// One reported track per truth track: role, tracker noise, then the precision written.
Track report(const TruthTrack& truth, const AgentPlan& plan, TrackRole role, const SynthOptions& o, Rng& noise) {
  Track t;
  t.id = truth.id;
  t.type = plan.type;
  t.category = plan.category;
  t.role = role;
  t.has_heading = t.has_velocity = true;
  const std::size_t n = truth.present.size();
  t.position.assign(n, Vec2::Zero());
  t.heading.assign(n, 0.0);
  t.velocity.assign(n, Vec2::Zero());
  t.valid = truth.present;
  const double rho = std::clamp(o.position_correlation, 0.0, 0.99);
  const double innovation = std::sqrt(1.0 - rho * rho);
  const double heading_sigma = o.heading_sigma_rad * (plan.type == AgentType::Pedestrian ? 5.0 : 1.0);
  Vec2 e(noise.normal(0.0, o.position_sigma_m), noise.normal(0.0, o.position_sigma_m));
  Vec2 ev(noise.normal(0.0, o.velocity_sigma_mps), noise.normal(0.0, o.velocity_sigma_mps));
  for (std::size_t k = 0; k < n; ++k) {
    e = rho * e + innovation * Vec2(noise.normal(0.0, o.position_sigma_m), noise.normal(0.0, o.position_sigma_m));
    ev = rho * ev + innovation * Vec2(noise.normal(0.0, o.velocity_sigma_mps), noise.normal(0.0, o.velocity_sigma_mps));
    const double dh = noise.normal(0.0, heading_sigma);
    if (!truth.present[k]) continue;
    const double h = truth.heading[k];
    t.position[k] = truth.position[k] + e;
    t.heading[k] = wrap_angle(h + dh);
    t.velocity[k] = truth.speed[k] * Vec2(std::cos(h), std::sin(h)) + ev;
  }
  return t;
}

void quantize_track(Track& t) {
  for (std::size_t k = 0; k < t.valid.size(); ++k) {
    if (!t.valid[k]) {
      t.position[k] = Vec2::Zero();
      t.heading[k] = 0.0;
      t.velocity[k] = Vec2::Zero();
      continue;
    }
    t.position[k] = Vec2(quantize(t.position[k].x(), 1e4), quantize(t.position[k].y(), 1e4));
    t.heading[k] = quantize(t.heading[k], 1e5);
    t.velocity[k] = Vec2(quantize(t.velocity[k].x(), 1e4), quantize(t.velocity[k].y(), 1e4));
  }
}

bool fully_present(const std::vector<std::uint8_t>& present) {
  return std::all_of(present.begin(), present.end(), [](std::uint8_t p) { return p != 0; });
}

double displacement(const TruthTrack& t) {
  std::optional<Vec2> first;
  double d = 0.0;
  for (std::size_t k = 0; k < t.present.size(); ++k) {
    if (!t.present[k]) continue;
    if (!first) first = t.position[k];
    d = std::max(d, (t.position[k] - *first).norm());
  }
  return d;
}

}  // namespace

std::string scenario_id_for(std::uint64_t seed, std::uint64_t index) {
  return uuid_from(scene_stream_seed(seed, index, 1), scene_stream_seed(seed, index, 2));
}

SynthScene generate_scene(std::uint64_t seed, std::uint64_t index, const SynthOptions& options) {
  SynthScene out;
  out.seed = seed;
  out.index = index;
  out.options = options;
  out.scenario_id = scenario_id_for(seed, index);
  out.road = road_for_index(index);
  out.focal_maneuver = focal_maneuver_for_index(index);
  {
    Rng layout(scene_stream_seed(seed, index, kSaltLayout));
    out.network = build_road(out.road, layout);
  }

  // Traffic draws until the focal maneuver happens as planned (not blocked, inside the
  // scene); each attempt has its own stream, so the result is still a function of the seed.
  constexpr int kAttempts = 24;
  std::vector<AgentPlan> plans;
  std::vector<AgentMotion> motions;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    Rng rng(scene_stream_seed(seed, index, kSaltTraffic + static_cast<std::uint64_t>(attempt)));
    TrafficPlanner planner(out.network, rng, options);
    if (!planner.plan_focal(out.focal_maneuver)) continue;
    planner.add_background_vehicles();
    planner.add_cyclist();
    planner.add_pedestrians();
    plans = std::move(planner.plans);
    motions = simulate_without_collisions(plans, kSceneSteps, kSceneDt);
    out.attempts = attempt + 1;
    out.focal_as_planned = focal_came_out_as_planned(out.focal_maneuver, planner.focal_event, motions.front());
    if (out.focal_as_planned) break;
  }
  if (plans.empty()) throw std::runtime_error("synth: no focal plan for scene " + std::to_string(index));

  // Ids: tracker-style numbers, increasing in the order the tracker would have met them.
  Rng ids(scene_stream_seed(seed, index, kSaltIds));
  std::vector<std::size_t> order(plans.size());
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[ids.below(i)]);
  std::vector<std::string> id_of(plans.size());
  std::int64_t next_id = 10'000 + static_cast<std::int64_t>(ids.below(890'000));
  for (std::size_t i : order) {
    next_id += 1 + static_cast<std::int64_t>(ids.below(40));
    id_of[i] = std::to_string(next_id);
  }

  std::vector<TruthTrack> truth(plans.size());
  for (std::size_t i = 0; i < plans.size(); ++i) {
    truth[i] = {id_of[i], plans[i].type, i == 0 ? plans[i].maneuver : observed_maneuver(plans[i], motions[i]),
                plans[i].route, motions[i].position, motions[i].heading, motions[i].speed, motions[i].present};
  }

  // The ego vehicle, as in AV2 ("AV", always unscored), then one or two scored agents.
  std::vector<TrackRole> role(plans.size(), TrackRole::Unscored);
  role[0] = TrackRole::Focal;
  for (std::size_t i = 1; i < plans.size(); ++i) {
    if (plans[i].type == AgentType::Vehicle && fully_present(truth[i].present) && displacement(truth[i]) > 5.0) {
      truth[i].id = "AV";
      break;
    }
  }
  std::vector<std::size_t> scorable;
  for (std::size_t i = 1; i < plans.size(); ++i)
    if (is_vehicle(plans[i].type) && truth[i].id != "AV" && fully_present(truth[i].present) && displacement(truth[i]) > 5.0)
      scorable.push_back(i);
  const int scored = std::min<int>(static_cast<int>(scorable.size()), ids.integer(1, 2));
  for (int n = 0; n < scored; ++n) {
    const std::size_t pick = static_cast<std::size_t>(ids.below(scorable.size()));
    role[scorable[pick]] = TrackRole::Scored;
    scorable.erase(scorable.begin() + static_cast<long>(pick));
  }
  for (std::size_t i = 1; i < plans.size(); ++i)
    if (role[i] == TrackRole::Unscored && !fully_present(truth[i].present)) role[i] = TrackRole::Fragment;

  // Tracker output.
  Rng noise(scene_stream_seed(seed, index, kSaltNoise));
  std::vector<Track> tracks;
  std::vector<std::size_t> plan_of;  // per reported track
  for (std::size_t i = 0; i < plans.size(); ++i) {
    tracks.push_back(report(truth[i], plans[i], role[i], options, noise));
    plan_of.push_back(i);
  }
  auto eligible_for_defects = [&](std::size_t t) {
    return tracks[t].role != TrackRole::Focal && tracks[t].role != TrackRole::Scored && tracks[t].id != "AV";
  };
  if (options.inject_defects) {
    const bool id_switch = index % 4 == 1 || noise.chance(0.15);
    const bool oscillation = index % 4 == 3 || noise.chance(0.15);
    if (id_switch) {
      std::vector<std::size_t> candidates;
      for (std::size_t t = 0; t < tracks.size(); ++t)
        if (eligible_for_defects(t) && is_vehicle(tracks[t].type) && fully_present(tracks[t].valid)) candidates.push_back(t);
      if (!candidates.empty()) {
        const std::size_t t = candidates[noise.below(candidates.size())];
        const auto step = static_cast<std::size_t>(noise.integer(30, 80));
        Track second = tracks[t];
        TruthTrack second_truth = truth[plan_of[t]];
        next_id += 1 + static_cast<std::int64_t>(noise.below(30));
        second.id = second_truth.id = std::to_string(next_id);
        for (std::size_t k = 0; k < kSceneSteps; ++k) {
          if (k < step) second.valid[k] = second_truth.present[k] = 0;
          else tracks[t].valid[k] = 0;
        }
        tracks[t].role = second.role = TrackRole::Fragment;
        out.defects.push_back({"id_switch", {tracks[t].id, second.id}, step, step, 0.0, {}});
        truth.push_back(second_truth);
        TruthTrack& first_truth = truth[plan_of[t]];
        for (std::size_t k = step; k < kSceneSteps; ++k) first_truth.present[k] = 0;
        tracks.push_back(std::move(second));
        plan_of.push_back(truth.size() - 1);
      }
    }
    if (oscillation) {
      std::vector<std::size_t> candidates;
      for (std::size_t t = 0; t < tracks.size(); ++t)
        if (eligible_for_defects(t) && tracks[t].valid_count() >= 30) candidates.push_back(t);
      if (!candidates.empty()) {
        Track& t = tracks[candidates[noise.below(candidates.size())]];
        // The box jumps between two fits on either side, step after step.
        const std::size_t first = *t.first_valid(), last_valid = *t.last_valid();
        const std::size_t span = static_cast<std::size_t>(noise.integer(10, 20));
        const std::size_t room = last_valid - first > span ? last_valid - first - span : 1;
        const std::size_t begin = first + static_cast<std::size_t>(noise.below(room));
        const std::size_t end = std::min(last_valid, begin + span);
        const double amplitude = std::round(noise.uniform(0.15, 0.4) * 1000.0) / 1000.0;
        for (std::size_t k = begin; k <= end; ++k) {
          if (!t.valid[k]) continue;
          const double h = t.heading[k];
          t.position[k] += ((k % 2) ? amplitude : -amplitude) * Vec2(-std::sin(h), std::cos(h));
        }
        out.defects.push_back({"position_oscillation", {t.id}, begin, end, amplitude, {}});
      }
    }
  }
  // Dropped detections, never on the focal or scored tracks (AV2 keeps those complete).
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (!eligible_for_defects(t) || options.drop_rate <= 0.0) continue;
    Track& track = tracks[t];
    std::vector<std::size_t> dropped;
    const bool burst = noise.chance(0.15);
    const auto burst_at = static_cast<std::size_t>(noise.integer(5, static_cast<int>(kSceneSteps) - 10));
    const auto burst_len = static_cast<std::size_t>(noise.integer(3, 6));
    for (std::size_t k = 0; k < kSceneSteps; ++k) {
      const bool drop = noise.chance(options.drop_rate) || (burst && k >= burst_at && k < burst_at + burst_len);
      if (drop && track.valid[k] && track.valid_count() > 10) {
        track.valid[k] = 0;
        dropped.push_back(k);
      }
    }
    if (!dropped.empty()) out.defects.push_back({"dropped_detections", {track.id}, dropped.front(), dropped.back(), 0.0, dropped});
  }

  out.scene.id = out.scenario_id;
  out.scene.source = {SourceFormat::Av2Forecasting, ""};
  out.scene.map = out.network.lane_map();
  out.scene.dt = kSceneDt;
  out.scene.num_steps = kSceneSteps;
  out.scene.observed_steps = kObservedSteps;
  Rng header(scene_stream_seed(seed, index, 3));
  // AV2 timestamps are GPS-epoch nanoseconds on a microsecond grid, around 3.16e17.
  out.start_timestamp_ns = 315'960'000'000'000'000LL + static_cast<std::int64_t>(header.below(100'000'000'000ULL)) * 1000;
  out.map_id = std::to_string(10'000 + header.below(90'000));
  out.slice_id = uuid_from(header.next(), header.next());
  for (std::size_t k = 0; k < kSceneSteps; ++k)
    out.scene.timestamps_ns.push_back(out.start_timestamp_ns + static_cast<std::int64_t>(k) * 100'000'000);

  std::vector<std::size_t> sorted(tracks.size());
  std::iota(sorted.begin(), sorted.end(), 0);
  std::sort(sorted.begin(), sorted.end(), [&](std::size_t a, std::size_t b) { return tracks[a].id < tracks[b].id; });
  for (std::size_t t : sorted) {
    quantize_track(tracks[t]);
    out.maneuvers[tracks[t].id] = to_string(truth[plan_of[t]].maneuver);
    out.scene.tracks.push_back(std::move(tracks[t]));
    out.truth.push_back(truth[plan_of[t]]);
  }
  out.scene.focal_track_id = truth[0].id;
  out.scene.metadata = {
      {"generator", "prime synth"},
      {"generator_version", std::to_string(kGeneratorVersion)},
      {"seed", std::to_string(seed)},
      {"index", std::to_string(index)},
      {"scenario_id", out.scenario_id},
      {"road", to_string(out.road)},
      {"focal_track_id", truth[0].id},
      {"focal_maneuver", to_string(out.focal_maneuver)},
      {"focal_as_planned", out.focal_as_planned ? "true" : "false"},
      {"maneuvers", compact_json(out.maneuvers)},
      {"defects", compact_json(out.defects)},
  };
  return out;
}

}  // namespace prime::synth
