// The scenes committed under samples/: what the first Quick start command opens.
#include "io/av2.h"
#include "io/av2_parquet.h"
#include "io/dataset.h"
#include "scene/samples.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

namespace prime::io {
namespace {

namespace fs = std::filesystem;

const fs::path kSamples = fs::path(PRIME_SOURCE_DIR) / "samples";

TEST(EmbeddedSamples, EverySceneLoadsAndSomeComeAsParquet) {
  const DatasetIndex index = index_dataset(kSamples.string());
  EXPECT_TRUE(index.errors.empty());
  ASSERT_EQ(index.scenes.size(), 24u);
  std::size_t parquet = 0;
  std::set<std::string> roads, maneuvers;
  for (const auto& entry : index.scenes) {
    SCOPED_TRACE(entry.path);
    parquet += fs::path(entry.path).extension() == ".parquet";
    const Scene scene = load_scene(entry);
    EXPECT_EQ(scene.num_steps, 110u);
    EXPECT_EQ(scene.observed_steps, 50u);
    EXPECT_EQ(scene.metadata.at("generator"), "prime synth");
    roads.insert(scene.metadata.at("road"));
    maneuvers.insert(scene.metadata.at("focal_maneuver"));
    for (const char* setting : {"av1", "av2"})
      EXPECT_FALSE(select_samples(scene, SampleSettings::preset(setting)).samples.empty()) << setting;
  }
  EXPECT_GE(parquet, 1u);
  EXPECT_EQ(roads.size(), 5u);
  EXPECT_EQ(maneuvers.size(), 8u);
}

TEST(EmbeddedSamples, ParquetTwinsHoldExactlyTheirCsvRows) {
  std::size_t twins = 0;
  for (const auto& dir : fs::directory_iterator(kSamples / "scenes")) {
    const std::string id = dir.path().filename().string();
    const fs::path parquet = dir.path() / ("scenario_" + id + ".parquet");
    const fs::path csv = dir.path() / ("scenario_" + id + ".csv");
    if (!fs::exists(parquet) || !fs::exists(csv)) continue;
    ++twins;
    const Av2ScenarioRows a = read_av2_scenario_parquet(parquet.string());
    const Av2ScenarioRows b = read_av2_scenario_csv(csv.string());
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.track_id, b.track_id);
    EXPECT_EQ(a.observed, b.observed);
    EXPECT_EQ(a.object_type, b.object_type);
    EXPECT_EQ(a.object_category, b.object_category);
    EXPECT_EQ(a.timestep, b.timestep);
    EXPECT_EQ(a.position_x, b.position_x);  // bit-identical doubles
    EXPECT_EQ(a.position_y, b.position_y);
    EXPECT_EQ(a.heading, b.heading);
    EXPECT_EQ(a.velocity_x, b.velocity_x);
    EXPECT_EQ(a.velocity_y, b.velocity_y);
    EXPECT_EQ(a.start_timestamp, b.start_timestamp);
    EXPECT_EQ(a.focal_track_id, b.focal_track_id);
  }
  EXPECT_GE(twins, 1u);
}

}  // namespace
}  // namespace prime::io
