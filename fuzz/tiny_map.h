#pragma once
// A one-lane Argoverse 2 map archive for harnesses whose input is a track table: the
// tables are the input, the map only has to be valid.
#include "io/av2.h"

#include <memory>
#include <string>

namespace prime::fuzz {

inline const char* tiny_map_json() {
  return "{\"lane_segments\": {\"1\": {\"id\": 1, \"is_intersection\": false, \"lane_type\": \"VEHICLE\", "
         "\"left_lane_boundary\": [{\"x\": -50, \"y\": 1.75}, {\"x\": 50, \"y\": 1.75}], "
         "\"right_lane_boundary\": [{\"x\": -50, \"y\": -1.75}, {\"x\": 50, \"y\": -1.75}], "
         "\"successors\": [], \"predecessors\": [], \"left_neighbor_id\": null, \"right_neighbor_id\": null}}, "
         "\"drivable_areas\": {}, \"pedestrian_crossings\": {}}";
}

inline std::shared_ptr<const LaneMap> tiny_map() {
  static const std::shared_ptr<const LaneMap> map = io::parse_av2_map("tiny_map.json", tiny_map_json(), nullptr);
  return map;
}

}  // namespace prime::fuzz
