#include "io/lanelet2.h"

#include "io/json_util.h"
#include "io/xml_document.h"

#include <GeographicLib/UTMUPS.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace prime::io {

UtmProjector::UtmProjector(double origin_lat_deg, double origin_lon_deg) {
  try {
    GeographicLib::UTMUPS::Forward(origin_lat_deg, origin_lon_deg, zone_, northern_, x_offset_, y_offset_);
  } catch (const GeographicLib::GeographicErr& e) {
    throw std::invalid_argument(std::string("projection origin: ") + e.what());
  }
}

Vec2 UtmProjector::forward(double lat_deg, double lon_deg) const {
  int zone = 0;
  bool northern = true;
  double x = 0.0, y = 0.0;
  try {
    GeographicLib::UTMUPS::Forward(lat_deg, lon_deg, zone, northern, x, y, zone_);
    // As Lanelet2: a point across the equator stays in the origin's hemisphere (negative
    // northing rather than the false northing of the other one).
    if (northern != northern_)
      GeographicLib::UTMUPS::Transfer(zone, northern, x, y, zone_, northern_, x, y, zone);
  } catch (const GeographicLib::GeographicErr& e) {
    throw std::invalid_argument(e.what());
  }
  return {x - x_offset_, y - y_offset_};
}

std::optional<double> lanelet2_speed_mps(std::string_view text) {
  const std::string_view s = trimmed(text);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || !std::isfinite(value) || value < 0.0) return std::nullopt;
  std::string unit;
  for (const char* p = end; p != s.data() + s.size(); ++p)
    if (*p != ' ') unit += static_cast<char>(std::tolower(static_cast<unsigned char>(*p)));
  if (unit.empty() || unit == "kmh" || unit == "km/h" || unit == "kph") return value / 3.6;  // Lanelet2's default unit
  if (unit == "mph") return value * 0.44704;
  if (unit == "m/s" || unit == "mps") return value;
  return std::nullopt;
}

namespace {

using NodeId = std::int64_t;

struct Way {
  std::vector<NodeId> nodes;
  Polyline points;
  pugi::xml_node element;
};

struct Member {
  std::string type;  // way, relation, node
  std::int64_t ref = 0;
  std::string role;
  pugi::xml_node element;
};

// A lanelet's bounds in its driving direction, as node ids (for topology) and points.
struct OrientedLanelet {
  LaneSegment lane;
  std::int64_t left_way = 0, right_way = 0;
  std::vector<NodeId> left, right;
  std::vector<std::int64_t> regulatory;  // referenced regulatory element ids
  pugi::xml_node element;
};

LaneType lane_type_of_subtype(std::string_view subtype) {
  if (subtype.empty() || subtype == "road" || subtype == "highway" || subtype == "play_street" ||
      subtype == "emergency_lane")
    return LaneType::Vehicle;
  if (subtype == "bus_lane") return LaneType::Bus;
  if (subtype == "bicycle_lane") return LaneType::Bike;
  if (subtype == "crosswalk" || subtype == "walkway" || subtype == "stairs") return LaneType::Pedestrian;
  return LaneType::Other;
}

class Lanelet2Reader {
 public:
  Lanelet2Reader(const std::string& path, std::string_view text) : path_(path), doc_(path, text) {}
  Lanelet2Map read();

 private:
  [[noreturn]] void fail(pugi::xml_node at, const std::string& expected) const { doc_.fail(at, expected); }

  std::int64_t integer_attribute(pugi::xml_node e, const char* name) const {
    const auto value = attribute(e, name);
    if (!value) fail(e, "expected an integer " + std::string(name) + " attribute, found none");
    const std::string_view s = trimmed(*value);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(e, "expected an integer " + std::string(name) + " attribute, found '" + std::string(*value) + "'");
    return v;
  }

  double number_attribute(pugi::xml_node e, const char* name) const {
    const auto value = attribute(e, name);
    if (!value) fail(e, "expected a numeric " + std::string(name) + " attribute, found none");
    const std::string_view s = trimmed(*value);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
      fail(e, "expected " + std::string(name) + " to be a finite number, found '" + std::string(*value) + "'");
    return v;
  }

  static std::map<std::string, std::string, std::less<>> tags_of(pugi::xml_node e) {
    std::map<std::string, std::string, std::less<>> tags;
    for (const pugi::xml_node tag : e.children("tag")) tags[tag.attribute("k").value()] = tag.attribute("v").value();
    return tags;
  }

  void read_nodes(pugi::xml_node root, bool metric);
  void read_ways(pugi::xml_node root);
  std::vector<Member> members_of(pugi::xml_node relation) const;
  std::optional<OrientedLanelet> read_lanelet(pugi::xml_node relation);
  RegulatoryElement read_regulatory(pugi::xml_node relation, std::int64_t id);
  void derive_topology(std::vector<OrientedLanelet>& lanelets) const;

  const std::string& path_;
  XmlDocument doc_;
  std::unordered_map<NodeId, Vec2> nodes_;
  std::unordered_map<NodeId, pugi::xml_node> node_elements_;
  std::unordered_map<std::int64_t, Way> ways_;
  std::vector<std::string> warnings_;
};

void Lanelet2Reader::read_nodes(pugi::xml_node root, bool metric) {
  std::optional<UtmProjector> projector;
  if (!metric) projector.emplace(0.0, 0.0);
  for (const pugi::xml_node node : root.children("node")) {
    const NodeId id = integer_attribute(node, "id");
    Vec2 p;
    if (metric) {
      p = Vec2(number_attribute(node, "x"), number_attribute(node, "y"));
    } else {
      const double lat = number_attribute(node, "lat");
      const double lon = number_attribute(node, "lon");
      try {
        p = projector->forward(lat, lon);
      } catch (const std::invalid_argument& e) {
        fail(node, "expected lat/lon within reach of the UTM zone of the origin (0, 0): " + std::string(e.what()));
      }
    }
    const auto [it, inserted] = node_elements_.emplace(id, node);
    if (!inserted)
      fail(node, "expected a unique node id, found " + std::to_string(id) + " again (first at line " +
                     std::to_string(doc_.line_of(it->second)) + ")");
    nodes_.emplace(id, p);
  }
}

void Lanelet2Reader::read_ways(pugi::xml_node root) {
  for (const pugi::xml_node element : root.children("way")) {
    const std::int64_t id = integer_attribute(element, "id");
    Way way;
    way.element = element;
    for (const pugi::xml_node nd : element.children("nd")) {
      const NodeId ref = integer_attribute(nd, "ref");
      const auto it = nodes_.find(ref);
      if (it == nodes_.end())
        fail(nd, "expected a node of this file, found ref " + std::to_string(ref) + " in " + doc_.describe(element));
      way.nodes.push_back(ref);
      way.points.push_back(it->second);
    }
    const auto [it, inserted] = ways_.emplace(id, std::move(way));
    if (!inserted)
      fail(element, "expected a unique way id, found " + std::to_string(id) + " again (first at line " +
                        std::to_string(doc_.line_of(it->second.element)) + ")");
  }
}

std::vector<Member> Lanelet2Reader::members_of(pugi::xml_node relation) const {
  std::vector<Member> members;
  for (const pugi::xml_node m : relation.children("member"))
    members.push_back({m.attribute("type").value(), integer_attribute(m, "ref"), m.attribute("role").value(), m});
  return members;
}

std::optional<OrientedLanelet> Lanelet2Reader::read_lanelet(pugi::xml_node relation) {
  OrientedLanelet out;
  out.element = relation;
  out.lane.id = integer_attribute(relation, "id");
  const Way* bound[2] = {nullptr, nullptr};
  for (const Member& m : members_of(relation)) {
    if (m.role == "left" || m.role == "right") {
      const Way*& slot = bound[m.role == "left" ? 0 : 1];
      if (slot) {
        // Lanelet2 itself cannot build such a lanelet; the rest of the map still can.
        warnings_.push_back(path_ + ": " + doc_.describe(m.element) + ": expected one " + m.role + " member in " +
                            doc_.describe(relation) + ", found another; lanelet skipped");
        return std::nullopt;
      }
      const auto it = m.type == "way" ? ways_.find(m.ref) : ways_.end();
      if (it == ways_.end())
        fail(m.element, "expected the " + m.role + " bound to be a way of this file, found " + m.type + " " +
                            std::to_string(m.ref));
      slot = &it->second;
      (m.role == "left" ? out.left_way : out.right_way) = m.ref;
    } else if (m.role == "regulatory_element") {
      out.regulatory.push_back(m.ref);
    }
  }
  for (int side = 0; side < 2; ++side) {
    const char* name = side == 0 ? "left" : "right";
    if (!bound[side]) fail(relation, std::string("expected a ") + name + " way member, found none");
    if (bound[side]->points.size() < 2)
      fail(bound[side]->element, std::string("expected at least 2 nodes in the ") + name + " bound of " +
                                     doc_.describe(relation) + ", found " + std::to_string(bound[side]->points.size()));
  }
  out.left = bound[0]->nodes;
  out.right = bound[1]->nodes;
  Polyline left = bound[0]->points, right = bound[1]->points;
  // Ways are shared between lanelets, so either bound may be drawn against the direction
  // of travel: first make the right bound run like the left one, then turn both when the
  // left bound would lie on the right of travel (the roles say which side is left).
  const double same = (left.front() - right.front()).norm() + (left.back() - right.back()).norm();
  const double crossed = (left.front() - right.back()).norm() + (left.back() - right.front()).norm();
  if (crossed < same) {
    std::reverse(right.begin(), right.end());
    std::reverse(out.right.begin(), out.right.end());
  }
  const Vec2 travel = (left.back() + right.back() - left.front() - right.front()) * 0.5;
  const Vec2 across = left[left.size() / 2] - right[right.size() / 2];
  if (travel.x() * across.y() - travel.y() * across.x() < 0.0) {
    std::reverse(left.begin(), left.end());
    std::reverse(right.begin(), right.end());
    std::reverse(out.left.begin(), out.left.end());
    std::reverse(out.right.begin(), out.right.end());
  }
  out.lane.left_boundary = std::move(left);
  out.lane.right_boundary = std::move(right);
  out.lane.centerline = centerline_from_boundaries(out.lane.left_boundary, out.lane.right_boundary);
  out.lane.centerline_from_boundaries = true;

  const auto tags = tags_of(relation);
  const auto tag = [&](const char* k) -> std::string_view {
    const auto it = tags.find(k);
    return it == tags.end() ? std::string_view() : std::string_view(it->second);
  };
  out.lane.subtype = std::string(tag("subtype"));
  out.lane.type = lane_type_of_subtype(out.lane.subtype);
  if (!tag("speed_limit").empty()) {
    out.lane.speed_limit_mps = lanelet2_speed_mps(tag("speed_limit"));
    if (!out.lane.speed_limit_mps)
      warnings_.push_back(path_ + ": " + doc_.describe(relation) + ": speed_limit '" +
                          std::string(tag("speed_limit")) + "' is not a speed; ignored");
  }
  return out;
}

RegulatoryElement Lanelet2Reader::read_regulatory(pugi::xml_node relation, std::int64_t id) {
  RegulatoryElement element;
  element.id = id;
  const auto tags = tags_of(relation);
  if (const auto it = tags.find("subtype"); it != tags.end()) element.subtype = it->second;
  for (const Member& m : members_of(relation)) {
    if (m.type != "way") continue;  // lanelets named as yield/right_of_way: the lanes list says it
    const auto it = ways_.find(m.ref);
    if (it == ways_.end()) {
      warnings_.push_back(path_ + ": " + doc_.describe(m.element) + ": " + m.role + " way " + std::to_string(m.ref) +
                          " is not in this file; member dropped");
      continue;
    }
    element.lines.push_back(it->second.points);
  }
  return element;
}

void Lanelet2Reader::derive_topology(std::vector<OrientedLanelet>& lanelets) const {
  // Successors: B follows A when A's bounds end where B's bounds begin.
  std::map<std::pair<NodeId, NodeId>, std::vector<std::size_t>> by_start;
  for (std::size_t i = 0; i < lanelets.size(); ++i)
    by_start[{lanelets[i].left.front(), lanelets[i].right.front()}].push_back(i);
  for (OrientedLanelet& a : lanelets) {
    const auto it = by_start.find({a.left.back(), a.right.back()});
    if (it == by_start.end()) continue;
    for (const std::size_t b : it->second)
      if (lanelets[b].lane.id != a.lane.id) a.lane.successors.push_back(lanelets[b].lane.id);
  }
  std::unordered_map<LaneId, std::size_t> index;
  for (std::size_t i = 0; i < lanelets.size(); ++i) index[lanelets[i].lane.id] = i;
  for (const OrientedLanelet& a : lanelets)
    for (const LaneId s : a.lane.successors) lanelets[index[s]].lane.predecessors.push_back(a.lane.id);

  // Neighbours: a shared bound, compared as oriented node sequences.
  std::multimap<std::int64_t, std::size_t> by_right_way, by_left_way;
  for (std::size_t i = 0; i < lanelets.size(); ++i) {
    by_right_way.emplace(lanelets[i].right_way, i);
    by_left_way.emplace(lanelets[i].left_way, i);
  }
  for (std::size_t i = 0; i < lanelets.size(); ++i) {
    OrientedLanelet& a = lanelets[i];
    for (auto [it, end] = by_right_way.equal_range(a.left_way); it != end; ++it) {
      OrientedLanelet& b = lanelets[it->second];
      if (it->second == i || b.right != a.left) continue;
      if (!a.lane.left_neighbour) a.lane.left_neighbour = LaneNeighbour{b.lane.id, DrivingDirection::Same};
      if (!b.lane.right_neighbour) b.lane.right_neighbour = LaneNeighbour{a.lane.id, DrivingDirection::Same};
    }
    for (auto [it, end] = by_left_way.equal_range(a.left_way); it != end; ++it) {
      const OrientedLanelet& b = lanelets[it->second];
      if (it->second == i) continue;
      if (std::equal(a.left.begin(), a.left.end(), b.left.rbegin(), b.left.rend()) && !a.lane.left_neighbour)
        a.lane.left_neighbour = LaneNeighbour{b.lane.id, DrivingDirection::Opposite};
    }
  }
}

Lanelet2Map Lanelet2Reader::read() {
  const pugi::xml_node root = doc_.root();
  const std::string_view root_name = root.name();
  if (root_name != "osm" && root_name != "osm_xy")
    throw ReadError(path_, "line " + std::to_string(doc_.line_of(root)),
                    "expected root element <osm> or <osm_xy>, found <" + std::string(root_name) + ">");
  read_nodes(root, root_name == "osm_xy");
  read_ways(root);

  std::vector<OrientedLanelet> lanelets;
  std::vector<std::pair<pugi::xml_node, std::int64_t>> regulatory_relations;
  std::map<std::string, std::size_t> skipped;
  std::unordered_map<std::int64_t, pugi::xml_node> relation_ids;
  for (const pugi::xml_node relation : root.children("relation")) {
    const std::int64_t id = integer_attribute(relation, "id");
    const auto [it, inserted] = relation_ids.emplace(id, relation);
    if (!inserted)
      fail(relation, "expected a unique relation id, found " + std::to_string(id) + " again (first at line " +
                         std::to_string(doc_.line_of(it->second)) + ")");
    const std::string type = relation.find_child_by_attribute("tag", "k", "type").attribute("v").value();
    if (type == "lanelet") {
      if (auto lanelet = read_lanelet(relation)) lanelets.push_back(std::move(*lanelet));
    } else if (type == "regulatory_element") {
      regulatory_relations.emplace_back(relation, id);
    } else {
      ++skipped[type.empty() ? "untyped" : type];
    }
  }
  for (const auto& [type, count] : skipped)
    warnings_.push_back(path_ + ": " + std::to_string(count) + " relation" + (count == 1 ? "" : "s") + " of type " +
                        type + " skipped (only lanelets and regulatory elements are read)");
  if (lanelets.empty()) throw ReadError(path_, "", "expected at least one relation tagged type=lanelet, found none");

  // Bidirectional lanelets: the reversed twin, so each direction is a lane of its own.
  const std::size_t read_count = lanelets.size();
  for (std::size_t i = 0; i < read_count; ++i) {
    const pugi::xml_node one_way = lanelets[i].element.find_child_by_attribute("tag", "k", "one_way");
    if (std::string_view(one_way.attribute("v").value()) != "no") continue;
    OrientedLanelet twin = lanelets[i];
    twin.lane.id = -lanelets[i].lane.id;
    twin.lane.left_boundary.assign(lanelets[i].lane.right_boundary.rbegin(), lanelets[i].lane.right_boundary.rend());
    twin.lane.right_boundary.assign(lanelets[i].lane.left_boundary.rbegin(), lanelets[i].lane.left_boundary.rend());
    twin.lane.centerline.assign(lanelets[i].lane.centerline.rbegin(), lanelets[i].lane.centerline.rend());
    twin.left.assign(lanelets[i].right.rbegin(), lanelets[i].right.rend());
    twin.right.assign(lanelets[i].left.rbegin(), lanelets[i].left.rend());
    std::swap(twin.left_way, twin.right_way);
    lanelets.push_back(std::move(twin));
  }
  derive_topology(lanelets);

  std::unordered_map<std::int64_t, RegulatoryElement> regulatory;
  for (const auto& [relation, id] : regulatory_relations) regulatory.emplace(id, read_regulatory(relation, id));
  for (OrientedLanelet& l : lanelets) {
    for (const std::int64_t ref : l.regulatory) {
      const auto it = regulatory.find(ref);
      if (it == regulatory.end()) {
        if (l.lane.id > 0)
          warnings_.push_back(path_ + ": " + doc_.describe(l.element) + ": regulatory_element " + std::to_string(ref) +
                              " is not a regulatory element of this file; reference dropped");
        continue;
      }
      it->second.lanes.push_back(l.lane.id);
      if (it->second.subtype == "speed_limit" && !l.lane.speed_limit_mps) {
        const pugi::xml_node sign = relation_ids.at(ref).find_child_by_attribute("tag", "k", "sign_type");
        l.lane.speed_limit_mps = lanelet2_speed_mps(sign.attribute("v").value());
      }
    }
  }

  std::vector<LaneSegment> lanes;
  std::vector<DrivableArea> areas;
  for (OrientedLanelet& l : lanelets) {
    if (l.lane.id > 0 && (l.lane.type == LaneType::Vehicle || l.lane.type == LaneType::Bus)) {
      DrivableArea area;
      area.id = l.lane.id;
      area.boundary = l.lane.left_boundary;
      area.boundary.insert(area.boundary.end(), l.lane.right_boundary.rbegin(), l.lane.right_boundary.rend());
      areas.push_back(std::move(area));
    }
    lanes.push_back(std::move(l.lane));
  }
  std::vector<RegulatoryElement> rules;
  for (auto& [id, element] : regulatory) rules.push_back(std::move(element));
  std::sort(rules.begin(), rules.end(), [](const auto& a, const auto& b) { return a.id < b.id; });

  Lanelet2Map out;
  try {
    out.map = std::make_shared<const LaneMap>(std::move(lanes), std::move(areas), std::move(rules));
  } catch (const std::invalid_argument& e) {
    throw ReadError(path_, "", std::string("invalid lanelet network: ") + e.what());
  }
  out.warnings = std::move(warnings_);
  return out;
}

}  // namespace

Lanelet2Map parse_lanelet2_map(const std::string& path, std::string_view text) {
  return Lanelet2Reader(path, text).read();
}

Lanelet2Map read_lanelet2_map(const std::string& path) { return parse_lanelet2_map(path, read_text_file(path)); }

}  // namespace prime::io
