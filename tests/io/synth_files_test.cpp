// Synthetic scenes on disk: byte-identical for the same seed, read back by the Argoverse 2
// readers into the very tracks the generator made.
#include "io/av2.h"
#include "io/av2_writer.h"
#include "io/dataset.h"
#include "support/test_support.h"
#include "synth/scene_generator.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>

namespace prime::io {
namespace {

namespace fs = std::filesystem;

// Every file under `root`, relative path -> contents.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).generic_string()] = prime::testing::read_file(e.path());
  return files;
}

void write_run(const fs::path& out, std::uint64_t seed, std::uint64_t count) {
  for (std::uint64_t i = 0; i < count; ++i) write_synth_scene(out, synth::generate_scene(seed, i));
}

TEST(SynthFiles, NumbersAreWrittenLikeTheOfficialFiles) {
  EXPECT_EQ(format_av2_number(1350.0), "1350.0");
  EXPECT_EQ(format_av2_number(-438.53), "-438.53");
  EXPECT_EQ(format_av2_number(0.0), "0.0");
  EXPECT_EQ(format_av2_number(-0.0), "0.0");
  EXPECT_EQ(format_av2_number(0.0001), "0.0001");
  EXPECT_EQ(format_av2_number(-436.0898832937501), "-436.0898832937501");
}

TEST(SynthFiles, SameSeedGivesByteIdenticalFiles) {
  const fs::path a = prime::testing::scratch_dir("synth_files_a");
  const fs::path b = prime::testing::scratch_dir("synth_files_b");
  write_run(a, 7, 6);
  write_run(b, 7, 6);
  const auto files_a = snapshot(a), files_b = snapshot(b);
  EXPECT_EQ(files_a.size(), 18u);  // 6 scenes x (scenario, map, meta)
  ASSERT_EQ(files_a.size(), files_b.size());
  for (const auto& [name, text] : files_a) {
    ASSERT_TRUE(files_b.count(name)) << name;
    EXPECT_TRUE(text == files_b.at(name)) << name << " differs between two runs with the same seed";
  }
}

TEST(SynthFiles, DifferentSeedGivesDifferentFiles) {
  const fs::path a = prime::testing::scratch_dir("synth_files_seed7");
  const fs::path b = prime::testing::scratch_dir("synth_files_seed8");
  write_run(a, 7, 2);
  write_run(b, 8, 2);
  const auto files_a = snapshot(a), files_b = snapshot(b);
  for (const auto& [name, text] : files_a) EXPECT_FALSE(files_b.count(name)) << name;  // scenario ids differ
  std::set<std::string> contents_b;
  for (const auto& [name, text] : files_b) contents_b.insert(text);
  for (const auto& [name, text] : files_a) EXPECT_FALSE(contents_b.count(text)) << name;
}

TEST(SynthFiles, LayoutMatchesTheForecastingDataset) {
  const fs::path out = prime::testing::scratch_dir("synth_files_layout");
  const synth::SynthScene scene = synth::generate_scene(7, 3);
  const WrittenScene w = write_synth_scene(out, scene);
  EXPECT_EQ(w.folder, out / scene.scenario_id);
  EXPECT_TRUE(fs::is_regular_file(out / scene.scenario_id / ("scenario_" + scene.scenario_id + ".csv")));
  EXPECT_TRUE(fs::is_regular_file(out / scene.scenario_id / ("log_map_archive_" + scene.scenario_id + ".json")));
  EXPECT_TRUE(fs::is_regular_file(out / scene.scenario_id / "scene_meta.json"));

  const std::string csv = prime::testing::read_file(w.scenario_csv);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "observed,track_id,object_type,object_category,timestep,position_x,position_y,heading,velocity_x,"
            "velocity_y,scenario_id,start_timestamp,end_timestamp,num_timestamps,focal_track_id,city,map_id,slice_id");
  EXPECT_NE(csv.find("\nTrue,"), std::string::npos);
  EXPECT_NE(csv.find("\nFalse,"), std::string::npos);

  const auto map = nlohmann::json::parse(prime::testing::read_file(w.map_json));
  ASSERT_TRUE(map.contains("lane_segments"));
  ASSERT_TRUE(map.contains("drivable_areas"));
  ASSERT_TRUE(map.contains("pedestrian_crossings"));
  for (const auto& [key, lane] : map["lane_segments"].items()) {
    for (const char* field : {"id", "centerline", "left_lane_boundary", "right_lane_boundary", "left_lane_mark_type",
                              "right_lane_mark_type", "successors", "predecessors", "left_neighbor_id",
                              "right_neighbor_id", "is_intersection", "lane_type"})
      EXPECT_TRUE(lane.contains(field)) << key << " lacks " << field;
    EXPECT_EQ(std::to_string(lane["id"].get<std::int64_t>()), key);
    EXPECT_TRUE(lane["lane_type"] == "VEHICLE" || lane["lane_type"] == "BIKE" || lane["lane_type"] == "BUS");
  }
  for (const auto& [key, area] : map["drivable_areas"].items()) {
    EXPECT_TRUE(area.contains("area_boundary"));
    EXPECT_EQ(std::to_string(area["id"].get<std::int64_t>()), key);
  }

  const auto meta = nlohmann::json::parse(prime::testing::read_file(w.meta_json));
  EXPECT_EQ(meta["generator"], "prime synth");
  EXPECT_EQ(meta["seed"], 7);
  EXPECT_EQ(meta["index"], 3);
  EXPECT_EQ(meta["road"], synth::to_string(scene.road));
  EXPECT_EQ(meta["focal_track_id"], *scene.scene.focal_track_id);
  EXPECT_EQ(meta["maneuvers"][*scene.scene.focal_track_id], synth::to_string(scene.focal_maneuver));
  EXPECT_EQ(meta["defects"].size(), scene.defects.size());
  EXPECT_EQ(meta["num_steps"], 110);
  EXPECT_EQ(meta["observed_steps"], 50);
}

TEST(SynthFiles, ScenesReadBackIntoTheSameTracks) {
  const fs::path out = prime::testing::scratch_dir("synth_files_read_back");
  for (std::uint64_t index = 0; index < 5; ++index) {
    const synth::SynthScene made = synth::generate_scene(7, index);
    const WrittenScene w = write_synth_scene(out, made);
    std::vector<std::string> warnings;
    const auto map = read_av2_map(w.map_json.string(), &warnings);
    EXPECT_TRUE(warnings.empty()) << (warnings.empty() ? "" : warnings.front());
    ASSERT_EQ(map->lanes().size(), made.network.lanes.size());
    for (const synth::SynthLane& lane : made.network.lanes) {
      const LaneSegment* read = map->find(lane.segment.id);
      ASSERT_NE(read, nullptr);
      EXPECT_EQ(read->successors, lane.segment.successors);
      EXPECT_EQ(read->predecessors, lane.segment.predecessors);
      EXPECT_EQ(read->is_intersection, lane.segment.is_intersection);
      ASSERT_EQ(read->centerline.size(), lane.segment.centerline.size());
      EXPECT_LT((read->centerline.front() - lane.segment.centerline.front()).norm(), 0.01);
      EXPECT_EQ(read->left_neighbour.has_value(), lane.segment.left_neighbour.has_value());
      if (read->left_neighbour) {
        EXPECT_EQ(read->left_neighbour->id, lane.segment.left_neighbour->id);
      }
    }
    EXPECT_EQ(map->drivable_areas().size(), made.network.drivable_areas.size());

    const Scene scene = build_av2_scenario(w.scenario_csv.string(), read_av2_scenario_csv(w.scenario_csv.string()), map);
    EXPECT_EQ(scene.id, made.scenario_id);
    EXPECT_EQ(scene.num_steps, 110u);
    EXPECT_EQ(scene.observed_steps, 50u);
    EXPECT_DOUBLE_EQ(scene.dt, 0.1);
    EXPECT_EQ(scene.timestamps_ns, made.scene.timestamps_ns);
    EXPECT_EQ(scene.focal_track_id, made.scene.focal_track_id);
    ASSERT_EQ(scene.tracks.size(), made.scene.tracks.size());
    for (const Track& expected : made.scene.tracks) {
      const Track* got = scene.find_track(expected.id);
      ASSERT_NE(got, nullptr) << expected.id;
      EXPECT_EQ(got->type, expected.type) << expected.id;
      EXPECT_EQ(got->category, expected.category) << expected.id;
      EXPECT_EQ(got->role, expected.role) << expected.id;
      EXPECT_EQ(got->valid, expected.valid) << expected.id;
      for (std::size_t k = 0; k < expected.steps(); ++k) {
        // Exact: the generator keeps values at the precision written.
        EXPECT_EQ(got->position[k], expected.position[k]) << expected.id << " step " << k;
        EXPECT_EQ(got->heading[k], expected.heading[k]) << expected.id << " step " << k;
        EXPECT_EQ(got->velocity[k], expected.velocity[k]) << expected.id << " step " << k;
      }
    }
  }
}

TEST(SynthFiles, DatasetLoaderFindsTheScenesAndTheirMetadata) {
  const fs::path out = prime::testing::scratch_dir("synth_files_index");
  std::map<std::string, synth::SynthScene> made;
  for (std::uint64_t i = 0; i < 4; ++i) {  // index 1 and 3 carry an id switch and an oscillation
    synth::SynthScene s = synth::generate_scene(7, i);
    write_synth_scene(out, s);
    made.emplace(s.scenario_id, std::move(s));
  }
  const DatasetIndex index = index_dataset(out.string());
  EXPECT_TRUE(index.errors.empty()) << (index.errors.empty() ? "" : index.errors.front());
  ASSERT_EQ(index.scenes.size(), made.size());
  for (const SceneEntry& e : index.scenes) {
    EXPECT_EQ(e.format, SourceFormat::Av2Forecasting);
    const Scene scene = load_scene(e);
    EXPECT_EQ(scene.id, e.id);
    ASSERT_TRUE(made.count(scene.id)) << scene.id;
    // scene_meta.json, flattened by the loader, says what the generator's own metadata says.
    for (const auto& [key, value] : made.at(scene.id).scene.metadata) {
      ASSERT_TRUE(scene.metadata.count(key)) << key;
      EXPECT_EQ(scene.metadata.at(key), value) << key;
    }
  }
}

}  // namespace
}  // namespace prime::io
