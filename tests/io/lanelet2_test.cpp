// Lanelet2 OSM maps (INTERACTION): the projection Lanelet2 uses, lanelets to lanes, the
// topology its routing graph derives, and bad input named by file, line and element.
#include "io/lanelet2.h"

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <cmath>
#include <filesystem>
#include <random>
#include <unordered_map>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using prime::testing::scratch_dir;
using prime::testing::write_file;

std::vector<fs::path> maps_with_twins(const fs::path& data) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(data / "interaction" / "maps"))
    if (e.path().extension() == ".osm" && fs::exists(fs::path(e.path()).replace_extension(".osm_xy")))
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(UtmProjector, OriginMapsToZeroAndZone31HoldsLongitudeZero) {
  const UtmProjector projector(0.0, 0.0);
  EXPECT_EQ(projector.zone(), 31);
  const Vec2 origin = projector.forward(0.0, 0.0);
  EXPECT_NEAR(origin.x(), 0.0, 1e-9);
  EXPECT_NEAR(origin.y(), 0.0, 1e-9);
  // One arc-second north of the equator is about 30.7 m along the meridian, east is +x.
  const Vec2 north = projector.forward(1.0 / 3600.0, 0.0);
  EXPECT_NEAR(north.y(), 30.7, 0.1);
  EXPECT_GT(projector.forward(0.0, 1e-4).x(), 0.0);
  // South of the equator northing goes negative, as in Lanelet2 (no false northing).
  EXPECT_LT(projector.forward(-1e-4, 0.0).y(), 0.0);
}

// Every node of every .osm with an .osm_xy twin projects onto the twin's x/y to 1 cm.
TEST(Lanelet2Projection, EveryNodeMatchesItsMetricTwinToACentimetre) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const auto maps = maps_with_twins(data);
  ASSERT_FALSE(maps.empty());
  const UtmProjector projector(0.0, 0.0);
  for (const fs::path& osm : maps) {
    SCOPED_TRACE(osm.filename().string());
    pugi::xml_document geo, metric;
    ASSERT_TRUE(geo.load_file(osm.c_str()));
    ASSERT_TRUE(metric.load_file(fs::path(osm).replace_extension(".osm_xy").c_str()));
    std::unordered_map<long long, Vec2> twin;
    for (const pugi::xml_node n : metric.document_element().children("node"))
      twin[n.attribute("id").as_llong()] = Vec2(n.attribute("x").as_double(), n.attribute("y").as_double());
    double worst = 0.0;
    std::size_t nodes = 0;
    for (const pugi::xml_node n : geo.document_element().children("node")) {
      const auto it = twin.find(n.attribute("id").as_llong());
      ASSERT_NE(it, twin.end()) << n.attribute("id").value();
      const Vec2 p = projector.forward(n.attribute("lat").as_double(), n.attribute("lon").as_double());
      worst = std::max(worst, (p - it->second).norm());
      ++nodes;
    }
    EXPECT_GT(nodes, 0u);
    EXPECT_LT(worst, 0.01);
  }
}

// The projected map and its metric twin give the same lanes.
TEST(Lanelet2Map, OsmAndOsmXyReadToTheSameLanes) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const fs::path osm = data / "interaction" / "maps" / "DR_USA_Intersection_EP0.osm";
  const Lanelet2Map a = read_lanelet2_map(osm.string());
  const Lanelet2Map b = read_lanelet2_map(fs::path(osm).replace_extension(".osm_xy").string());
  ASSERT_EQ(a.map->lanes().size(), b.map->lanes().size());
  for (const LaneSegment& lane : a.map->lanes()) {
    const LaneSegment* twin = b.map->find(lane.id);
    ASSERT_NE(twin, nullptr);
    ASSERT_EQ(lane.centerline.size(), twin->centerline.size());
    for (std::size_t i = 0; i < lane.centerline.size(); ++i)
      EXPECT_LT((lane.centerline[i] - twin->centerline[i]).norm(), 0.01);
    EXPECT_EQ(lane.successors, twin->successors);
  }
}

// Every map of the data set: lanes with centerlines between their bounds, successors that
// continue where their predecessor ends, neighbours sharing the bound between them.
TEST(Lanelet2Map, EveryInteractionMapReadsToAConnectedLaneGraph) {
  PRIME_REQUIRE_SHARED_DATA(data);
  std::size_t maps = 0;
  for (const auto& e : fs::directory_iterator(data / "interaction" / "maps")) {
    if (e.path().extension() != ".osm") continue;
    SCOPED_TRACE(e.path().filename().string());
    ++maps;
    const Lanelet2Map m = read_lanelet2_map(e.path().string());
    ASSERT_FALSE(m.map->lanes().empty());
    EXPECT_TRUE(m.map->dangling_references().empty());
    EXPECT_FALSE(m.map->drivable_areas().empty());
    std::size_t with_successor = 0, left_of_travel = 0, road_lanes = 0, on_surface = 0;
    for (const LaneSegment& lane : m.map->lanes()) {
      ASSERT_GE(lane.centerline.size(), 2u);
      // Direction from the bounds: the left bound lies left of the direction of travel.
      const std::size_t mid = lane.centerline.size() / 2;
      const Vec2 tangent = lane.centerline[std::min(mid + 1, lane.centerline.size() - 1)] - lane.centerline[mid - 1];
      const Vec2 across = lane.left_boundary[lane.left_boundary.size() / 2] - lane.right_boundary[lane.right_boundary.size() / 2];
      left_of_travel += tangent.x() * across.y() - tangent.y() * across.x() > 0.0;
      for (const LaneId s : lane.successors) {
        const LaneSegment* next = m.map->find(s);
        ASSERT_NE(next, nullptr);
        EXPECT_LT((lane.left_boundary.back() - next->left_boundary.front()).norm(), 1e-9);
        EXPECT_LT((lane.centerline.back() - next->centerline.front()).norm(), 1e-6);
        EXPECT_NE(std::find(next->predecessors.begin(), next->predecessors.end(), lane.id), next->predecessors.end());
      }
      with_successor += !lane.successors.empty();
      if (lane.left_neighbour && lane.left_neighbour->direction == DrivingDirection::Same) {
        const LaneSegment* left = m.map->find(lane.left_neighbour->id);
        ASSERT_NE(left, nullptr);
        EXPECT_EQ(left->right_boundary, lane.left_boundary) << lane.id;
      }
      if (lane.type == LaneType::Vehicle) {
        ++road_lanes;
        on_surface += m.map->on_drivable_area(lane.centerline[lane.centerline.size() / 2]);
      }
    }
    EXPECT_GT(with_successor, 0u);
    // Lanelet polygons that fold over themselves (a few sharp corners) miss their midpoint.
    EXPECT_GT(static_cast<double>(on_surface), 0.95 * static_cast<double>(road_lanes));
    EXPECT_GT(static_cast<double>(left_of_travel), 0.95 * static_cast<double>(m.map->lanes().size()));
  }
  EXPECT_GE(maps, 2u);
}

TEST(Lanelet2Map, KeepsRegulatoryElementsAndSpeedLimits) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const Lanelet2Map m = read_lanelet2_map((data / "interaction" / "maps" / "DR_DEU_Merging_MT.osm").string());
  bool speed_limit = false;
  for (const RegulatoryElement& r : m.map->regulatory_elements()) {
    if (r.subtype != "speed_limit") continue;
    speed_limit = true;
    for (const LaneId id : r.lanes) {
      ASSERT_TRUE(m.map->find(id)->speed_limit_mps.has_value());
      EXPECT_NEAR(*m.map->find(id)->speed_limit_mps, 50.0 / 3.6, 1e-9);
    }
  }
  EXPECT_TRUE(speed_limit);
  const Lanelet2Map ep0 = read_lanelet2_map((data / "interaction" / "maps" / "DR_USA_Intersection_EP0.osm").string());
  bool stop_lines = false;
  for (const RegulatoryElement& r : ep0.map->regulatory_elements())
    stop_lines = stop_lines || (r.subtype == "all_way_stop" && !r.lines.empty() && !r.lanes.empty());
  EXPECT_TRUE(stop_lines);
}

TEST(Lanelet2Speed, ParsesTheUnitsLanelet2Uses) {
  EXPECT_NEAR(*lanelet2_speed_mps("50"), 50 / 3.6, 1e-12);
  EXPECT_NEAR(*lanelet2_speed_mps("50kmh"), 50 / 3.6, 1e-12);
  EXPECT_NEAR(*lanelet2_speed_mps("30 km/h"), 30 / 3.6, 1e-12);
  EXPECT_NEAR(*lanelet2_speed_mps("25mph"), 25 * 0.44704, 1e-12);
  EXPECT_FALSE(lanelet2_speed_mps("fast"));
  EXPECT_FALSE(lanelet2_speed_mps("50 furlongs"));
}

// ---- a hand-written map: two lanelets in a row, a third beside them --------------------

// Nodes on a 10 m grid: row 0 is y = 0 (right edge), row 1 y = 3.5, row 2 y = 7.
std::string tiny_map(const std::string& extra_relations = "", bool reverse_right_of_first = false) {
  std::string s = "<?xml version=\"1.0\"?>\n<osm_xy>\n";
  int id = 1;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col, ++id)
      s += "  <node id=\"" + std::to_string(id) + "\" x=\"" + std::to_string(col * 10) + "\" y=\"" +
           std::to_string(row * 3.5) + "\" />\n";
  const auto way = [&](int wid, std::vector<int> nodes) {
    std::string w = "  <way id=\"" + std::to_string(wid) + "\">\n";
    for (int n : nodes) w += "    <nd ref=\"" + std::to_string(n) + "\" />\n";
    return w + "    <tag k=\"type\" v=\"line_thin\" />\n  </way>\n";
  };
  s += reverse_right_of_first ? way(100, {2, 1}) : way(100, {1, 2});  // right of lanelet 1
  s += way(101, {4, 5});   // left of 1 = right of 3
  s += way(102, {2, 3});   // right of 2
  s += way(103, {5, 6});   // left of 2
  s += way(104, {7, 8});   // left of 3
  const auto lanelet = [](int rid, int left, int right, const std::string& tags) {
    return "  <relation id=\"" + std::to_string(rid) + "\">\n    <member type=\"way\" ref=\"" + std::to_string(left) +
           "\" role=\"left\" />\n    <member type=\"way\" ref=\"" + std::to_string(right) +
           "\" role=\"right\" />\n    <tag k=\"type\" v=\"lanelet\" />\n" + tags + "  </relation>\n";
  };
  s += lanelet(1, 101, 100, "    <tag k=\"subtype\" v=\"road\" />\n    <tag k=\"speed_limit\" v=\"30\" />\n");
  s += lanelet(2, 103, 102, "    <tag k=\"subtype\" v=\"road\" />\n");
  s += lanelet(3, 104, 101, "    <tag k=\"subtype\" v=\"crosswalk\" />\n");
  return s + extra_relations + "</osm_xy>\n";
}

fs::path write_map(const std::string& name, const std::string& text) {
  const fs::path file = scratch_dir("lanelet2_" + name) / (name + ".osm_xy");
  write_file(file, text);
  return file;
}

std::size_t line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

ReadError expect_read_error(const fs::path& file, std::size_t line, const std::string& part) {
  try {
    read_lanelet2_map(file.string());
    ADD_FAILURE() << "expected a ReadError";
  } catch (const ReadError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), file.string());
    if (line) EXPECT_NE(message.find("line " + std::to_string(line)), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
    return e;
  }
  return ReadError("", "", "");
}

TEST(Lanelet2Tiny, SuccessorsAndNeighboursFollowFromSharedPointsAndBounds) {
  for (const bool reversed : {false, true}) {
    SCOPED_TRACE(reversed ? "right bound drawn backwards" : "bounds drawn alike");
    const Lanelet2Map m = read_lanelet2_map(write_map("tiny", tiny_map("", reversed)).string());
    const LaneSegment& one = *m.map->find(1);
    EXPECT_EQ(one.successors, std::vector<LaneId>{2});
    EXPECT_EQ(m.map->find(2)->predecessors, std::vector<LaneId>{1});
    EXPECT_TRUE(m.map->find(3)->successors.empty());
    // The centerline runs down the middle in the left bound's direction.
    EXPECT_NEAR(one.centerline.front().x(), 0.0, 1e-9);
    EXPECT_NEAR(one.centerline.front().y(), 1.75, 1e-9);
    EXPECT_NEAR(one.centerline.back().x(), 10.0, 1e-9);
    ASSERT_TRUE(one.left_neighbour);
    EXPECT_EQ(one.left_neighbour->id, 3);
    EXPECT_EQ(one.left_neighbour->direction, DrivingDirection::Same);
    EXPECT_EQ(m.map->find(3)->right_neighbour->id, 1);
    EXPECT_EQ(m.map->find(3)->type, LaneType::Pedestrian);
    EXPECT_EQ(one.subtype, "road");
    EXPECT_NEAR(*one.speed_limit_mps, 30 / 3.6, 1e-12);
    // Two road lanelets make the drivable surface; the crosswalk is not part of it.
    EXPECT_EQ(m.map->drivable_areas().size(), 2u);
    EXPECT_TRUE(m.map->on_drivable_area({5, 1}));
    EXPECT_FALSE(m.map->on_drivable_area({5, 5}));
  }
}

TEST(Lanelet2Tiny, BidirectionalLaneletGetsAReversedTwin) {
  std::string text = tiny_map();
  text.replace(text.find("<tag k=\"subtype\" v=\"road\" />\n    <tag k=\"speed_limit\""),
               std::string("<tag k=\"subtype\" v=\"road\" />").size(),
               "<tag k=\"subtype\" v=\"road\" />\n    <tag k=\"one_way\" v=\"no\" />");
  const Lanelet2Map m = read_lanelet2_map(write_map("two_way", text).string());
  const LaneSegment* twin = m.map->find(-1);
  ASSERT_NE(twin, nullptr);
  EXPECT_NEAR(twin->centerline.front().x(), 10.0, 1e-9);
  EXPECT_NEAR(twin->centerline.back().x(), 0.0, 1e-9);
}

TEST(Lanelet2Tiny, RegulatoryElementsAreKeptAndOtherRelationsSkippedWithAWarning) {
  const std::string rules =
      "  <relation id=\"50\">\n    <member type=\"way\" ref=\"104\" role=\"ref_line\" />\n"
      "    <member type=\"way\" ref=\"999\" role=\"refers\" />\n"
      "    <tag k=\"type\" v=\"regulatory_element\" />\n    <tag k=\"subtype\" v=\"traffic_sign\" />\n  </relation>\n"
      "  <relation id=\"60\">\n    <tag k=\"type\" v=\"multipolygon\" />\n  </relation>\n";
  const Lanelet2Map m = read_lanelet2_map(write_map("rules", tiny_map(rules)).string());
  ASSERT_EQ(m.map->regulatory_elements().size(), 1u);
  EXPECT_EQ(m.map->regulatory_elements()[0].subtype, "traffic_sign");
  EXPECT_EQ(m.map->regulatory_elements()[0].lines.size(), 1u);
  ASSERT_EQ(m.warnings.size(), 2u);
  const std::string both = m.warnings[0] + "\n" + m.warnings[1];
  EXPECT_NE(both.find("refers way 999 is not in this file"), std::string::npos) << both;
  EXPECT_NE(both.find("1 relation of type multipolygon skipped"), std::string::npos) << both;
}

TEST(Lanelet2Tiny, NonNumericCoordinateNamesTheNode) {
  std::string text = tiny_map();
  text.replace(text.find("x=\"10\""), 6, "x=\"ten\"");
  expect_read_error(write_map("bad_x", text), line_of(text, "x=\"ten\""), "<node id=\"2\">");
}

TEST(Lanelet2Tiny, NonFiniteLatitudeIsRejected) {
  const std::string text = "<osm>\n  <node id=\"1\" lat=\"nan\" lon=\"0\" />\n</osm>\n";
  expect_read_error(write_map("nan_lat", text), 2, "finite number");
}

TEST(Lanelet2Tiny, WayNamingAMissingNodeNamesTheReference) {
  std::string text = tiny_map();
  text.replace(text.find("<nd ref=\"5\" />"), std::string("<nd ref=\"5\" />").size(), "<nd ref=\"55\" />");
  expect_read_error(write_map("missing_node", text), line_of(text, "<nd ref=\"55\""), "found ref 55");
}

TEST(Lanelet2Tiny, LaneletWithoutItsRightBoundOrWithAMissingWay) {
  std::string text = tiny_map();
  const std::string member = "    <member type=\"way\" ref=\"102\" role=\"right\" />\n";
  text.erase(text.find(member), member.size());
  expect_read_error(write_map("no_right", text), line_of(text, "<relation id=\"2\""), "expected a right way member");

  text = tiny_map();
  text.replace(text.find("ref=\"102\" role=\"right\""), 9, "ref=\"777\"");
  expect_read_error(write_map("missing_way", text), line_of(text, "ref=\"777\""), "found way 777");
}

TEST(Lanelet2Tiny, DuplicateIdsAndAWrongRoot) {
  std::string text = tiny_map();
  text.replace(text.find("<node id=\"2\""), 12, "<node id=\"1\"");
  expect_read_error(write_map("dup", text), line_of(text, "<node id=\"1\" x=\"10\""), "first at line 3");
  expect_read_error(write_map("root", "<map>\n</map>\n"), 1, "expected root element <osm> or <osm_xy>");
  expect_read_error(write_map("empty", "<osm>\n</osm>\n"), 0, "at least one relation tagged type=lanelet");
}

// Truncations at every tenth byte and random byte flips: a ReadError or a map, never a crash.
TEST(Lanelet2Corruption, TruncatedAndFlippedFilesNeverCrash) {
  const std::string text = tiny_map("  <relation id=\"50\">\n    <member type=\"way\" ref=\"104\" role=\"ref_line\" />\n"
                                    "    <tag k=\"type\" v=\"regulatory_element\" />\n  </relation>\n");
  std::size_t errors = 0;
  for (std::size_t n = 0; n < text.size(); n += 10) {
    try {
      parse_lanelet2_map("cut.osm_xy", text.substr(0, n));
    } catch (const ReadError& e) {
      ++errors;
      EXPECT_EQ(e.file(), "cut.osm_xy");
    }
  }
  EXPECT_GT(errors, text.size() / 20);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string flipped = text;
    for (int k = 0; k < 3; ++k)
      flipped[std::uniform_int_distribution<std::size_t>(0, flipped.size() - 1)(rng)] =
          static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    try {
      const Lanelet2Map m = parse_lanelet2_map("flipped.osm_xy", flipped);
      EXPECT_FALSE(m.map->lanes().empty());
    } catch (const ReadError&) {
    }
  }
}

}  // namespace
}  // namespace prime::io
