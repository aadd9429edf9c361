#include "io/commonroad.h"

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using prime::testing::read_file;
using prime::testing::scratch_dir;
using prime::testing::write_file;

// ---- helpers shared by the recorded-data tests -------------------------------------------

std::vector<fs::path> ngsim_files(const fs::path& data) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(data / "commonroad" / "ngsim"))
    if (entry.path().extension() == ".xml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1))
    ++n;
  return n;
}

// Lanelet definitions, counted without the reader: start tags `<lanelet ...>` that carry an
// id (goal regions refer to lanelets with `<lanelet ref=...>` and do not count).
std::size_t count_lanelet_definitions(const std::string& text) {
  std::size_t n = 0;
  for (auto pos = text.find("<lanelet"); pos != std::string::npos;
       pos = text.find("<lanelet", pos + 1)) {
    const char next = text[pos + 8];
    if (next != ' ' && next != '\n' && next != '\t' && next != '\r') continue;  // <laneletType>
    const auto tag_end = text.find('>', pos);
    if (text.substr(pos, tag_end - pos).find(" id=") != std::string::npos) ++n;
  }
  return n;
}

std::size_t count_dynamic_obstacles(const std::string& text) {
  return count_of(text, "<dynamicObstacle ") + count_of(text, "<role>dynamic</role>");
}

bool contains(const std::vector<LaneId>& ids, LaneId id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

void expect_symmetric_topology(const LaneMap& map, const std::string& file) {
  for (const LaneSegment& lane : map.lanes()) {
    for (const LaneId s : lane.successors) {
      const LaneSegment* next = map.find(s);
      ASSERT_NE(next, nullptr) << file << ": lane " << lane.id << " successor " << s;
      EXPECT_TRUE(contains(next->predecessors, lane.id))
          << file << ": " << s << " is a successor of " << lane.id << " but not vice versa";
    }
    for (const LaneId p : lane.predecessors) {
      const LaneSegment* prev = map.find(p);
      ASSERT_NE(prev, nullptr) << file << ": lane " << lane.id << " predecessor " << p;
      EXPECT_TRUE(contains(prev->successors, lane.id))
          << file << ": " << p << " is a predecessor of " << lane.id << " but not vice versa";
    }
    for (const auto& neighbour : {lane.left_neighbour, lane.right_neighbour}) {
      if (neighbour) {
        EXPECT_NE(map.find(neighbour->id), nullptr)
            << file << ": lane " << lane.id << " neighbour " << neighbour->id;
      }
    }
  }
}

double distance_to(const Polyline& line, const Vec2& p) { return project_onto(line, p).distance; }

struct CenterlineCheck {
  std::size_t points = 0;
  std::size_t off_width = 0;  // distances to the bounds more than 3% off the local width
};

// Every centerline point lies inside the lane polygon (left bound, then the right bound
// reversed) or on its outline, about as far from one bound as from the other, and its
// distances to the two bounds add up to the local lane width there. That width is measured
// without the centerline: from the point's nearest point on each bound across to the other
// bound. Where a bound turns a sharp corner (right turns at Peachtree, lanelet 53832) the
// nearest points are not opposite each other and the sum exceeds that width by up to 25%,
// so each point gets a 30% margin and the tight 3% one must hold for 99% of all points.
void check_centerline_between_bounds(const LaneSegment& lane, const std::string& file,
                                     CenterlineCheck& tally) {
  ASSERT_TRUE(lane.centerline_from_boundaries);
  ASSERT_GE(lane.centerline.size(), 2u);
  EXPECT_LT((lane.centerline.front() -
             0.5 * (lane.left_boundary.front() + lane.right_boundary.front())).norm(), 1e-9);
  EXPECT_LT((lane.centerline.back() -
             0.5 * (lane.left_boundary.back() + lane.right_boundary.back())).norm(), 1e-9);
  Polyline outline = lane.left_boundary;
  outline.insert(outline.end(), lane.right_boundary.rbegin(), lane.right_boundary.rend());
  Polyline closed_outline = outline;
  closed_outline.push_back(outline.front());
  const auto left_arc = cumulative_arc_length(lane.left_boundary);
  const auto right_arc = cumulative_arc_length(lane.right_boundary);

  std::size_t bad = 0;
  std::string first_bad;
  for (std::size_t k = 0; k < lane.centerline.size(); ++k) {
    const Vec2& c = lane.centerline[k];
    const PolylineProjection to_left = project_onto(lane.left_boundary, c);
    const PolylineProjection to_right = project_onto(lane.right_boundary, c);
    const Vec2 left_foot = point_at(lane.left_boundary, left_arc, to_left.s);
    const Vec2 right_foot = point_at(lane.right_boundary, right_arc, to_right.s);
    const double width = 0.5 * (distance_to(lane.right_boundary, left_foot) +
                                distance_to(lane.left_boundary, right_foot));
    const double across = to_left.distance + to_right.distance;
    const bool inside = polygon_contains(outline, c) || distance_to(closed_outline, c) < 1e-6;
    const bool centred = std::abs(to_left.distance - to_right.distance) <= 0.05 + 0.15 * width;
    const bool spans_width = std::abs(across - width) <= 0.05 + 0.3 * width;
    const bool plausible_width = width < 15.0;
    ++tally.points;
    if (std::abs(across - width) > 0.05 + 0.03 * width) ++tally.off_width;
    if (!(inside && centred && spans_width && plausible_width) && bad++ == 0)
      first_bad = "point " + std::to_string(k) + " (" + std::to_string(c.x()) + ", " +
                  std::to_string(c.y()) + "): inside " + std::to_string(inside) + ", to left " +
                  std::to_string(to_left.distance) + " + to right " +
                  std::to_string(to_right.distance) + " vs width " + std::to_string(width);
  }
  EXPECT_EQ(bad, 0u) << file << ": lane " << lane.id << ": " << bad << " of "
                     << lane.centerline.size() << " centerline points off; first " << first_bad;
}

// ---- the recorded NGSIM scenarios ----------------------------------------------------------

TEST(CommonRoadNgsim, EveryFileLoadsWithItsLanesAndObstacles) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const auto files = ngsim_files(data);
  ASSERT_FALSE(files.empty());
  double total_ms = 0.0;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.filename().string());
    const std::string text = read_file(file);
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = read_commonroad(file.string());
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();

    EXPECT_EQ(scene.id, file.stem().string());
    EXPECT_EQ(scene.source.format, SourceFormat::CommonRoad);
    EXPECT_EQ(scene.source.path, file.string());
    EXPECT_DOUBLE_EQ(scene.dt, 0.1);
    // The version the file itself declares on its root element.
    const std::size_t version_at = text.find("commonRoadVersion=\"");
    ASSERT_NE(version_at, std::string::npos);
    const std::size_t version_begin = version_at + std::string("commonRoadVersion=\"").size();
    EXPECT_EQ(scene.metadata.at("commonroad_version"),
              text.substr(version_begin, text.find('"', version_begin) - version_begin));
    EXPECT_EQ(scene.metadata.at("benchmark_id"), file.stem().string());
    EXPECT_NE(scene.metadata.at("source").find("NGSIM"), std::string::npos);
    // Set-based ("S") scenarios also carry predicted occupancies: skipped, and said so.
    for (const std::string& warning : scene.warnings)
      EXPECT_NE(warning.find("predicted <occupancySet> ignored"), std::string::npos) << warning;
    EXPECT_EQ(scene.observed_steps, 0u);
    EXPECT_FALSE(scene.focal_track_id.has_value());
    EXPECT_TRUE(scene.timestamps_ns.empty());

    ASSERT_NE(scene.map, nullptr);
    EXPECT_EQ(scene.map->lanes().size(), count_lanelet_definitions(text));
    EXPECT_TRUE(scene.map->drivable_areas().empty());
    expect_symmetric_topology(*scene.map, file.filename().string());

    EXPECT_EQ(scene.tracks.size(), count_dynamic_obstacles(text));
    ASSERT_GE(scene.num_steps, 1u);  // an "S" scenario records one time step
    std::size_t last_valid = 0;
    for (const Track& track : scene.tracks) {
      ASSERT_EQ(track.steps(), scene.num_steps);
      ASSERT_EQ(track.position.size(), scene.num_steps);
      ASSERT_EQ(track.heading.size(), scene.num_steps);
      ASSERT_EQ(track.velocity.size(), scene.num_steps);
      EXPECT_GT(track.valid_count(), 0u) << track.id;
      EXPECT_EQ(track.type, AgentType::Vehicle);
      EXPECT_EQ(track.category, "car");
      EXPECT_TRUE(track.has_heading);
      EXPECT_TRUE(track.has_velocity);
      ASSERT_TRUE(track.size.has_value());
      EXPECT_GT(track.size->length, 1.0);
      EXPECT_GT(track.size->width, 0.5);
      last_valid = std::max(last_valid, *track.last_valid());
    }
    EXPECT_EQ(last_valid + 1, scene.num_steps);  // the time line ends with the last state
  }
  std::printf("loaded %zu CommonRoad files in %.1f ms\n", files.size(), total_ms);
}

TEST(CommonRoadNgsim, PeachtreeLanelet53758HasItsRecordedTopology) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Scene scene =
      read_commonroad((data / "commonroad" / "ngsim" / "USA_Peach-2_1_T-1.xml").string());
  EXPECT_NE(scene.metadata.at("tags").find("intersection"), std::string::npos);  // <scenarioTags>
  EXPECT_EQ(scene.metadata.at("location_geo_name_id"), "4179868");
  const LaneSegment* lane = scene.map->find(53758);
  ASSERT_NE(lane, nullptr);
  EXPECT_EQ(lane->successors, std::vector<LaneId>{53848});
  ASSERT_TRUE(lane->left_neighbour.has_value());
  EXPECT_EQ(lane->left_neighbour->id, 53762);
  EXPECT_EQ(lane->left_neighbour->direction, DrivingDirection::Opposite);
  ASSERT_TRUE(lane->right_neighbour.has_value());
  EXPECT_EQ(lane->right_neighbour->id, 53760);
  EXPECT_EQ(lane->right_neighbour->direction, DrivingDirection::Same);
  EXPECT_EQ(lane->type, LaneType::Vehicle);
  EXPECT_TRUE(lane->centerline_from_boundaries);
  ASSERT_EQ(lane->left_boundary.size(), 3u);
  EXPECT_DOUBLE_EQ(lane->left_boundary[0].x(), -18.07214227);
  EXPECT_DOUBLE_EQ(lane->left_boundary[0].y(), 106.78714038);
  EXPECT_DOUBLE_EQ(lane->right_boundary[2].x(), -19.8771);
  EXPECT_DOUBLE_EQ(lane->right_boundary[2].y(), 85.0012);
  // 53758 approaches the intersection (an incomingLanelet); 53848, its successor, crosses it
  // (successorsStraight of that incoming).
  EXPECT_FALSE(lane->is_intersection);
  const LaneSegment* crossing = scene.map->find(53848);
  ASSERT_NE(crossing, nullptr);
  EXPECT_TRUE(crossing->is_intersection);
  EXPECT_TRUE(contains(crossing->predecessors, 53758));
  const LaneSegment* right = scene.map->find(53760);
  ASSERT_NE(right, nullptr);
  EXPECT_EQ(right->successors, (std::vector<LaneId>{53850, 53874}));
}

TEST(CommonRoadNgsim, Reads2018bObstaclesAndLanelets) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Scene scene =
      read_commonroad((data / "commonroad" / "ngsim" / "USA_US101-3_3_T-1.xml").string());
  EXPECT_EQ(scene.metadata.at("commonroad_version"), "2018b");
  EXPECT_NE(scene.metadata.at("tags").find("interstate"), std::string::npos);
  const LaneSegment* lane = scene.map->find(31);
  ASSERT_NE(lane, nullptr);
  EXPECT_EQ(lane->successors, std::vector<LaneId>{29});
  ASSERT_TRUE(lane->right_neighbour.has_value());
  EXPECT_EQ(lane->right_neighbour->id, 33);
  EXPECT_EQ(lane->right_neighbour->direction, DrivingDirection::Same);
  EXPECT_EQ(lane->type, LaneType::Vehicle);
  EXPECT_TRUE(contains(scene.map->find(29)->predecessors, 31));

  const Track* track = scene.find_track("363");
  ASSERT_NE(track, nullptr);
  EXPECT_EQ(track->category, "car");
  ASSERT_TRUE(track->size.has_value());
  EXPECT_DOUBLE_EQ(track->size->length, 4.1148);
  EXPECT_DOUBLE_EQ(track->size->width, 2.4079);
  ASSERT_TRUE(track->valid[0] && track->valid[1]);
  EXPECT_DOUBLE_EQ(track->position[0].x(), 20.3796);
  EXPECT_DOUBLE_EQ(track->position[0].y(), -18.5216);
  EXPECT_DOUBLE_EQ(track->heading[0], -0.7727);
  EXPECT_NEAR(track->velocity[0].norm(), 10.6621, 1e-9);
  EXPECT_NEAR(track->velocity[0].x(), 10.6621 * std::cos(-0.7727), 1e-9);
  EXPECT_NEAR(track->velocity[0].y(), 10.6621 * std::sin(-0.7727), 1e-9);
  EXPECT_DOUBLE_EQ(track->position[1].x(), 21.1431);
  EXPECT_DOUBLE_EQ(track->heading[2], -0.7467);
}

TEST(CommonRoadNgsim, CenterlinesLieBetweenTheirBounds) {
  PRIME_REQUIRE_SHARED_DATA(data);
  std::size_t lanes = 0;
  CenterlineCheck tally;
  for (const fs::path& file : ngsim_files(data)) {
    const Scene scene = read_commonroad(file.string());
    for (const LaneSegment& lane : scene.map->lanes()) {
      check_centerline_between_bounds(lane, file.filename().string(), tally);
      ++lanes;
    }
  }
  EXPECT_GT(lanes, 600u);
  std::printf("%zu centerline points of %zu lanes: %zu (%.2f%%) more than 3%% off the local width\n",
              tally.points, lanes, tally.off_width,
              100.0 * static_cast<double>(tally.off_width) / static_cast<double>(tally.points));
  EXPECT_LE(tally.off_width, tally.points / 100);
}

// Tracks and map share one frame: vehicles sit on lane centerlines. As a control, the same
// positions moved 60 m sideways mostly miss the lanes, so the map does not cover everything.
TEST(CommonRoadNgsim, VehiclesDriveOnTheLanes) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Vec2 control_shift(60.0, -60.0);
  std::size_t total = 0, on_lane = 0, within_1m = 0, shifted_on_lane = 0;
  for (const fs::path& file : ngsim_files(data)) {
    const Scene scene = read_commonroad(file.string());
    std::size_t file_total = 0, file_on_lane = 0;
    for (const Track& track : scene.tracks) {
      if (!is_vehicle(track.type)) continue;
      for (std::size_t k = 0; k < track.steps(); ++k) {
        if (!track.valid[k]) continue;
        ++file_total;
        const auto hits = scene.map->lanes_within(track.position[k], 2.5);
        if (!hits.empty()) ++file_on_lane;
        if (!hits.empty() && hits.front().distance <= 1.0) ++within_1m;
        if (!scene.map->lanes_within(track.position[k] + control_shift, 2.5).empty())
          ++shifted_on_lane;
      }
    }
    std::printf("  %-26s %5zu vehicle positions, %5.1f%% within 2.5 m of a centerline\n",
                file.filename().string().c_str(), file_total,
                100.0 * static_cast<double>(file_on_lane) / static_cast<double>(file_total));
    total += file_total;
    on_lane += file_on_lane;
  }
  ASSERT_GT(total, 0u);
  const auto percent = [&](std::size_t n) { return 100.0 * static_cast<double>(n) / static_cast<double>(total); };
  std::printf("vehicle positions within 2.5 m of a lane centerline: %.1f%% of %zu (within 1 m: "
              "%.1f%%; control moved 60 m: %.1f%%)\n",
              percent(on_lane), total, percent(within_1m), percent(shifted_on_lane));
  EXPECT_GE(percent(on_lane), 75.0);
  EXPECT_LT(percent(shifted_on_lane), 50.0);
}

// ---- hand-written scenarios ----------------------------------------------------------------

std::string point_xml(double x, double y) {
  return "        <point>\n          <x>" + std::to_string(x) + "</x>\n          <y>" +
         std::to_string(y) + "</y>\n        </point>\n";
}

// A straight lanelet along +x from x = 0 to 20; its right bound at y = y_right.
std::string lanelet_xml(const std::string& id_attribute, double y_right,
                        const std::string& extra = "") {
  std::string s = "  <lanelet " + id_attribute + ">\n    <leftBound>\n";
  for (const double x : {0.0, 10.0, 20.0}) s += point_xml(x, y_right + 3.5);
  s += "    </leftBound>\n    <rightBound>\n";
  for (const double x : {0.0, 10.0, 20.0}) s += point_xml(x, y_right);
  return s + "    </rightBound>\n" + extra + "  </lanelet>\n";
}

struct StateSpec {
  long step;
  double x, y, heading, speed;
};

std::string state_xml(const std::string& tag, const StateSpec& s) {
  return "    <" + tag + ">\n      <position>\n        <point>\n          <x>" +
         std::to_string(s.x) + "</x>\n          <y>" + std::to_string(s.y) +
         "</y>\n        </point>\n      </position>\n      <orientation>\n        <exact>" +
         std::to_string(s.heading) + "</exact>\n      </orientation>\n      <time>\n" +
         "        <exact>" + std::to_string(s.step) + "</exact>\n      </time>\n" +
         "      <velocity>\n        <exact>" + std::to_string(s.speed) +
         "</exact>\n      </velocity>\n    </" + tag + ">\n";
}

// A 2020a <dynamicObstacle>: the first state is the initial one.
std::string dynamic_obstacle_xml(int id, const std::string& type,
                                 const std::vector<StateSpec>& states) {
  std::string s = "  <dynamicObstacle id=\"" + std::to_string(id) + "\">\n    <type>" + type +
                  "</type>\n    <shape>\n      <rectangle>\n        <length>4.5</length>\n"
                  "        <width>1.8</width>\n      </rectangle>\n    </shape>\n";
  s += state_xml("initialState", states.front());
  if (states.size() > 1) {
    s += "    <trajectory>\n";
    for (std::size_t i = 1; i < states.size(); ++i) s += state_xml("state", states[i]);
    s += "    </trajectory>\n";
  }
  return s + "  </dynamicObstacle>\n";
}

const char* const kRoot2020a =
    "<commonRoad benchmarkID=\"TEST_Tiny-1\" commonRoadVersion=\"2020a\" timeStepSize=\"0.1\" "
    "author=\"tester\" date=\"2024-01-01\" source=\"hand-written\">";

std::string scenario_xml(const std::string& body, const std::string& root_start = kRoot2020a) {
  return "<?xml version=\"1.0\" ?>\n" + root_start + "\n" + body + "</commonRoad>\n";
}

// Two lanelets in a row (1 -> 2) beside a third, one car over steps 0..3.
std::string valid_body() {
  return lanelet_xml("id=\"1\"", 0.0,
                     "    <successor ref=\"2\"/>\n"
                     "    <adjacentLeft ref=\"3\" drivingDir=\"opposite\"/>\n"
                     "    <laneletType>urban</laneletType>\n") +
         lanelet_xml("id=\"2\"", 0.0, "    <predecessor ref=\"1\"/>\n") +
         lanelet_xml("id=\"3\"", 3.5, "    <adjacentLeft ref=\"1\" drivingDir=\"opposite\"/>\n") +
         dynamic_obstacle_xml(
             7, "car", {{0, 1.0, 1.75, 0.0, 10.0}, {1, 2.0, 1.75, 0.0, 10.0}, {3, 4.0, 1.8, 0.1, 9.5}});
}

// 1-based line of the first occurrence of `needle` in `text`.
std::size_t line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// 1-based line of the last occurrence of `needle` in `text`.
std::size_t line_of_last(const std::string& text, const std::string& needle) {
  const auto pos = text.rfind(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

fs::path write_scenario(const std::string& name, const std::string& text) {
  const fs::path file = scratch_dir("commonroad_" + name) / (name + ".xml");
  write_file(file, text);
  return file;
}

// The ReadError reading `file` throws; checks it names the file and `line`.
ReadError expect_read_error(const fs::path& file, std::size_t line) {
  try {
    read_commonroad(file.string());
    ADD_FAILURE() << "expected a ReadError from " << file;
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file(), file.string());
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("line " + std::to_string(line)), std::string::npos)
        << "expected line " << line << " in: " << message;
    return e;
  }
  return ReadError("", "", "");
}

void expect_mentions(const ReadError& e, const std::string& part) {
  EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
      << "'" << e.what() << "' lacks '" << part << "'";
}

TEST(CommonRoadTiny, ReadsAValidScenario) {
  const std::string text = scenario_xml(valid_body());
  const Scene scene = read_commonroad(write_scenario("valid", text).string());
  EXPECT_EQ(scene.id, "TEST_Tiny-1");
  EXPECT_DOUBLE_EQ(scene.dt, 0.1);
  EXPECT_EQ(scene.metadata.at("author"), "tester");
  EXPECT_EQ(scene.metadata.at("date"), "2024-01-01");
  EXPECT_EQ(scene.metadata.at("source"), "hand-written");
  EXPECT_TRUE(scene.warnings.empty());

  ASSERT_EQ(scene.map->lanes().size(), 3u);
  const LaneSegment& one = *scene.map->find(1);
  EXPECT_EQ(one.successors, std::vector<LaneId>{2});
  EXPECT_EQ(one.left_neighbour->id, 3);
  EXPECT_EQ(one.left_neighbour->direction, DrivingDirection::Opposite);
  EXPECT_FALSE(one.right_neighbour.has_value());
  ASSERT_FALSE(one.centerline.empty());
  for (const Vec2& c : one.centerline) EXPECT_NEAR(c.y(), 1.75, 1e-9);
  EXPECT_NEAR(one.centerline.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(one.centerline.back().x(), 20.0, 1e-9);
  EXPECT_EQ(one.left_boundary.size(), 3u);
  EXPECT_TRUE(scene.map->drivable_areas().empty());

  EXPECT_EQ(scene.num_steps, 4u);
  ASSERT_EQ(scene.tracks.size(), 1u);
  const Track& car = scene.tracks[0];
  EXPECT_EQ(car.id, "7");
  EXPECT_EQ(car.type, AgentType::Vehicle);
  EXPECT_EQ(car.role, TrackRole::Unscored);
  EXPECT_EQ(car.valid, (std::vector<std::uint8_t>{1, 1, 0, 1}));
  EXPECT_DOUBLE_EQ(car.position[3].x(), 4.0);
  EXPECT_DOUBLE_EQ(car.heading[3], 0.1);
  EXPECT_NEAR(car.velocity[3].x(), 9.5 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(car.velocity[3].y(), 9.5 * std::sin(0.1), 1e-12);
  EXPECT_EQ(car.size->length, 4.5);
  EXPECT_EQ(car.size->width, 1.8);
}

TEST(CommonRoadTiny, SceneIdFallsBackToTheFileStem) {
  const std::string text = scenario_xml(
      valid_body(), "<commonRoad commonRoadVersion=\"2020a\" timeStepSize=\"0.04\">");
  const Scene scene = read_commonroad(write_scenario("no_benchmark", text).string());
  EXPECT_EQ(scene.id, "no_benchmark");
  EXPECT_DOUBLE_EQ(scene.dt, 0.04);
}

TEST(CommonRoadTiny, LaneletReferencesInsidePlanningProblemsAreNotLanes) {
  const std::string body = valid_body() +
                           "  <planningProblem id=\"100\">\n"
                           "    <initialState>\n      <position>\n" +
                           point_xml(0, 0) +
                           "      </position>\n      <time><exact>0</exact></time>\n"
                           "    </initialState>\n"
                           "    <goalState>\n      <position>\n"
                           "        <lanelet ref=\"2\"/>\n"
                           "      </position>\n"
                           "      <time><intervalStart>10</intervalStart>"
                           "<intervalEnd>20</intervalEnd></time>\n"
                           "    </goalState>\n  </planningProblem>\n";
  const Scene scene = read_commonroad(write_scenario("planning", scenario_xml(body)).string());
  EXPECT_EQ(scene.map->lanes().size(), 3u);
  EXPECT_EQ(scene.tracks.size(), 1u);
  EXPECT_EQ(scene.num_steps, 4u);  // the goal's time interval is not an obstacle state
}

TEST(CommonRoadTiny, MapsLaneTypesAndIntersections) {
  const std::string body =
      lanelet_xml("id=\"1\"", 0.0, "    <laneletType>urban</laneletType>\n    <laneletType>busLane</laneletType>\n") +
      lanelet_xml("id=\"2\"", 4.0, "    <laneletType>bicycleLane</laneletType>\n") +
      lanelet_xml("id=\"3\"", 8.0, "    <laneletType>sidewalk</laneletType>\n") +
      lanelet_xml("id=\"4\"", 12.0, "    <laneletType>intersection</laneletType>\n") +
      lanelet_xml("id=\"5\"", 16.0, "    <laneletType>interstate</laneletType>\n") +
      lanelet_xml("id=\"6\"", 20.0, "    <laneletType>crosswalk</laneletType>\n") +
      lanelet_xml("id=\"7\"", 24.0) +
      "  <intersection id=\"50\">\n    <incoming id=\"51\">\n"
      "      <incomingLanelet ref=\"5\"/>\n      <successorsStraight ref=\"7\"/>\n"
      "    </incoming>\n  </intersection>\n";
  const Scene scene = read_commonroad(write_scenario("types", scenario_xml(body)).string());
  const LaneMap& map = *scene.map;
  EXPECT_EQ(map.find(1)->type, LaneType::Bus);
  EXPECT_EQ(map.find(2)->type, LaneType::Bike);
  EXPECT_EQ(map.find(3)->type, LaneType::Pedestrian);
  EXPECT_EQ(map.find(4)->type, LaneType::Vehicle);
  EXPECT_EQ(map.find(5)->type, LaneType::Vehicle);
  EXPECT_EQ(map.find(6)->type, LaneType::Pedestrian);
  EXPECT_EQ(map.find(7)->type, LaneType::Vehicle);  // no laneletType, as in 2018b
  EXPECT_TRUE(map.find(4)->is_intersection);
  EXPECT_FALSE(map.find(5)->is_intersection);  // the approach
  EXPECT_TRUE(map.find(7)->is_intersection);   // the way across
  EXPECT_FALSE(map.find(1)->is_intersection);
  EXPECT_TRUE(scene.tracks.empty());
  EXPECT_EQ(scene.num_steps, 0u);
}

TEST(CommonRoadTiny, MapsObstacleTypesAndKeepsStaticObstaclesForTheWholeScene) {
  const std::string body =
      lanelet_xml("id=\"1\"", 0.0) +
      dynamic_obstacle_xml(10, "bus", {{0, 1, 1, 0, 5}, {5, 6, 1, 0, 5}}) +
      dynamic_obstacle_xml(11, "motorcycle", {{2, 1, 1, 0, 5}}) +
      dynamic_obstacle_xml(12, "bicycle", {{2, 1, 1, 0, 5}}) +
      dynamic_obstacle_xml(13, "pedestrian", {{2, 1, 1, 0, 1}}) +
      dynamic_obstacle_xml(14, "priorityVehicle", {{2, 1, 1, 0, 5}}) +
      dynamic_obstacle_xml(15, "parkedVehicle", {{2, 1, 1, 0, 0}}) +
      dynamic_obstacle_xml(16, "unknown", {{2, 1, 1, 0, 0}}) +
      "  <staticObstacle id=\"20\">\n    <type>parkedVehicle</type>\n"
      "    <shape>\n      <circle>\n        <radius>1.5</radius>\n      </circle>\n    </shape>\n" +
      state_xml("initialState", {0, 3.0, -2.0, 1.0, 0.0}) + "  </staticObstacle>\n";
  const Scene scene = read_commonroad(write_scenario("obstacles", scenario_xml(body)).string());
  ASSERT_EQ(scene.tracks.size(), 8u);
  EXPECT_EQ(scene.num_steps, 6u);
  EXPECT_EQ(scene.find_track("10")->type, AgentType::Bus);
  EXPECT_EQ(scene.find_track("11")->type, AgentType::Motorcyclist);
  EXPECT_EQ(scene.find_track("12")->type, AgentType::Cyclist);
  EXPECT_EQ(scene.find_track("13")->type, AgentType::Pedestrian);
  EXPECT_EQ(scene.find_track("14")->type, AgentType::Vehicle);
  EXPECT_EQ(scene.find_track("15")->type, AgentType::Static);
  EXPECT_EQ(scene.find_track("16")->type, AgentType::Other);
  EXPECT_EQ(scene.find_track("14")->category, "priorityVehicle");
  const Track& parked = *scene.find_track("20");
  EXPECT_EQ(parked.type, AgentType::Static);
  EXPECT_EQ(parked.category, "parkedVehicle");
  EXPECT_EQ(parked.valid_count(), 6u);
  EXPECT_DOUBLE_EQ(parked.position[5].x(), 3.0);
  EXPECT_DOUBLE_EQ(parked.position[5].y(), -2.0);
  EXPECT_DOUBLE_EQ(parked.heading[5], 1.0);
  EXPECT_EQ(parked.velocity[5], Vec2::Zero());
  EXPECT_DOUBLE_EQ(parked.size->length, 3.0);
}

TEST(CommonRoadTiny, Reads2018bObstacleRoles) {
  std::string dynamic_obstacle = dynamic_obstacle_xml(30, "car", {{0, 1, 1, 0, 5}, {2, 3, 1, 0, 5}});
  dynamic_obstacle.replace(dynamic_obstacle.find("<dynamicObstacle id=\"30\">"),
                           std::string("<dynamicObstacle id=\"30\">").size(),
                           "<obstacle id=\"30\">\n    <role>dynamic</role>");
  dynamic_obstacle.replace(dynamic_obstacle.find("</dynamicObstacle>"),
                           std::string("</dynamicObstacle>").size(), "</obstacle>");
  std::string static_obstacle = dynamic_obstacle_xml(31, "parkedVehicle", {{0, 5, 5, 0, 0}});
  static_obstacle.replace(static_obstacle.find("<dynamicObstacle id=\"31\">"),
                          std::string("<dynamicObstacle id=\"31\">").size(),
                          "<obstacle id=\"31\">\n    <role>static</role>");
  static_obstacle.replace(static_obstacle.find("</dynamicObstacle>"),
                          std::string("</dynamicObstacle>").size(), "</obstacle>");
  const std::string text = scenario_xml(
      lanelet_xml("id=\"1\"", 0.0) + dynamic_obstacle + static_obstacle,
      "<commonRoad timeStepSize=\"0.1\" commonRoadVersion=\"2018b\" benchmarkID=\"OLD-1\" "
      "tags=\"interstate\">");
  const Scene scene = read_commonroad(write_scenario("roles", text).string());
  EXPECT_EQ(scene.metadata.at("commonroad_version"), "2018b");
  EXPECT_EQ(scene.metadata.at("tags"), "interstate");
  ASSERT_EQ(scene.tracks.size(), 2u);
  EXPECT_EQ(scene.num_steps, 3u);
  EXPECT_EQ(scene.find_track("30")->type, AgentType::Vehicle);
  EXPECT_EQ(scene.find_track("30")->valid, (std::vector<std::uint8_t>{1, 0, 1}));
  EXPECT_EQ(scene.find_track("31")->type, AgentType::Static);
  EXPECT_EQ(scene.find_track("31")->valid_count(), 3u);
}

TEST(CommonRoadTiny, TruncatedFile) {
  const std::string full = scenario_xml(valid_body());
  // Ends inside the first trajectory state, between two elements.
  const auto position = full.find("<position>", full.find("<trajectory>"));
  const std::string text = full.substr(0, position + std::string("<position>\n").size());
  const auto last_line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  const ReadError e = expect_read_error(write_scenario("truncated", text), last_line);
  expect_mentions(e, "unexpected end of file");
  expect_mentions(e, "<commonRoad> from line 2");
}

TEST(CommonRoadTiny, NonNumericCoordinate) {
  std::string text = scenario_xml(valid_body());
  const auto second_lanelet = text.find("<lanelet id=\"2\"");
  const auto x = text.find("<x>10.000000</x>", second_lanelet);
  text.replace(x, std::string("<x>10.000000</x>").size(), "<x>ten</x>");
  const ReadError e = expect_read_error(write_scenario("non_numeric", text), line_of(text, "<x>ten"));
  expect_mentions(e, "<x> at line");
  expect_mentions(e, "expected a finite number, found 'ten'");
}

TEST(CommonRoadTiny, NanAndInfiniteCoordinates) {
  for (const std::string bad : {"nan", "NaN", "inf", "-Infinity", "1e999"}) {
    std::string text = scenario_xml(valid_body());
    const auto y = text.find("<y>1.750000</y>", text.find("<dynamicObstacle"));
    text.replace(y, std::string("<y>1.750000</y>").size(), "<y>" + bad + "</y>");
    const ReadError e =
        expect_read_error(write_scenario("nan", text), line_of(text, "<y>" + bad + "</y>"));
    expect_mentions(e, "finite number");
  }
}

TEST(CommonRoadTiny, LaneletWithEmptyLeftBound) {
  std::string lanelet = lanelet_xml("id=\"5\"", 0.0);
  const auto begin = lanelet.find("<leftBound>") + std::string("<leftBound>").size();
  lanelet.erase(begin, lanelet.find("</leftBound>") - begin);
  lanelet.insert(begin, "\n    ");
  const std::string text = scenario_xml(valid_body() + lanelet);
  const ReadError e =
      expect_read_error(write_scenario("empty_bound", text), line_of_last(text, "<leftBound>"));
  expect_mentions(e, "at least 2 <point>");
  expect_mentions(e, "<lanelet id=\"5\">");
  expect_mentions(e, "found 0");
}

TEST(CommonRoadTiny, LaneletWithOnePointRightBound) {
  std::string lanelet = lanelet_xml("id=\"5\"", 0.0);
  const auto right = lanelet.find("<rightBound>");
  const auto first_point_end = lanelet.find("</point>", right) + std::string("</point>\n").size();
  lanelet.erase(first_point_end, lanelet.find("    </rightBound>") - first_point_end);
  const std::string text = scenario_xml(valid_body() + lanelet);
  const ReadError e =
      expect_read_error(write_scenario("short_bound", text), line_of_last(text, "<rightBound>"));
  expect_mentions(e, "found 1");
}

TEST(CommonRoadTiny, DanglingSuccessorIsDroppedWithAWarning) {
  const std::string body = lanelet_xml("id=\"1\"", 0.0,
                                       "    <successor ref=\"2\"/>\n    <successor ref=\"99\"/>\n"
                                       "    <adjacentRight ref=\"98\" drivingDir=\"same\"/>\n") +
                           lanelet_xml("id=\"2\"", 0.0, "    <predecessor ref=\"1\"/>\n");
  const std::string text = scenario_xml(body);
  const fs::path file = write_scenario("dangling", text);
  const Scene scene = read_commonroad(file.string());
  const LaneSegment& lane = *scene.map->find(1);
  EXPECT_EQ(lane.successors, std::vector<LaneId>{2});
  EXPECT_FALSE(lane.right_neighbour.has_value());
  EXPECT_TRUE(scene.map->dangling_references().empty());
  ASSERT_EQ(scene.warnings.size(), 2u);
  const std::string lanelet_at =
      "<lanelet id=\"1\"> at line " + std::to_string(line_of(text, "<lanelet id=\"1\"")) + ": ";
  EXPECT_EQ(scene.warnings[0], file.string() + ": " + lanelet_at +
                                   "successor 99 is not a lanelet in this file; reference dropped");
  EXPECT_EQ(scene.warnings[1], file.string() + ": " + lanelet_at +
                                   "adjacentRight 98 is not a lanelet in this file; reference dropped");
}

TEST(CommonRoadTiny, CompletesOneDirectionalLinksWithOneWarning) {
  const std::string body = lanelet_xml("id=\"1\"", 0.0, "    <successor ref=\"2\"/>\n") +
                           lanelet_xml("id=\"2\"", 0.0, "    <successor ref=\"3\"/>\n") +
                           lanelet_xml("id=\"3\"", 0.0, "    <predecessor ref=\"2\"/>\n") +
                           lanelet_xml("id=\"4\"", 0.0, "    <predecessor ref=\"3\"/>\n");
  const Scene scene = read_commonroad(write_scenario("one_way", scenario_xml(body)).string());
  expect_symmetric_topology(*scene.map, "one_way.xml");
  EXPECT_EQ(scene.map->find(2)->predecessors, std::vector<LaneId>{1});
  EXPECT_EQ(scene.map->find(3)->successors, std::vector<LaneId>{4});
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_NE(scene.warnings[0].find("completed 2 one-directional successor/predecessor links"),
            std::string::npos)
      << scene.warnings[0];
}

TEST(CommonRoadTiny, WrongRootElement) {
  const std::string text = "<?xml version=\"1.0\"?>\n<scenario timeStepSize=\"0.1\">\n</scenario>\n";
  const ReadError e = expect_read_error(write_scenario("wrong_root", text), 2);
  expect_mentions(e, "expected root element <commonRoad>, found <scenario>");
}

TEST(CommonRoadTiny, MalformedXmlIsAReadError) {
  std::string text = scenario_xml(valid_body());
  text.replace(text.find("</lanelet>"), std::string("</lanelet>").size(), "</lanelot>");
  const ReadError e = expect_read_error(write_scenario("mismatch", text), line_of(text, "</lanelot>"));
  expect_mentions(e, "found </lanelot>");
}

TEST(CommonRoadTiny, MissingOrInvalidTimeStepSize) {
  for (const std::string attributes : {"", "timeStepSize=\"0\"", "timeStepSize=\"-0.1\"",
                                       "timeStepSize=\"nan\"", "timeStepSize=\"fast\""}) {
    const std::string text =
        scenario_xml(valid_body(), "<commonRoad commonRoadVersion=\"2020a\" " + attributes + ">");
    const ReadError e = expect_read_error(write_scenario("dt", text), 2);
    expect_mentions(e, "<commonRoad> at line 2");
    expect_mentions(e, "timeStepSize");
  }
}

TEST(CommonRoadTiny, MissingOrNonIntegerLaneletId) {
  for (const std::string id : {"", "id=\"abc\""}) {
    const std::string text = scenario_xml(valid_body() + lanelet_xml(id, 10.0));
    const std::size_t line = line_of(text, "<lanelet " + id + ">");
    const ReadError e = expect_read_error(write_scenario("no_id", text), line);
    expect_mentions(e, "id attribute");
  }
}

TEST(CommonRoadTiny, DuplicateLaneletId) {
  const std::string text = scenario_xml(valid_body() + lanelet_xml("id=\"2\"", 10.0));
  const auto second = text.find("<lanelet id=\"2\"", text.find("<lanelet id=\"2\"") + 1);
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(second), '\n'));
  const ReadError e = expect_read_error(write_scenario("duplicate_lanelet", text), line);
  expect_mentions(e, "<lanelet id=\"2\"> at line " + std::to_string(line));
  expect_mentions(e, "first at line " + std::to_string(line_of(text, "<lanelet id=\"2\"")));
}

TEST(CommonRoadTiny, DuplicateTimeStepInOneObstacle) {
  const std::string text = scenario_xml(
      lanelet_xml("id=\"1\"", 0.0) +
      dynamic_obstacle_xml(8, "car", {{0, 1, 1, 0, 5}, {1, 2, 1, 0, 5}, {1, 3, 1, 0, 5}}));
  const auto second_state = text.find("<state>", text.find("<state>") + 1);
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(
                                   text.begin(), text.begin() + static_cast<long>(second_state), '\n'));
  const ReadError e = expect_read_error(write_scenario("duplicate_step", text), line);
  expect_mentions(e, "step 1 again in <dynamicObstacle id=\"8\">");
}

// Every track spans the time line from step 0 (io/dense_timeline.h): 30 obstacles seen once
// each, 3400 steps apart, would take 30 x 98601 entries. The error names the first state
// after the largest hole instead of allocating them.
TEST(CommonRoadTiny, ASparseTimeLineIsAnErrorNotGigabytesOfTracks) {
  std::string body = lanelet_xml("id=\"1\"", 0.0);
  for (int i = 0; i < 30; ++i) body += dynamic_obstacle_xml(8 + i, "car", {{3400L * i, 1, 1, 0, 5}});
  const std::string text = scenario_xml(body);
  const auto second = text.find("<initialState>", text.find("<dynamicObstacle id=\"9\">"));
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(second), '\n'));
  const ReadError e = expect_read_error(write_scenario("sparse_time_line", text), line);
  expect_mentions(e, "30 tracks over 98601 steps");
  expect_mentions(e, "largest hole 3400 steps up to step 3400");
}

TEST(CommonRoadTiny, NegativeTimeStep) {
  const std::string text = scenario_xml(
      lanelet_xml("id=\"1\"", 0.0) + dynamic_obstacle_xml(8, "car", {{0, 1, 1, 0, 5}, {-3, 2, 1, 0, 5}}));
  const ReadError e = expect_read_error(write_scenario("negative_step", text),
                                        line_of(text, "<exact>-3</exact>"));
  expect_mentions(e, "expected a time step >= 0, found -3");
}

TEST(CommonRoadTiny, DuplicateObstacleId) {
  const std::string text =
      scenario_xml(valid_body() + dynamic_obstacle_xml(7, "car", {{0, 1, 1, 0, 5}}));
  const auto second = text.find("<dynamicObstacle id=\"7\"", text.find("<dynamicObstacle id=\"7\"") + 1);
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(second), '\n'));
  const ReadError e = expect_read_error(write_scenario("duplicate_obstacle", text), line);
  expect_mentions(e, "unique obstacle id");
}

TEST(CommonRoadTiny, ShapedStatePositionIsRejected) {
  std::string text = scenario_xml(valid_body());
  const auto trajectory = text.find("<trajectory>");
  const auto point_begin = text.find("<point>", trajectory);
  const auto point_end = text.find("</point>", point_begin) + std::string("</point>").size();
  text.replace(point_begin, point_end - point_begin,
               "<circle><radius>1</radius><center><x>2</x><y>1.75</y></center></circle>");
  const std::size_t line = line_of(text, "<circle>") - 1;  // its <position>
  const ReadError e = expect_read_error(write_scenario("shaped_position", text), line);
  expect_mentions(e, "<position> at line " + std::to_string(line));
  expect_mentions(e, "expected a <point> position");
}

TEST(CommonRoadTiny, UnknownDrivingDirectionIsRejected) {
  std::string text = scenario_xml(valid_body());
  const auto dir = text.find("drivingDir=\"opposite\"");
  text.replace(dir, std::string("drivingDir=\"opposite\"").size(), "drivingDir=\"sideways\"");
  const ReadError e = expect_read_error(write_scenario("driving_dir", text),
                                        line_of(text, "drivingDir=\"sideways\""));
  expect_mentions(e, "\"same\" or \"opposite\"");
}

TEST(CommonRoadTiny, MissingFileIsAReadError) {
  const fs::path missing = scratch_dir("commonroad_missing") / "absent.xml";
  try {
    read_commonroad(missing.string());
    ADD_FAILURE() << "expected a ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file(), missing.string());
    expect_mentions(e, "cannot open file");
  }
}

}  // namespace
}  // namespace prime::io
