#include "io/av2.h"
#include "io/dataset.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using prime::testing::scratch_dir;
using prime::testing::write_file;

const char* kForecastId = "0a1e6f0a-1817-4a98-b02e-db8c9327d151";

fs::path forecast_dir(const fs::path& data) { return data / "av2" / "forecasting" / kForecastId; }

// Every successor link has its predecessor twin and vice versa; neighbours exist.
void expect_symmetric(const LaneMap& map) {
  for (const auto& lane : map.lanes()) {
    for (LaneId s : lane.successors) {
      const LaneSegment* next = map.find(s);
      ASSERT_NE(next, nullptr);
      EXPECT_NE(std::find(next->predecessors.begin(), next->predecessors.end(), lane.id), next->predecessors.end())
          << lane.id << " -> " << s;
    }
    for (LaneId p : lane.predecessors) {
      const LaneSegment* prev = map.find(p);
      ASSERT_NE(prev, nullptr);
      EXPECT_NE(std::find(prev->successors.begin(), prev->successors.end(), lane.id), prev->successors.end());
    }
    if (lane.left_neighbour) {
      EXPECT_NE(map.find(lane.left_neighbour->id), nullptr);
    }
    if (lane.right_neighbour) {
      EXPECT_NE(map.find(lane.right_neighbour->id), nullptr);
    }
  }
}

TEST(Av2Forecasting, RealScenarioMatchesItsReadme) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const fs::path dir = forecast_dir(data);
  std::vector<std::string> warnings;
  auto map = read_av2_map((dir / ("log_map_archive_" + std::string(kForecastId) + ".json")).string(), &warnings);
  EXPECT_EQ(map->lanes().size(), 71u);
  EXPECT_EQ(map->drivable_areas().size(), 2u);
  expect_symmetric(*map);
  // The source is consistent: only crop-edge references are dropped, nothing is completed.
  for (const auto& w : warnings) EXPECT_EQ(w.find("completed"), std::string::npos) << w;

  const auto csv = (dir / ("scenario_" + std::string(kForecastId) + ".csv")).string();
  const Scene scene = build_av2_scenario(csv, read_av2_scenario_csv(csv), map);
  EXPECT_EQ(scene.id, kForecastId);
  EXPECT_EQ(scene.num_steps, 110u);
  EXPECT_EQ(scene.tracks.size(), 58u);
  ASSERT_TRUE(scene.focal_track_id);
  EXPECT_EQ(*scene.focal_track_id, "138951");
  EXPECT_EQ(scene.observed_steps, 50u);
  EXPECT_DOUBLE_EQ(scene.dt, 0.1);
  EXPECT_EQ(scene.metadata.at("city"), "austin");
  const Track* focal = scene.find_track("138951");
  ASSERT_NE(focal, nullptr);
  EXPECT_EQ(focal->role, TrackRole::Focal);
  EXPECT_EQ(focal->type, AgentType::Vehicle);
  EXPECT_TRUE(focal->valid_over(0, 109));
  // Row 1 of the table, as printed in the file.
  const Track* first = scene.find_track("138902");
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->position[0].x(), -436.0898832937501);
  EXPECT_EQ(first->position[0].y(), 1311.1898651654426);
  EXPECT_EQ(first->heading[0], 1.9238037325219834);
  EXPECT_EQ(first->role, TrackRole::Fragment);
}

TEST(Av2Sensor, LogsLoadWithComputedCenterlinesBetweenBoundaries) {
  PRIME_REQUIRE_SHARED_DATA(data);
  struct Expected {
    const char* log;
    std::size_t tracks;
    std::size_t long_vehicles;
    bool consistent_links;
  };
  for (const Expected& e : {Expected{"7fab2350-7eaf-3b7e-a39d-6937a4c1bede", 114, 48, true},
                            Expected{"adcf7d18-0510-35b0-a2fa-b4cea13a6d76", 146, 44, false}}) {
    SCOPED_TRACE(e.log);
    const Scene scene = read_av2_sensor_log((data / "av2" / "sensor" / e.log).string());
    EXPECT_EQ(scene.tracks.size(), e.tracks);
    std::size_t long_vehicles = 0;
    for (const auto& t : scene.tracks)
      if (is_vehicle(t.type) && t.valid_count() >= 50) ++long_vehicles;
    EXPECT_EQ(long_vehicles, e.long_vehicles);
    EXPECT_NEAR(scene.dt, 0.1, 0.002);
    EXPECT_GE(scene.num_steps, 150u);
    expect_symmetric(*scene.map);
    bool completed = false;
    for (const auto& w : scene.warnings) completed |= w.find("completed") != std::string::npos;
    EXPECT_EQ(completed, !e.consistent_links);

    // Computed centerlines lie between their boundaries: every interior station inside
    // the lane polygon (left boundary, then the right one reversed), and the ends half-way
    // between the boundaries' ends.
    for (const auto& lane : scene.map->lanes()) {
      ASSERT_TRUE(lane.centerline_from_boundaries);
      Polyline polygon = lane.left_boundary;
      polygon.insert(polygon.end(), lane.right_boundary.rbegin(), lane.right_boundary.rend());
      const auto& c = lane.centerline;
      for (std::size_t k = 1; k + 1 < c.size(); ++k)
        EXPECT_TRUE(polygon_contains(polygon, c[k])) << "lane " << lane.id << " station " << k;
      EXPECT_LT((c.front() - 0.5 * (lane.left_boundary.front() + lane.right_boundary.front())).norm(), 1e-9);
      EXPECT_LT((c.back() - 0.5 * (lane.left_boundary.back() + lane.right_boundary.back())).norm(), 1e-9);
    }
  }
}

TEST(Av2Sensor, MovingVehiclesDriveOnTheLanes) {
  PRIME_REQUIRE_SHARED_DATA(data);
  for (const char* log : {"7fab2350-7eaf-3b7e-a39d-6937a4c1bede", "adcf7d18-0510-35b0-a2fa-b4cea13a6d76"}) {
    const Scene scene = read_av2_sensor_log((data / "av2" / "sensor" / log).string());
    std::size_t on_lane = 0, total = 0;
    for (const auto& t : scene.tracks) {
      if (!is_vehicle(t.type) || t.category == "EGO_VEHICLE") continue;
      const auto first = t.first_valid(), last = t.last_valid();
      if (!first || t.max_displacement(*first, *last) <= 10.0) continue;
      for (std::size_t k = *first; k <= *last; ++k) {
        if (!t.valid[k]) continue;
        ++total;
        on_lane += !scene.map->lanes_within(t.position[k], 2.5).empty();
      }
    }
    ASSERT_GT(total, 0u);
    const double fraction = static_cast<double>(on_lane) / static_cast<double>(total);
    std::printf("[ info ] %s: %.1f %% of %zu moving-vehicle positions within 2.5 m of a centerline\n", log,
                100 * fraction, total);
    EXPECT_GE(fraction, 0.75) << log;
  }
}

TEST(Dataset, IndexFindsEverySharedScene) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const DatasetIndex index = index_dataset(data.string());
  EXPECT_TRUE(index.errors.empty());
  // The data grows over time: assert what every copy of it has, not how many files.
  std::size_t forecasting = 0, sensor = 0, commonroad = 0;
  for (const auto& e : index.scenes) {
    forecasting += e.format == SourceFormat::Av2Forecasting;
    sensor += e.format == SourceFormat::Av2Sensor;
    commonroad += e.format == SourceFormat::CommonRoad;
  }
  EXPECT_GE(forecasting, 1u);
  EXPECT_GE(sensor, 1u);
  EXPECT_GE(commonroad, 1u);
  std::size_t loaded = 0;
  for (const auto& e : index.scenes) {
    SCOPED_TRACE(e.path);
    Scene scene;
    try {
      scene = load_scene(e);
    } catch (const ReadError& error) {
      // A real bad input (see the data README): it must be refused with its file and element,
      // and the other scenes still load.
      const std::string what = error.what();
      EXPECT_NE(what.find(e.path), std::string::npos) << what;
      EXPECT_NE(what.find("line "), std::string::npos) << what;
      continue;
    }
    ++loaded;
    EXPECT_GT(scene.tracks.size(), 0u);
    EXPECT_GT(scene.map->lanes().size(), 0u);
    EXPECT_GE(scene.num_steps, 1u);  // CommonRoad "S" scenarios hold a single time step
  }
  EXPECT_GE(loaded + 1, index.scenes.size());  // at most the one known bad file is refused
  // The original parquet wins over its CSV twin.
  for (const auto& e : index.scenes)
    if (e.format == SourceFormat::Av2Forecasting) {
      EXPECT_EQ(fs::path(e.path).extension(), ".parquet");
    }
}

// --- bad input: small files written by the test itself --------------------------------

const char* kHeader =
    "observed,track_id,object_type,object_category,timestep,position_x,position_y,heading,velocity_x,"
    "velocity_y,scenario_id,start_timestamp,end_timestamp,num_timestamps,focal_track_id,city,map_id,slice_id\n";

std::string row(int step, const std::string& x = "1.5") {
  return "True,7,vehicle,3," + std::to_string(step) + "," + x +
         ",2.0,0.0,1.0,0.0,s1,0,100000000,2,7,austin,1,a\n";
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ReadError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Av2ScenarioCsv, BadTablesNameFileLineAndField) {
  const fs::path dir = scratch_dir("av2_bad_csv");
  const auto check = [&](const std::string& name, const std::string& text, const std::string& expected) {
    const fs::path p = dir / name;
    write_file(p, text);
    const std::string err = error_of([&] {
      auto rows = read_av2_scenario_csv(p.string());
      build_av2_scenario(p.string(), rows, std::make_shared<LaneMap>());
    });
    EXPECT_NE(err.find(p.string()), std::string::npos) << err;
    EXPECT_NE(err.find(expected), std::string::npos) << err;
  };
  check("ok_then_truncated.csv", std::string(kHeader) + row(0) + "True,7,vehicle,3,1,1.5,2.0", "line 3");
  check("truncated.csv", std::string(kHeader) + row(0) + "True,7,vehicle,3,1,1.5,2.0", "truncated");
  check("missing_column.csv", "observed,track_id\nTrue,7\n", "missing column 'object_type'");
  check("non_numeric.csv", std::string(kHeader) + row(0, "abc"), "line 2, column position_x");
  check("nan.csv", std::string(kHeader) + row(0, "nan"), "finite number");
  check("inf.csv", std::string(kHeader) + row(0, "inf"), "finite number");
  check("bad_step.csv", std::string(kHeader) + row(5), "timestep in [0, 2)");
  check("duplicate.csv", std::string(kHeader) + row(0) + row(0), "two rows for timestep 0");
  check("empty.csv", "", "empty file");
}

// Every track spans the scene's whole time line (io/dense_timeline.h): a small table whose
// time axis is sparse is an error naming the row that stretches it, not GBs of tracks.
TEST(Av2ScenarioCsv, ASparseTimeLineIsAnErrorNotGigabytesOfTracks) {
  // 100 one-row tracks in a scenario that declares 100000 timestamps: 100 x 100000 entries.
  std::string sparse = kHeader;
  for (int t = 0; t < 100; ++t)
    sparse += "True," + std::to_string(t == 0 ? 7 : 100 + t) + ",vehicle,3," + std::to_string(t * 1000) +
              ",1.5,2.0,0.0,1.0,0.0,s1,0,9999900000000,100000,7,austin,1,a\n";
  const fs::path dir = scratch_dir("av2_sparse");
  write_file(dir / "scenario.csv", sparse);
  const std::string err = error_of([&] {
    const fs::path p = dir / "scenario.csv";
    build_av2_scenario(p.string(), read_av2_scenario_csv(p.string()), std::make_shared<LaneMap>());
  });
  EXPECT_NE(err.find("line 2, column num_timestamps"), std::string::npos) << err;
  EXPECT_NE(err.find("100 tracks over 100000 steps"), std::string::npos) << err;
}

TEST(Av2Sensor, ASparseTimeLineIsAnErrorNotGigabytesOfTracks) {
  // Two boxes seen in frame 0 and again in frame 1000000 (a million frames of 100 ms).
  const fs::path dir = scratch_dir("av2_sensor_sparse") / "log";
  const std::string csv =
      "timestamp_ns,frame,track_uuid,category,x_city,y_city,heading_city,length_m,width_m\n"
      "0,0,a,REGULAR_VEHICLE,1,2,0,4.5,1.8\n"
      "0,0,b,REGULAR_VEHICLE,5,2,0,4.5,1.8\n"
      "100000000000000,1000000,a,REGULAR_VEHICLE,1,2,0,4.5,1.8\n"
      "100000000000000,1000000,b,REGULAR_VEHICLE,5,2,0,4.5,1.8\n";
  write_file(dir / "tracks_city.csv", csv);
  const std::string err = error_of([&] { read_av2_sensor_log(dir.string()); });
  EXPECT_NE(err.find((dir / "tracks_city.csv").string() + ": line 4"), std::string::npos) << err;
  EXPECT_NE(err.find("2 tracks over 1000001 steps"), std::string::npos) << err;
  EXPECT_NE(err.find("largest hole 1000000 frames up to frame 1000000"), std::string::npos) << err;
}

TEST(Av2MapJson, BadArchivesNameTheJsonPath) {
  const auto lane = [](const std::string& id, const std::string& left, const std::string& succ) {
    return "\"" + id + "\": {\"id\": " + id + ", \"is_intersection\": false, \"lane_type\": \"VEHICLE\", " +
           "\"left_lane_boundary\": " + left + ", \"right_lane_boundary\": [{\"x\": 0, \"y\": 0}, {\"x\": 10, \"y\": 0}], " +
           "\"successors\": " + succ + ", \"predecessors\": [], \"left_neighbor_id\": null, \"right_neighbor_id\": null}";
  };
  const std::string good_left = "[{\"x\": 0, \"y\": 3.5}, {\"x\": 10, \"y\": 3.5}]";
  const auto doc = [](const std::string& lanes) {
    return "{\"lane_segments\": {" + lanes + "}, \"drivable_areas\": {}, \"pedestrian_crossings\": {}}";
  };
  std::vector<std::string> warnings;
  // A dangling successor loads (maps are cropped), is dropped and is reported.
  const auto map = parse_av2_map("m.json", doc(lane("1", good_left, "[42]")), &warnings);
  ASSERT_EQ(map->lanes().size(), 1u);
  EXPECT_TRUE(map->lanes()[0].successors.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("42"), std::string::npos);
  EXPECT_TRUE(map->lanes()[0].centerline_from_boundaries);
  EXPECT_NEAR(map->lanes()[0].centerline.front().y(), 1.75, 1e-12);

  const auto err = [&](const std::string& text) { return error_of([&] { parse_av2_map("m.json", text, nullptr); }); };
  EXPECT_NE(err(doc(lane("1", "[]", "[]"))).find("/lane_segments/1/left_lane_boundary: expected at least 2 points"),
            std::string::npos);
  EXPECT_NE(err(doc(lane("1", "[{\"x\": \"a\", \"y\": 1}, {\"x\": 1, \"y\": 1}]", "[]")))
                .find("/lane_segments/1/left_lane_boundary/0/x: expected a number"),
            std::string::npos);
  EXPECT_NE(err(doc(lane("1", good_left, "[\"x\"]"))).find("/lane_segments/1/successors/0"), std::string::npos);
  EXPECT_NE(err("{\"lane_segments\": {\"1\": {\"id\": 1,\n \"centerline\": [").find("m.json: line 2"),
            std::string::npos);
  EXPECT_NE(err("{\"drivable_areas\": {}}").find("missing field 'lane_segments'"), std::string::npos);
  EXPECT_NE(err("{\"lane_segments\": {\"1\": {\"id\": 1, \"x\": 1e999}}}").find("m.json"), std::string::npos);
}

TEST(Dataset, IncompleteAndUnknownLayoutsAreReportedNotFatal) {
  const fs::path dir = scratch_dir("dataset_layouts");
  write_file(dir / "lonely" / "scenario_abc.csv", kHeader);
  write_file(dir / "notes" / "readme.txt", "not a scene");
  write_file(dir / "other.xml", "<?xml version=\"1.0\"?><osm></osm>");
  const DatasetIndex index = index_dataset(dir.string());
  EXPECT_TRUE(index.scenes.empty());
  ASSERT_EQ(index.errors.size(), 1u);
  EXPECT_NE(index.errors[0].find("no log_map_archive"), std::string::npos);
  EXPECT_FALSE(index_dataset((dir / "missing").string()).errors.empty());
}

}  // namespace
}  // namespace prime::io
