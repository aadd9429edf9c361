#pragma once
// CommonRoad scenario reader (XML formats 2020a and 2018b): the lanelet network becomes the
// scene's LaneMap and the obstacles its tracks.
//
// Map. Every top-level <lanelet> is one lane (lanelet references inside planning problems
// are not lanes). Its centerline is computed from leftBound/rightBound. CommonRoad has no
// drivable-area polygons, so the map has none and LaneMap::on_drivable_area answers false:
// the lanelets themselves are the drivable surface. Lane type comes from <laneletType>
// (2020a; a lanelet may list several): bicycleLane -> Bike, busLane/busStop -> Bus,
// sidewalk/crosswalk -> Pedestrian, shoulder and unrecognised labels -> Other, every other
// label (urban, interstate, highway, intersection, unknown...) -> Vehicle; a 2018b lanelet
// has no type and is Vehicle. is_intersection means "inside an intersection", as in
// Argoverse 2: set for laneletType intersection and for lanelets an <intersection> names as
// successorsLeft/Right/Straight of an incoming or as a crossing. Its incomingLanelet
// entries are the approach lanes, before the junction, and are not flagged.
// References to lanelets missing from the file are dropped and one-directional
// successor/predecessor links completed; both are reported in Scene::warnings.
//
// Obstacles. Each dynamic obstacle (2020a <dynamicObstacle>, 2018b <obstacle> with role
// dynamic) is a track over initialState plus its trajectory states. Static obstacles
// (2020a <staticObstacle>, 2018b role static) become tracks of type Static that hold their
// initial state at every scene step, since CommonRoad defines them as present and unmoving
// for the whole scenario. Environment obstacles (buildings...) are skipped. The scene time
// line runs from step 0 to the largest time step of any obstacle; Track::velocity is the
// scalar CommonRoad velocity along the orientation. A state position given as a shape or
// interval rather than a <point> is rejected with ReadError: a recorded trajectory should
// not hold one, and its centre would pass an uncertain state off as an observation.
#include "io/read_error.h"
#include "scene/scene.h"

#include <string>
#include <string_view>

namespace prime::io {

// Throws ReadError naming the file, the element and line ("<lanelet id=\"5\"> at line 40"
// or "line 12"), and what was expected: malformed XML, a root other than <commonRoad>, a
// missing or non-positive timeStepSize, non-numeric or non-finite coordinates, a bound
// with fewer than 2 points, a missing or duplicate id, a negative, repeated or absurdly
// large (over 100,000) time step.
Scene read_commonroad(const std::string& path);
Scene parse_commonroad(const std::string& path, std::string_view text);

// CommonRoad obstacle type label (car, bus, pedestrian, parkedVehicle...) to agent type;
// unrecognised labels become Other.
AgentType commonroad_agent_type(std::string_view label);

}  // namespace prime::io
