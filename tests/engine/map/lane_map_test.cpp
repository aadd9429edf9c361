#include "map/lane_map.h"
#include "map/topology.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

namespace prime {
namespace {

// A hand-made map, west to east:
//   lane 1: (0,0) -> (50,0), successor 2, left neighbour 3 (opposite direction)
//   lane 2: (50,0) -> (100,0)
//   lane 3: (50,3.5) -> (0,3.5), driven westwards
LaneSegment straight(LaneId id, Vec2 a, Vec2 b) {
  LaneSegment l;
  l.id = id;
  l.centerline = {a, 0.5 * (a + b), b};
  const Vec2 dir = (b - a).normalized();
  const Vec2 left(-dir.y(), dir.x());
  l.left_boundary = {a + 1.75 * left, b + 1.75 * left};
  l.right_boundary = {a - 1.75 * left, b - 1.75 * left};
  return l;
}

std::vector<LaneSegment> small_map() {
  auto l1 = straight(1, {0, 0}, {50, 0});
  auto l2 = straight(2, {50, 0}, {100, 0});
  auto l3 = straight(3, {50, 3.5}, {0, 3.5});
  l1.successors = {2};
  l1.left_neighbour = LaneNeighbour{3, DrivingDirection::Unknown};
  return {l1, l2, l3};
}

TEST(LaneMap, LanesWithinRadiusNearestFirst) {
  auto lanes = small_map();
  repair_topology(lanes);
  const LaneMap map(lanes, {});
  const auto hits = map.lanes_within({25, 1}, 3.0);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].id, 1);
  EXPECT_NEAR(hits[0].distance, 1.0, 1e-12);
  EXPECT_NEAR(hits[0].s, 25.0, 1e-12);
  EXPECT_EQ(hits[1].id, 3);
  EXPECT_NEAR(hits[1].distance, 2.5, 1e-12);
  EXPECT_TRUE(map.lanes_within({25, 30}, 3.0).empty());
}

// Found by the av2_map_json fuzzer: a lane kilometres (or 1e35 m) long once made the index
// fill every cell of its box and the road raster overflow its side length. Such segments
// are checked by every query instead, and the raster stays bounded.
TEST(LaneMap, AbsurdlyLongLanesAreStillFoundWithoutFillingTheirCells) {
  for (const double far : {5e3, 1e35}) {
    auto lanes = small_map();
    // Diagonal, so each of its two segments' boxes covers far more cells than the grid takes.
    lanes.push_back(straight(9, {-far, 40.0 - far}, {far, 40.0 + far}));
    repair_topology(lanes);
    const LaneMap map(lanes, {});
    const auto hits = map.lanes_within({25, 1}, 3.0);
    ASSERT_EQ(hits.size(), 2u) << far;
    EXPECT_EQ(hits[0].id, 1);
    EXPECT_TRUE(map.lanes_within({1e300, 0}, 3.0).empty());
    if (far < 1e6) {  // at 1e35 m a distance of metres is below the coordinates' precision
      const auto on_long = map.lanes_within({0.0, 40.0}, 3.0);
      ASSERT_EQ(on_long.size(), 1u);
      EXPECT_EQ(on_long[0].id, 9);
    }
  }
}

TEST(LaneMap, NearestLaneRespectsHeading) {
  const LaneMap map(small_map(), {});
  // Closer to lane 3, but heading west->east only matches lane 1.
  const auto east = map.nearest_lane({25, 2.5}, 0.0, std::numbers::pi / 4, 5.0);
  ASSERT_TRUE(east);
  EXPECT_EQ(east->id, 1);
  const auto west = map.nearest_lane({25, 2.5}, std::numbers::pi, std::numbers::pi / 4, 5.0);
  ASSERT_TRUE(west);
  EXPECT_EQ(west->id, 3);
  EXPECT_FALSE(map.nearest_lane({25, 2.5}, std::numbers::pi / 2, 0.3, 5.0));
}

TEST(LaneMap, RepairDropsDanglingAndCompletesReverseLinks) {
  auto lanes = small_map();
  lanes[1].successors = {99};  // lane 99 lies beyond the map crop
  const TopologyRepair repair = repair_topology(lanes);
  EXPECT_EQ(repair.dropped.size(), 1u);
  EXPECT_EQ(repair.dropped[0].missing, 99);
  EXPECT_EQ(repair.dropped[0].relation, "successor");
  EXPECT_EQ(repair.links_completed, 1u);  // lane 2 gains predecessor 1
  EXPECT_TRUE(lanes[1].successors.empty());
  EXPECT_EQ(lanes[1].predecessors, std::vector<LaneId>{1});
  infer_neighbour_directions(lanes);
  EXPECT_EQ(lanes[0].left_neighbour->direction, DrivingDirection::Opposite);
}

TEST(LaneMap, DrivableAreaContainment) {
  const LaneMap map(small_map(), {{7, {{0, -2}, {100, -2}, {100, 5}, {0, 5}}}});
  EXPECT_TRUE(map.on_drivable_area({30, 0}));
  EXPECT_FALSE(map.on_drivable_area({30, 8}));
}

TEST(LaneMap, RejectsDuplicateIdsAndEmptyCenterlines) {
  auto lanes = small_map();
  lanes[2].id = 1;
  EXPECT_THROW(LaneMap(lanes, {}), std::invalid_argument);
  auto empty = small_map();
  empty[0].centerline.clear();
  EXPECT_THROW(LaneMap(empty, {}), std::invalid_argument);
}

TEST(LaneMap, IndexAgreesWithBruteForceOnAGrid) {
  // A 20 x 20 Manhattan grid of 3-point lanes: the grid index must find exactly the lanes a
  // scan over every segment finds.
  std::vector<LaneSegment> lanes;
  LaneId id = 1;
  for (int i = 0; i < 20; ++i) {
    lanes.push_back(straight(id++, {0.0, i * 15.0}, {300.0, i * 15.0}));
    lanes.push_back(straight(id++, {i * 15.0, 0.0}, {i * 15.0, 300.0}));
  }
  const LaneMap map(lanes, {});
  for (double x = -5; x < 305; x += 7.3) {
    for (double y = -5; y < 305; y += 11.1) {
      std::size_t brute = 0;
      for (const auto& l : lanes)
        if (project_onto(l.centerline, {x, y}).distance <= 4.0) ++brute;
      EXPECT_EQ(map.lanes_within({x, y}, 4.0).size(), brute) << x << "," << y;
    }
  }
}

// Found by the commonroad_xml fuzzer: a lanelet whose boundaries span a megametre is
// resampled into 2000 centerline segments of ~850 m each; filing every segment in every
// 10 m cell of its box took 7 M cell entries (seconds). Each segment now goes to the finest
// level of the index where it covers at most 64 cells, and queries still find it.
TEST(LaneMap, ALaneOfManyLongSegmentsIsFiledInAFewCellsPerSegment) {
  auto lanes = small_map();
  LaneSegment wide;
  wide.id = 9;
  const std::size_t segments = 1999;
  const double far = 1.2e6;
  for (std::size_t k = 0; k <= segments; ++k) {
    const double u = far * static_cast<double>(k) / static_cast<double>(segments);
    wide.centerline.push_back({u, 200.0 + u});
  }
  lanes.push_back(wide);
  std::size_t total_segments = 0;
  for (const auto& l : lanes) total_segments += l.centerline.size() - 1;
  const LaneMap map(lanes, {});
  EXPECT_LE(map.index_entries(), 64 * total_segments);
  // The short lanes keep their answers; the long lane is found anywhere along it, by the
  // index exactly as by a scan of its centerline.
  const auto near_start = map.lanes_within({25, 1}, 3.0);
  ASSERT_EQ(near_start.size(), 2u);
  EXPECT_EQ(near_start[0].id, 1);
  for (const double u : {0.0, 333.3, 4.2e4, 6.0e5, 1.19999e6}) {
    const Vec2 p(u + 1.0, 200.0 + u - 1.0);  // sqrt(2) m off the long lane
    const auto hits = map.lanes_within(p, 2.0);
    ASSERT_EQ(hits.size(), 1u) << u;
    EXPECT_EQ(hits[0].id, 9);
    EXPECT_NEAR(hits[0].distance, project_onto(wide.centerline, p).distance, 1e-6);
    EXPECT_NEAR(hits[0].distance, std::sqrt(2.0), 1e-6);
    EXPECT_TRUE(map.lanes_within(p + Vec2(-3.0, 3.0), 2.0).empty()) << u;
  }
}

// The road raster marks exactly the cells whose centres lie inside a lane polygon.
TEST(LaneMap, RoadSurfaceMarksTheCellsInsideTheLanePolygons) {
  auto lanes = small_map();
  // A lane that bends: its polygon has many edges, several of them spanning one scanline.
  LaneSegment bend;
  bend.id = 7;
  for (int k = 0; k <= 40; ++k) {
    const double a = std::numbers::pi * k / 40.0;
    bend.centerline.push_back({150.0 + 20.0 * std::cos(a), 20.0 * std::sin(a)});
    bend.left_boundary.push_back({150.0 + 18.0 * std::cos(a), 18.0 * std::sin(a)});
    bend.right_boundary.push_back({150.0 + 22.0 * std::cos(a), 22.0 * std::sin(a)});
  }
  lanes.push_back(bend);
  const LaneMap map(lanes, {});
  const double res = map.surface_resolution();
  std::size_t inside = 0;
  for (double x = -3.0; x < 175.0; x += 0.37) {
    for (double y = -3.0; y < 25.0; y += 0.29) {
      // The centre of the raster cell holding (x, y): on the road exactly when inside a polygon.
      const Bounds b = map.bounds();
      const Vec2 origin = b.min - Vec2(1.0, 1.0);
      const Vec2 centre(origin.x() + (std::floor((x - origin.x()) / res) + 0.5) * res,
                        origin.y() + (std::floor((y - origin.y()) / res) + 0.5) * res);
      bool expected = false;
      for (const auto& l : lanes) {
        Polyline polygon = l.left_boundary;
        polygon.insert(polygon.end(), l.right_boundary.rbegin(), l.right_boundary.rend());
        expected = expected || polygon_contains(polygon, centre);
      }
      inside += expected;
      EXPECT_EQ(map.on_road_surface({x, y}), expected) << x << "," << y;
    }
  }
  EXPECT_GT(inside, 1000u);
}

}  // namespace
}  // namespace prime
