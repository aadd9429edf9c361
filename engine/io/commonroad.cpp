#include "io/commonroad.h"
#include "io/dense_timeline.h"

#include "map/topology.h"

#include "io/xml_document.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace prime::io {

namespace {

// Bounds the memory a corrupt time stamp can ask for: every track is an array over the
// whole time line. Real scenarios have a few hundred steps.
constexpr std::int64_t kMaxTimeStep = 100'000;

// One reader's context: the file name for errors and the warnings collected so far.
class CommonRoadReader {
 public:
  explicit CommonRoadReader(const std::string& path) : path_(path) {}

  Scene read(std::string_view text);

 private:
  struct ObstacleState {
    std::int64_t step = 0;
    Vec2 position = Vec2::Zero();
    std::optional<double> heading;
    std::optional<double> speed;
    std::size_t line = 0;  // of its <state> (or <initialState>) element
  };

  struct Obstacle {
    std::string id;
    std::string category;
    AgentType type = AgentType::Other;
    bool is_static = false;
    std::optional<AgentSize> size;
    std::vector<ObstacleState> states;  // initial state first
  };

  [[noreturn]] void fail(pugi::xml_node at, const std::string& expected) const {
    throw ReadError(path_, doc_->describe(at), expected);
  }

  pugi::xml_node require_child(pugi::xml_node parent, const char* name) const {
    if (pugi::xml_node c = parent.child(name)) return c;
    fail(parent, "expected a <" + std::string(name) + "> element");
  }

  double number(pugi::xml_node e) const {
    const std::string_view s = trimmed_text(e);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
      fail(e, "expected a finite number, found '" + std::string(s) + "'");
    return v;
  }

  std::int64_t integer_text(pugi::xml_node e) const {
    const std::string_view s = trimmed_text(e);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(e, "expected an integer, found '" + std::string(s) + "'");
    return v;
  }

  std::int64_t integer_attribute(pugi::xml_node e, const char* name) const {
    const auto value = attribute(e, name);
    if (!value) fail(e, "expected an integer " + std::string(name) + " attribute, found none");
    const std::string_view s = trimmed(*value);
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(e, "expected an integer " + std::string(name) + " attribute, found '" +
                  std::string(*value) + "'");
    return v;
  }

  // The <exact> value of a state variable (<orientation>, <velocity>, <time>...).
  pugi::xml_node exact_of(pugi::xml_node variable) const {
    if (pugi::xml_node exact = variable.child("exact")) return exact;
    fail(variable, "expected an <exact> value (intervals are not supported in obstacle states)");
  }

  void read_header(pugi::xml_node root, Scene& scene);
  Polyline read_bound(pugi::xml_node lanelet, const char* bound_name) const;
  LaneSegment read_lanelet(pugi::xml_node lanelet);
  std::unordered_set<LaneId> intersection_lanelets(pugi::xml_node root,
                                                   const std::unordered_set<LaneId>& known);
  void repair_topology(std::vector<LaneSegment>& lanes,
                       const std::vector<pugi::xml_node>& sources);
  ObstacleState read_state(pugi::xml_node state) const;
  Obstacle read_obstacle(pugi::xml_node element, bool is_static);
  void build_tracks(std::vector<Obstacle>& obstacles, Scene& scene) const;

  const std::string& path_;
  const XmlDocument* doc_ = nullptr;  // the document being read
  std::vector<std::string> warnings_;
};

void CommonRoadReader::read_header(pugi::xml_node root, Scene& scene) {
  const auto dt_text = attribute(root, "timeStepSize");
  if (!dt_text) fail(root, "expected attribute timeStepSize (seconds per time step)");
  const std::string_view s = trimmed(*dt_text);
  double dt = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), dt);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(dt) ||
      dt <= 0.0)
    fail(root, "expected timeStepSize to be a finite positive number, found '" +
                   std::string(*dt_text) + "'");
  scene.dt = dt;

  const auto benchmark = attribute(root, "benchmarkID");
  scene.id = benchmark && !trimmed(*benchmark).empty()
                 ? std::string(trimmed(*benchmark))
                 : std::filesystem::path(path_).stem().string();
  scene.metadata["benchmark_id"] = scene.id;

  const auto version = attribute(root, "commonRoadVersion");
  if (version) scene.metadata["commonroad_version"] = std::string(*version);
  if (!version || (*version != "2020a" && *version != "2018b"))
    warnings_.push_back(path_ + ": " + doc_->describe(root) + ": commonRoadVersion is " +
                        (version ? "'" + std::string(*version) + "'" : "missing") +
                        "; read as 2020a/2018b");

  for (const auto& [name, key] :
       {std::pair{"author", "author"}, std::pair{"affiliation", "affiliation"},
        std::pair{"source", "source"}, std::pair{"date", "date"}, std::pair{"tags", "tags"}}) {
    if (const auto value = attribute(root, name)) scene.metadata[key] = std::string(*value);
  }
  // 2020a moved 2018b's tags attribute into <scenarioTags>: one empty element per tag.
  if (pugi::xml_node tags = root.child("scenarioTags")) {
    std::string joined;
    for (pugi::xml_node tag : tags.children())
      if (tag.type() == pugi::node_element) joined += (joined.empty() ? "" : " ") + std::string(tag.name());
    scene.metadata["tags"] = joined;
  }
  if (pugi::xml_node location = root.child("location")) {
    for (const auto& [element, key] : {std::pair{"geoNameId", "location_geo_name_id"},
                                       std::pair{"gpsLatitude", "location_gps_latitude"},
                                       std::pair{"gpsLongitude", "location_gps_longitude"}}) {
      if (pugi::xml_node e = location.child(element))
        scene.metadata[key] = std::string(trimmed_text(e));
    }
  }
}

Polyline CommonRoadReader::read_bound(pugi::xml_node lanelet,
                                      const char* bound_name) const {
  pugi::xml_node bound = require_child(lanelet, bound_name);
  Polyline line;
  for (pugi::xml_node point : bound.children()) {
    if (std::string_view(point.name()) != "point") continue;
    line.emplace_back(number(require_child(point, "x")), number(require_child(point, "y")));
  }
  if (line.size() < 2)
    fail(bound, "expected at least 2 <point> elements in the " + std::string(bound_name) +
                    " of " + doc_->describe(lanelet) + ", found " + std::to_string(line.size()));
  return line;
}

LaneType lane_type_from_labels(const std::vector<std::string_view>& labels) {
  bool bike = false, bus = false, pedestrian = false, other = false;
  for (const std::string_view label : labels) {
    if (label == "bicycleLane") {
      bike = true;
    } else if (label == "busLane" || label == "busStop") {
      bus = true;
    } else if (label == "sidewalk" || label == "crosswalk") {
      pedestrian = true;
    } else if (label == "shoulder") {
      other = true;
    } else if (label != "urban" && label != "country" && label != "highway" &&
               label != "interstate" && label != "driveWay" && label != "mainCarriageWay" &&
               label != "accessRamp" && label != "exitRamp" && label != "intersection" &&
               label != "unknown") {
      other = true;
    }
  }
  // A restricted use wins over a road class: "urban" + "busLane" is a bus lane.
  if (pedestrian) return LaneType::Pedestrian;
  if (bike) return LaneType::Bike;
  if (bus) return LaneType::Bus;
  if (other) return LaneType::Other;
  return LaneType::Vehicle;
}

LaneSegment CommonRoadReader::read_lanelet(pugi::xml_node lanelet) {
  LaneSegment lane;
  lane.id = integer_attribute(lanelet, "id");
  lane.left_boundary = read_bound(lanelet, "leftBound");
  lane.right_boundary = read_bound(lanelet, "rightBound");
  lane.centerline = centerline_from_boundaries(lane.left_boundary, lane.right_boundary);
  lane.centerline_from_boundaries = true;

  std::vector<std::string_view> type_labels;
  for (pugi::xml_node c : lanelet.children()) {
    if (std::string_view(c.name()) == "predecessor") {
      lane.predecessors.push_back(integer_attribute(c, "ref"));
    } else if (std::string_view(c.name()) == "successor") {
      lane.successors.push_back(integer_attribute(c, "ref"));
    } else if (std::string_view(c.name()) == "adjacentLeft" || std::string_view(c.name()) == "adjacentRight") {
      LaneNeighbour neighbour;
      neighbour.id = integer_attribute(c, "ref");
      const auto dir = attribute(c, "drivingDir");
      if (!dir) {
        neighbour.direction = DrivingDirection::Unknown;
      } else if (*dir == "same") {
        neighbour.direction = DrivingDirection::Same;
      } else if (*dir == "opposite") {
        neighbour.direction = DrivingDirection::Opposite;
      } else {
        fail(c, "expected drivingDir \"same\" or \"opposite\", found \"" + std::string(*dir) +
                    "\"");
      }
      auto& slot = std::string_view(c.name()) == "adjacentLeft" ? lane.left_neighbour : lane.right_neighbour;
      if (slot) fail(c, "expected at most one <" + std::string(c.name()) + "> in " + doc_->describe(lanelet));
      slot = neighbour;
    } else if (std::string_view(c.name()) == "laneletType") {
      type_labels.push_back(trimmed_text(c));
    }
  }
  lane.type = lane_type_from_labels(type_labels);
  lane.is_intersection = std::find(type_labels.begin(), type_labels.end(),
                                   std::string_view("intersection")) != type_labels.end();
  return lane;
}

// Lanelets inside an intersection: the successors of its incomings and its crossings.
std::unordered_set<LaneId> CommonRoadReader::intersection_lanelets(
    pugi::xml_node root, const std::unordered_set<LaneId>& known) {
  std::unordered_set<LaneId> inside;
  const auto take = [&](pugi::xml_node ref_element) {
    const LaneId id = integer_attribute(ref_element, "ref");
    if (known.count(id)) {
      inside.insert(id);
    } else {
      warnings_.push_back(path_ + ": " + doc_->describe(ref_element) + ": lanelet " +
                          std::to_string(id) + " is not in this file; reference ignored");
    }
  };
  for (pugi::xml_node intersection : root.children()) {
    if (std::string_view(intersection.name()) != "intersection") continue;
    for (pugi::xml_node part : intersection.children()) {
      if (std::string_view(part.name()) == "incoming") {
        for (pugi::xml_node c : part.children())
          if (std::string_view(c.name()) == "successorsLeft" || std::string_view(c.name()) == "successorsRight" ||
              std::string_view(c.name()) == "successorsStraight")
            take(c);
      } else if (std::string_view(part.name()) == "crossing") {
        for (pugi::xml_node c : part.children())
          if (attribute(c, "ref")) take(c);
      }
    }
  }
  return inside;
}

void CommonRoadReader::repair_topology(std::vector<LaneSegment>& lanes,
                                       const std::vector<pugi::xml_node>& sources) {
  const TopologyRepair repair = prime::repair_topology(lanes);
  for (const DroppedReference& d : repair.dropped) {
    // Name the XML element the reference came from.
    const std::string element = d.relation == "left neighbour"    ? "adjacentLeft"
                                : d.relation == "right neighbour" ? "adjacentRight"
                                                                  : d.relation;
    warnings_.push_back(path_ + ": " + doc_->describe(sources[d.lane_index]) + ": " + element + " " +
                        std::to_string(d.missing) + " is not a lanelet in this file; reference dropped");
  }
  if (repair.links_completed > 0)
    warnings_.push_back(path_ + ": completed " + std::to_string(repair.links_completed) +
                        " one-directional successor/predecessor link" +
                        (repair.links_completed == 1 ? "" : "s") +
                        " (a lanelet listed another whose own list lacked the reverse link)");
}

CommonRoadReader::ObstacleState CommonRoadReader::read_state(pugi::xml_node state) const {
  ObstacleState out;
  pugi::xml_node position = require_child(state, "position");
  pugi::xml_node point = position.child("point");
  if (!point)
    fail(position, "expected a <point> position (shapes, lanelets and intervals are not "
                   "supported in obstacle states)");
  out.position = Vec2(number(require_child(point, "x")), number(require_child(point, "y")));

  pugi::xml_node time = exact_of(require_child(state, "time"));
  out.step = integer_text(time);
  out.line = doc_->line_of(state);
  if (out.step < 0) fail(time, "expected a time step >= 0, found " + std::to_string(out.step));
  if (out.step > kMaxTimeStep)
    fail(time, "expected a time step <= " + std::to_string(kMaxTimeStep) + ", found " +
                   std::to_string(out.step));

  if (pugi::xml_node orientation = state.child("orientation"))
    out.heading = number(exact_of(orientation));
  if (pugi::xml_node velocity = state.child("velocity")) out.speed = number(exact_of(velocity));
  return out;
}

CommonRoadReader::Obstacle CommonRoadReader::read_obstacle(pugi::xml_node element,
                                                           bool is_static) {
  Obstacle obstacle;
  obstacle.id = std::to_string(integer_attribute(element, "id"));
  obstacle.is_static = is_static;
  obstacle.category = std::string(trimmed_text(require_child(element, "type")));
  obstacle.type = is_static ? AgentType::Static : commonroad_agent_type(obstacle.category);

  if (pugi::xml_node shape = element.child("shape")) {
    if (pugi::xml_node rectangle = shape.child("rectangle")) {
      obstacle.size = AgentSize{number(require_child(rectangle, "length")),
                                number(require_child(rectangle, "width"))};
    } else if (pugi::xml_node circle = shape.child("circle")) {
      const double diameter = 2.0 * number(require_child(circle, "radius"));
      obstacle.size = AgentSize{diameter, diameter};
    }
  }

  obstacle.states.push_back(read_state(require_child(element, "initialState")));
  std::unordered_map<std::int64_t, std::size_t> line_of_step{
      {obstacle.states.front().step, doc_->line_of(require_child(element, "initialState"))}};
  if (pugi::xml_node trajectory = element.child("trajectory")) {
    for (pugi::xml_node state : trajectory.children()) {
      if (std::string_view(state.name()) != "state") continue;
      obstacle.states.push_back(read_state(state));
      const std::int64_t step = obstacle.states.back().step;
      const auto [it, inserted] = line_of_step.emplace(step, doc_->line_of(state));
      if (!inserted)
        fail(state, "expected each time step once per obstacle, found step " +
                        std::to_string(step) + " again in " + doc_->describe(element) +
                        " (first at line " + std::to_string(it->second) + ")");
    }
  }
  if (element.child("occupancySet"))
    warnings_.push_back(path_ + ": " + doc_->describe(element) +
                        ": predicted <occupancySet> ignored; only recorded states are read");
  return obstacle;
}

void CommonRoadReader::build_tracks(std::vector<Obstacle>& obstacles, Scene& scene) const {
  std::int64_t last_step = -1;
  for (const Obstacle& o : obstacles)
    for (const ObstacleState& s : o.states) last_step = std::max(last_step, s.step);
  scene.num_steps = static_cast<std::size_t>(last_step + 1);
  // Every track spans the whole time line from step 0: a sparse one (a state at step 100000)
  // must not turn a small file into GBs of tracks (io/dense_timeline.h). The state named is
  // the first after the time line's largest hole.
  std::map<std::int64_t, std::size_t> line_of_step;
  std::size_t observations = 0;
  for (const Obstacle& o : obstacles) {
    observations += o.states.size();
    for (const ObstacleState& s : o.states) line_of_step.emplace(s.step, s.line);
  }
  std::int64_t hole = 0, previous = 0;
  std::pair<std::int64_t, std::size_t> after_hole{last_step, 0};
  for (const auto& [step, line] : line_of_step) {
    if (step - previous > hole) hole = step - previous, after_hole = {step, line};
    previous = step;
  }
  if (after_hole.second == 0 && !line_of_step.empty()) after_hole = *line_of_step.rbegin();
  check_dense_timeline(path_, "line " + std::to_string(after_hole.second), obstacles.size(), scene.num_steps, scene.dt,
                       observations,
                       "time steps 0.." + std::to_string(last_step) + ", the largest hole " + std::to_string(hole) +
                           " steps up to step " + std::to_string(after_hole.first));

  for (Obstacle& o : obstacles) {
    Track track;
    track.id = o.id;
    track.type = o.type;
    track.category = std::move(o.category);
    track.size = o.size;
    track.position.assign(scene.num_steps, Vec2::Zero());
    track.heading.assign(scene.num_steps, 0.0);
    track.velocity.assign(scene.num_steps, Vec2::Zero());
    track.valid.assign(scene.num_steps, 0);
    if (o.is_static) {
      const ObstacleState& s = o.states.front();
      track.position.assign(scene.num_steps, s.position);
      track.heading.assign(scene.num_steps, s.heading.value_or(0.0));
      track.valid.assign(scene.num_steps, 1);
      track.has_heading = s.heading.has_value();
      track.has_velocity = true;  // unmoving by definition
    } else {
      track.has_heading = true;
      track.has_velocity = true;
      for (const ObstacleState& s : o.states) {
        const auto k = static_cast<std::size_t>(s.step);
        track.position[k] = s.position;
        track.valid[k] = 1;
        if (s.heading) track.heading[k] = *s.heading;
        if (s.heading && s.speed)
          track.velocity[k] = *s.speed * Vec2(std::cos(*s.heading), std::sin(*s.heading));
        track.has_heading = track.has_heading && s.heading.has_value();
        track.has_velocity = track.has_velocity && s.heading.has_value() && s.speed.has_value();
      }
    }
    scene.tracks.push_back(std::move(track));
  }
}

Scene CommonRoadReader::read(std::string_view text) {
  const XmlDocument document(path_, text);
  doc_ = &document;
  const pugi::xml_node root = document.root();
  if (std::string_view(root.name()) != "commonRoad")
    throw ReadError(path_, "line " + std::to_string(doc_->line_of(root)),
                    "expected root element <commonRoad>, found <" + std::string(root.name()) + ">");

  Scene scene;
  scene.source = {SourceFormat::CommonRoad, path_};
  read_header(root, scene);

  std::vector<LaneSegment> lanes;
  std::vector<pugi::xml_node> lane_sources;
  std::unordered_map<LaneId, std::size_t> line_of_lanelet;
  std::vector<Obstacle> obstacles;
  std::unordered_map<std::string, std::size_t> line_of_obstacle;
  for (pugi::xml_node e : root.children()) {
    if (std::string_view(e.name()) == "lanelet") {
      lanes.push_back(read_lanelet(e));
      lane_sources.push_back(e);
      const auto [it, inserted] = line_of_lanelet.emplace(lanes.back().id, doc_->line_of(e));
      if (!inserted)
        fail(e, "expected a unique lanelet id, found " + std::to_string(lanes.back().id) +
                    " again (first at line " + std::to_string(it->second) + ")");
      continue;
    }
    std::optional<bool> is_static;
    if (std::string_view(e.name()) == "dynamicObstacle") {
      is_static = false;
    } else if (std::string_view(e.name()) == "staticObstacle") {
      is_static = true;
    } else if (std::string_view(e.name()) == "obstacle") {  // 2018b: the role says which kind
      pugi::xml_node role = require_child(e, "role");
      const std::string_view r = trimmed_text(role);
      if (r != "dynamic" && r != "static")
        fail(role, "expected role dynamic or static, found '" + std::string(r) + "'");
      is_static = r == "static";
    }
    if (!is_static) continue;
    obstacles.push_back(read_obstacle(e, *is_static));
    const auto [it, inserted] = line_of_obstacle.emplace(obstacles.back().id, doc_->line_of(e));
    if (!inserted)
      fail(e, "expected a unique obstacle id, found " + obstacles.back().id +
                  " again (first at line " + std::to_string(it->second) + ")");
  }

  std::unordered_set<LaneId> known;
  for (const LaneSegment& lane : lanes) known.insert(lane.id);
  const std::unordered_set<LaneId> inside_intersections = intersection_lanelets(root, known);
  for (LaneSegment& lane : lanes)
    if (inside_intersections.count(lane.id)) lane.is_intersection = true;
  repair_topology(lanes, lane_sources);

  try {
    scene.map = std::make_shared<const LaneMap>(std::move(lanes), std::vector<DrivableArea>{});
  } catch (const std::invalid_argument& e) {
    throw ReadError(path_, "", std::string("invalid lanelet network: ") + e.what());
  }
  build_tracks(obstacles, scene);
  scene.observed_steps = 0;
  scene.warnings = std::move(warnings_);
  return scene;
}

}  // namespace

AgentType commonroad_agent_type(std::string_view label) {
  if (label == "car" || label == "truck" || label == "priorityVehicle" || label == "taxi")
    return AgentType::Vehicle;
  if (label == "bus") return AgentType::Bus;
  if (label == "motorcycle") return AgentType::Motorcyclist;
  if (label == "bicycle") return AgentType::Cyclist;
  if (label == "pedestrian") return AgentType::Pedestrian;
  if (label == "parkedVehicle" || label == "constructionZone" || label == "roadBoundary" ||
      label == "building" || label == "pillar" || label == "median")
    return AgentType::Static;
  return AgentType::Other;  // unknown, train, and labels of later format versions
}

Scene parse_commonroad(const std::string& path, std::string_view text) {
  return CommonRoadReader(path).read(text);
}

Scene read_commonroad(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, "", "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_commonroad(path, buffer.str());
}

}  // namespace prime::io
