#include "io/av2.h"
#include "io/json_util.h"
#include "map/topology.h"

#include <algorithm>
#include <unordered_map>

namespace prime::io {

namespace {

Polyline read_points(const JsonCursor& list, std::size_t min_points) {
  list.expect_array();
  if (list.size() < min_points)
    list.fail("at least " + std::to_string(min_points) + " points");
  Polyline out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const JsonCursor p = list.at(i);
    out.emplace_back(p.at("x").number(), p.at("y").number());
  }
  return out;
}

LaneType lane_type_from(const std::string& text) {
  if (text == "VEHICLE") return LaneType::Vehicle;
  if (text == "BIKE") return LaneType::Bike;
  if (text == "BUS") return LaneType::Bus;
  if (text == "PEDESTRIAN") return LaneType::Pedestrian;
  return LaneType::Other;
}

std::optional<LaneNeighbour> read_neighbour(const JsonCursor& lane, const char* key) {
  if (!lane.has(key)) return std::nullopt;
  const JsonCursor n = lane.at(key);
  if (n.is_null()) return std::nullopt;
  return LaneNeighbour{n.integer(), DrivingDirection::Unknown};
}

std::vector<LaneId> read_ids(const JsonCursor& list) {
  list.expect_array();
  std::vector<LaneId> ids;
  for (std::size_t i = 0; i < list.size(); ++i) ids.push_back(list.at(i).integer());
  return ids;
}

// Archives key their objects by id ({"123": {...}}); tolerate lists too.
template <typename F>
void for_each_member(const JsonCursor& container, F&& f) {
  if (container.value().is_object()) {
    for (const auto& [key, value] : container.value().items()) f(container.at(key));
  } else {
    container.expect_array();
    for (std::size_t i = 0; i < container.size(); ++i) f(container.at(i));
  }
}

}  // namespace

std::shared_ptr<const LaneMap> read_av2_map(const std::string& path, std::vector<std::string>* warnings) {
  return parse_av2_map(path, read_text_file(path), warnings);
}

std::shared_ptr<const LaneMap> parse_av2_map(const std::string& path, const std::string& text,
                                             std::vector<std::string>* warnings) {
  const nlohmann::json doc = parse_json_document(path, text);
  const JsonCursor root(path, doc);
  root.expect_object();

  std::vector<LaneSegment> lanes;
  std::unordered_map<LaneId, std::string> first_seen;  // id -> JSON path, for duplicate errors
  for_each_member(root.at("lane_segments"), [&](const JsonCursor& item) {
    LaneSegment lane;
    lane.id = item.at("id").integer();
    lane.left_boundary = read_points(item.at("left_lane_boundary"), 2);
    lane.right_boundary = read_points(item.at("right_lane_boundary"), 2);
    if (item.has("centerline") && !item.at("centerline").is_null()) {
      lane.centerline = read_points(item.at("centerline"), 2);
    } else {
      lane.centerline = centerline_from_boundaries(lane.left_boundary, lane.right_boundary);
      lane.centerline_from_boundaries = true;
    }
    lane.successors = read_ids(item.at("successors"));
    lane.predecessors = read_ids(item.at("predecessors"));
    lane.left_neighbour = read_neighbour(item, "left_neighbor_id");
    lane.right_neighbour = read_neighbour(item, "right_neighbor_id");
    lane.type = lane_type_from(item.at("lane_type").string());
    lane.is_intersection = item.at("is_intersection").boolean();
    if (const auto [it, fresh] = first_seen.emplace(lane.id, item.path()); !fresh)
      throw ReadError(path, item.path(), "duplicate lane id " + std::to_string(lane.id) +
                                             " (first at " + it->second + ")");
    lanes.push_back(std::move(lane));
  });

  std::vector<DrivableArea> areas;
  if (root.has("drivable_areas")) {
    for_each_member(root.at("drivable_areas"), [&](const JsonCursor& item) {
      DrivableArea area;
      area.id = item.at("id").integer();
      area.boundary = read_points(item.at("area_boundary"), 3);
      if (area.boundary.size() > 3 && area.boundary.front() == area.boundary.back()) area.boundary.pop_back();
      areas.push_back(std::move(area));
    });
  }

  TopologyRepair repair = repair_topology(lanes);
  infer_neighbour_directions(lanes);
  if (warnings) {
    if (!repair.dropped.empty()) {
      const DroppedReference& e = repair.dropped.front();
      warnings->push_back(path + ": dropped " + std::to_string(repair.dropped.size()) +
                          " references to lanes outside the map archive (e.g. lane " +
                          std::to_string(lanes[e.lane_index].id) + " " + e.relation + " " + std::to_string(e.missing) + ")");
    }
    if (repair.links_completed > 0)
      warnings->push_back(path + ": completed " + std::to_string(repair.links_completed) +
                          " successor/predecessor links given in one direction only");
  }
  return std::make_shared<const LaneMap>(std::move(lanes), std::move(areas));
}

}  // namespace prime::io
