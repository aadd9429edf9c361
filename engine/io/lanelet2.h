#pragma once
// Lanelet2 maps in OSM XML (the format of Autoware and of the INTERACTION dataset), to the
// project's LaneMap.
//
// Points. A `.osm` file holds nodes with lat/lon; they are projected exactly as Lanelet2's
// UtmProjector does (GeographicLib's UTM in the origin's zone, the origin's own UTM
// coordinates subtracted; WGS84). INTERACTION maps use the origin lat = lon = 0 (zone 31).
// A `.osm_xy` file (root <osm_xy>) holds the same nodes with metric x/y, read as they are.
//
// Lanes. Every relation tagged type=lanelet is one lane. Its direction is the one in which
// its left bound lies on the left: ways are shared between lanelets of both directions, so
// either bound may be drawn backwards and is reversed to run with the lane. The centerline is computed from the two bounds.
// subtype (road, highway, crosswalk, walkway, bicycle_lane, bus_lane...) gives the lane
// type and is kept in LaneSegment::subtype. A lanelet tagged one_way=no is drivable both
// ways: the map also holds its reversed twin with id -id. Speed limits come from a
// speed_limit tag on the lanelet or from a speed_limit regulatory element it references
// (sign_type such as 50kmh or 25mph).
//
// Topology. Lanelet2 stores no successors: as its routing graph does, lanelet B follows A
// when A's bounds end at the points where B's bounds begin (same node ids); A and B are
// neighbours when they share a bound: A's left bound is B's right bound in the same
// direction (same-direction neighbours) or A's left bound is B's left bound reversed
// (opposite-direction neighbours).
//
// A lanelet with two left (or right) members is skipped with a warning.
//
// Rules and surface. Regulatory elements (speed limits, right of way, stops, signs, lights)
// are kept for display with their lines and the lanes that reference them; multipolygons
// (keep-out areas) and other relations are skipped with a warning. The drivable surface is
// the union of the road lanelets' polygons (left bound, then right bound reversed).
#include "io/read_error.h"
#include "map/lane_map.h"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace prime::io {

// Lanelet2's UtmProjector: UTM in the zone (and hemisphere) of `origin`, with the origin's
// own UTM coordinates subtracted so that the origin maps to (0, 0).
class UtmProjector {
 public:
  UtmProjector(double origin_lat_deg, double origin_lon_deg);
  // Throws std::invalid_argument for latitudes outside [-90, 90] or points too far from
  // the origin's zone for a transverse Mercator projection.
  Vec2 forward(double lat_deg, double lon_deg) const;
  int zone() const { return zone_; }

 private:
  int zone_ = 0;
  bool northern_ = true;
  double x_offset_ = 0.0, y_offset_ = 0.0;
};

struct Lanelet2Map {
  std::shared_ptr<const LaneMap> map;
  std::vector<std::string> warnings;  // skipped relations, dropped references
};

// Throws ReadError naming the file, the element and its line (`<way id="10003"> at line
// 40`) and what was expected: malformed XML, a root other than <osm>/<osm_xy>, a missing,
// duplicate or non-integer id, a non-numeric or non-finite coordinate, a way naming a node
// that is not in the file, a lanelet without its left/right way or with a bound of fewer
// than 2 points, a map with no lanelet.
Lanelet2Map read_lanelet2_map(const std::string& path);
Lanelet2Map parse_lanelet2_map(const std::string& path, std::string_view text);

// A speed from a Lanelet2 speed_limit tag or sign_type ("50", "50kmh", "50 km/h",
// "25mph"), in m/s; nothing when it is not a speed.
std::optional<double> lanelet2_speed_mps(std::string_view text);

}  // namespace prime::io
