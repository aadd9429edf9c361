#pragma once
// Synthetic road networks: lane segments with Argoverse 2 style topology and lane marks,
// drivable areas covering the whole road surface (junction boxes included), pedestrian
// crossings and sidewalks. Every lane is an offset of a reference curve, kept so traffic can
// drive exactly the geometry the map describes.
#include "map/lane_map.h"
#include "synth/curve.h"
#include "synth/random.h"

#include <memory>
#include <string>
#include <vector>

namespace prime::synth {

enum class RoadType { Straight, Curved, TJunction, FourWay, UTurn };
const char* to_string(RoadType t);  // "straight", "curved", "t_junction", "four_way", "u_turn"
const std::vector<RoadType>& all_road_types();

// What a junction connector does; lanes outside junctions are None.
enum class Turn { None, Straight, Left, Right, UTurn };

struct SynthLane {
  LaneSegment segment;  // id, map-resolution geometry, links, type, is_intersection
  std::string left_mark = "NONE";   // AV2 lane mark types: SOLID_WHITE, DASHED_WHITE, ...
  std::string right_mark = "NONE";
  std::size_t curve = 0;  // index into RoadNetwork::curves; the lane runs along it
  double s_begin = 0.0;
  double s_end = 0.0;
  double offset = 0.0;  // centerline offset to the left of the curve
  double width = 3.5;
  Turn turn = Turn::None;
};

struct PedestrianCrossing {
  std::int64_t id = 0;
  Polyline edge1;  // two parallel edges across the road, as in AV2
  Polyline edge2;
};

struct RoadNetwork {
  RoadType type = RoadType::Straight;
  std::vector<ReferenceCurve> curves;
  std::vector<SynthLane> lanes;
  std::vector<DrivableArea> drivable_areas;
  std::vector<PedestrianCrossing> crossings;
  std::vector<Polyline> sidewalks;  // where pedestrians walk; not part of the map files
  // Groups of lanes at whose end traffic can be held (junction entries, crosswalks).
  std::vector<std::vector<LaneId>> stop_lines;

  const SynthLane* find(LaneId id) const;
  std::shared_ptr<const LaneMap> lane_map() const;
};

// A random instance of `type` (lane width 3.3-3.8 m, radii, arm lengths) placed at a random
// position and orientation, as city coordinates would be.
RoadNetwork build_road(RoadType type, Rng& rng);

}  // namespace prime::synth
