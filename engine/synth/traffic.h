#pragma once
// Synthetic traffic: each agent drives (or walks) a fixed geometric path, and its speed
// along the path comes from the Intelligent Driver Model (Treiber et al. 2000) with the
// agents ahead on its path, virtual stop lines and a curvature speed limit as leaders.
#include "scene/scene.h"
#include "synth/road_network.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace prime::synth {

enum class Maneuver {
  KeepLane,
  ChangeLaneLeft,
  ChangeLaneRight,
  TurnLeft,
  TurnRight,
  BrakeToStop,
  AccelerateFromRest,
  UTurn,
  Walk,   // pedestrians
  Stand,  // pedestrians waiting
  Cycle,  // cyclists
};
const char* to_string(Maneuver m);  // "keep_lane", "change_lane_left", ... "u_turn", "walk"
// The eight driving maneuvers, in declaration order.
const std::vector<Maneuver>& driving_maneuvers();

// A lateral move from one lane centre to a parallel one along a shared reference curve;
// the offset follows a quintic with zero slope and curvature at both ends, so position,
// heading and curvature stay continuous.
struct LaneChange {
  std::size_t curve = 0;
  double s_begin = 0.0;  // on the curve
  double length = 50.0;
  double from_offset = 0.0;
  double to_offset = 0.0;
};

// A dense path (stations 5 cm apart) through a lane route.
struct RoutePath {
  Polyline points;
  std::vector<double> arc;       // cumulative arc length of points
  std::vector<double> station;   // arc length on the lane's reference curve, per point
  std::vector<std::size_t> lane; // index into the route, per point
  std::vector<double> lane_end;  // path arc length where each route lane ends
  double length() const { return arc.empty() ? 0.0 : arc.back(); }
  // Path arc length of the first point on `curve` at or past station `s`, searching the
  // points of route lane `route_index`; nullopt if the lane does not reach s.
  std::optional<double> arc_at_station(std::size_t route_index, double s) const;
};

// Lanes of `route` must follow one another (successor links), except where `change` moves
// between two parallel lanes of the same curve.
RoutePath build_route_path(const RoadNetwork& net, const std::vector<LaneId>& route,
                           const std::optional<LaneChange>& change);
// Shifts a path sideways (left-positive), e.g. a cyclist keeping to the kerb.
void shift_path(RoutePath& path, double offset);
// A pedestrian path along a polyline.
RoutePath polyline_path(const Polyline& line);

// A virtual standing obstacle at path arc length `s` while from_step <= k < until_step:
// a red light or a stop line. An agent that could not stop comfortably when it appears
// drives on, as drivers do at an amber light.
struct Hold {
  double s = 0.0;
  std::size_t from_step = 0;
  std::size_t until_step = 0;
};

struct AgentPlan {
  AgentType type = AgentType::Vehicle;
  std::string category = "vehicle";  // AV2 object_type
  Maneuver maneuver = Maneuver::KeepLane;
  std::vector<LaneId> route;
  std::optional<LaneChange> lane_change;
  RoutePath path;
  double length = 4.6;
  double width = 1.9;
  double start_s = 0.0;
  double start_speed = 0.0;
  double desired_speed = 12.0;
  std::size_t entry_step = 0;  // appears (enters the sensor range) at this step
  bool car_following = true;   // pedestrians walk at their own pace
  // IDM parameters.
  double max_accel = 1.5;
  double comfortable_decel = 2.0;
  double headway_s = 1.4;
  double min_gap = 2.0;
  double max_lateral_accel = 2.5;
  std::vector<Hold> holds;
  std::vector<std::pair<std::size_t, std::size_t>> pauses;  // pedestrians standing, [from, until)
  int priority = 2;  // conflicts are resolved by removing the agent with the larger value
};

struct AgentMotion {
  std::vector<Vec2> position;
  std::vector<double> heading;
  std::vector<double> speed;
  std::vector<double> path_s;
  std::vector<std::uint8_t> present;
};

// Speed limit along the path from its curvature, lowered ahead of curves so the agent can
// brake into them comfortably; one value per metre.
std::vector<double> speed_profile(const RoutePath& path, double desired_speed, double max_lateral_accel,
                                  double decel);

std::vector<AgentMotion> simulate(const std::vector<AgentPlan>& plans, std::size_t steps, double dt);

// Two agents whose footprints (inflated by a margin) overlap at some step; pedestrians are
// left out, as they keep to sidewalks.
std::optional<std::pair<std::size_t, std::size_t>> find_collision(const std::vector<AgentPlan>& plans,
                                                                  const std::vector<AgentMotion>& motions);

// Simulates, and while two agents collide drops the one with the larger priority (later in
// the list on ties) and simulates again. `plans` loses the dropped agents.
std::vector<AgentMotion> simulate_without_collisions(std::vector<AgentPlan>& plans, std::size_t steps, double dt);

}  // namespace prime::synth
