// INTERACTION tracks: the recorded intersection EP0 with its Lanelet2 map, the
// prediction-challenge layout (a synthetic file in a scratch folder), dataset discovery,
// and malformed rows named by file, line and column.
#include "io/dataset.h"
#include "io/interaction.h"
#include "scene/samples.h"

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>

namespace prime::io {
namespace {

namespace fs = std::filesystem;
using prime::testing::scratch_dir;
using prime::testing::write_file;

TEST(InteractionRecording, Ep0LoadsVehiclesAndPedestriansOnItsMap) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const DatasetIndex index = index_dataset((data / "interaction").string());
  const auto entry = std::find_if(index.scenes.begin(), index.scenes.end(),
                                  [](const SceneEntry& e) { return e.id == "DR_USA_Intersection_EP0_000"; });
  ASSERT_NE(entry, index.scenes.end());
  EXPECT_EQ(entry->format, SourceFormat::Interaction);
  EXPECT_EQ(fs::path(entry->map_path).filename(), "DR_USA_Intersection_EP0.osm");
  EXPECT_EQ(fs::path(entry->companion_path).filename(), "pedestrian_tracks_000.csv");
  const Scene scene = load_scene(*entry);
  EXPECT_NEAR(scene.dt, 0.1, 1e-12);
  ASSERT_TRUE(scene.map);
  std::size_t vehicles = 0, pedestrians = 0, on_road = 0, observed = 0;
  for (const Track& t : scene.tracks) {
    if (t.id.front() == 'P') {
      ++pedestrians;
      EXPECT_EQ(t.type, AgentType::Pedestrian) << t.id;
      EXPECT_FALSE(t.has_heading) << t.id;
      continue;
    }
    ++vehicles;
    EXPECT_TRUE(is_vehicle(t.type)) << t.id << " " << t.category;
    EXPECT_TRUE(t.has_heading);
    ASSERT_TRUE(t.size);
    for (std::size_t k = 0; k < t.steps(); ++k) {
      if (!t.valid[k]) continue;
      ++observed;
      on_road += scene.map->on_road_surface(t.position[k]);
      // Heading agrees with the direction of travel where the vehicle moves.
      if (t.velocity[k].norm() > 3.0)
        EXPECT_LT(std::fabs(std::remainder(std::atan2(t.velocity[k].y(), t.velocity[k].x()) - t.heading[k], 2 * M_PI)), 0.5);
    }
  }
  EXPECT_GT(vehicles, 0u);
  EXPECT_GT(pedestrians, 0u);
  // The tracks are in the map's frame: nearly every vehicle position lies on a lanelet.
  EXPECT_GT(static_cast<double>(on_road) / static_cast<double>(observed), 0.95);
  EXPECT_FALSE(select_samples(scene, SampleSettings::preset("interaction")).samples.empty());
}

// ---- a synthetic prediction-challenge layout ---------------------------------------------

// One straight two-lanelet road along x, metric.
const char* const kTinyMap =
    "<?xml version=\"1.0\"?>\n<osm_xy>\n"
    "  <node id=\"1\" x=\"0\" y=\"0\" />\n  <node id=\"2\" x=\"200\" y=\"0\" />\n"
    "  <node id=\"3\" x=\"0\" y=\"4\" />\n  <node id=\"4\" x=\"200\" y=\"4\" />\n"
    "  <way id=\"10\">\n    <nd ref=\"1\" />\n    <nd ref=\"2\" />\n  </way>\n"
    "  <way id=\"11\">\n    <nd ref=\"3\" />\n    <nd ref=\"4\" />\n  </way>\n"
    "  <relation id=\"20\">\n    <member type=\"way\" ref=\"11\" role=\"left\" />\n"
    "    <member type=\"way\" ref=\"10\" role=\"right\" />\n    <tag k=\"type\" v=\"lanelet\" />\n"
    "    <tag k=\"subtype\" v=\"road\" />\n  </relation>\n</osm_xy>\n";

// Cases 1 and 2, 40 frames each at 10 Hz; track 1 in both (ids repeat across cases), at a
// different speed in each, and one pedestrian without heading or size in case 2.
std::string challenge_csv() {
  std::ostringstream s;
  s << "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  for (int c = 1; c <= 2; ++c) {
    const double speed = c == 1 ? 10.0 : 5.0;
    for (int f = 1; f <= 40; ++f) {
      s << c << ".0,1.0," << f << "," << f * 100 << ",car," << speed * f * 0.1 << ",2.0," << speed << ",0,0,4.5,1.8\n";
      s << c << ".0,2.0," << f << "," << f * 100 << ",car," << 50 + 8.0 * f * 0.1 << ",2.0,8,0,0,4.5,1.8\n";
    }
    if (c == 2)
      for (int f = 1; f <= 40; ++f) s << "2.0,P1," << f << "," << f * 100 << ",pedestrian/bicycle,20," << 6 + f * 0.1 << ",0,1,,,\n";
  }
  return s.str();
}

fs::path challenge_layout(const std::string& name, const std::string& csv) {
  const fs::path root = scratch_dir("interaction_" + name);
  write_file(root / "maps" / "DR_Tiny.osm_xy", kTinyMap);
  write_file(root / "val" / "DR_Tiny_val.csv", csv);
  return root;
}

TEST(InteractionChallenge, EveryCaseIsAnIndependentScene) {
  const fs::path root = challenge_layout("cases", challenge_csv());
  const DatasetIndex index = index_dataset(root.string());
  EXPECT_TRUE(index.errors.empty()) << index.errors.front();
  ASSERT_EQ(index.scenes.size(), 2u);
  EXPECT_EQ(index.scenes[0].id, "DR_Tiny_val_1");
  EXPECT_EQ(index.scenes[1].id, "DR_Tiny_val_2");
  const Scene one = load_scene(index.scenes[0]);
  const Scene two = load_scene(index.scenes[1]);
  EXPECT_EQ(one.num_steps, 40u);
  EXPECT_NEAR(one.dt, 0.1, 1e-12);
  EXPECT_EQ(one.tracks.size(), 2u);
  EXPECT_EQ(two.tracks.size(), 3u);
  // Track 1 of each case is its own: the speeds differ.
  EXPECT_NEAR(one.find_track("1")->position[39].x() - one.find_track("1")->position[0].x(), 39.0, 1e-9);
  EXPECT_NEAR(two.find_track("1")->position[39].x() - two.find_track("1")->position[0].x(), 19.5, 1e-9);
  EXPECT_FALSE(two.find_track("P1")->has_heading);
  EXPECT_FALSE(two.find_track("P1")->size.has_value());
  EXPECT_EQ(two.find_track("P1")->type, AgentType::Pedestrian);
  EXPECT_EQ(one.map->lanes().size(), 1u);

  // The interaction setting: 1 s observed + 3 s future fills a 40-frame case exactly once.
  const SampleSettings interaction = SampleSettings::preset("interaction");
  EXPECT_DOUBLE_EQ(interaction.history_s, 1.0);
  EXPECT_DOUBLE_EQ(interaction.future_s, 3.0);
  const SampleSelection samples = select_samples(one, interaction);
  ASSERT_EQ(samples.samples.size(), 2u);
  EXPECT_EQ(samples.samples[0].history_steps, 10u);
  EXPECT_EQ(samples.samples[0].future_steps, 30u);
  EXPECT_EQ(samples.samples[0].t0, 9u);
}

ReadError expect_case_error(const std::string& csv, std::size_t line, const std::string& part) {
  // A folder per test: ctest runs this file's tests in parallel processes.
  const fs::path root =
      challenge_layout(std::string("bad_") + ::testing::UnitTest::GetInstance()->current_test_info()->name(), csv);
  const fs::path file = root / "val" / "DR_Tiny_val.csv";
  try {
    read_interaction_case(file.string(), 1, nullptr, "bad");
    ADD_FAILURE() << "expected a ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file(), file.string());
    const std::string message = e.what();
    EXPECT_NE(message.find("line " + std::to_string(line)), std::string::npos) << message;
    EXPECT_NE(message.find(part), std::string::npos) << message;
    return e;
  }
  return ReadError("", "", "");
}

std::string replace_line(const std::string& csv, std::size_t line, const std::string& text) {
  std::istringstream in(csv);
  std::string out, l;
  for (std::size_t n = 1; std::getline(in, l); ++n) out += (n == line ? text : l) + "\n";
  return out;
}

TEST(InteractionChallenge, MalformedRowsNameFileLineAndColumn) {
  const std::string csv = challenge_csv();
  expect_case_error(replace_line(csv, 5, "1.0,1.0,3,300,car,abc,2.0,10,0,0,4.5,1.8"), 5, "x");
  expect_case_error(replace_line(csv, 5, "1.0,1.0,3,300,car,inf,2.0,10,0,0,4.5,1.8"), 5, "x");
  expect_case_error(replace_line(csv, 5, "1.0,1.0,2,200,car,3,2.0,10,0,0,4.5,1.8"), 5, "once per frame");
  expect_case_error(replace_line(csv, 5, "1.0,1.0,3,999,car,3,2.0,10,0,0,4.5,1.8"), 5, "timestamp_ms");
  expect_case_error(replace_line(csv, 5, "1.0,1.0,-3,300,car,3,2.0,10,0,0,4.5,1.8"), 5, "frame_id");
  expect_case_error(replace_line(csv, 5, "1.5,1.0,3,300,car,3,2.0,10,0,0,4.5,1.8"), 5, "case_id");
  expect_case_error(replace_line(csv, 5, "1.0,1.0,3,300,car,3"), 5, "");
}

// Found by the interaction_csv fuzzer: timestamps are kept as int64 nanoseconds, so a
// timestamp_ms past 9e12, or a time line that a corrupt step stretches past int64, is an
// error, not a signed overflow.
TEST(InteractionChallenge, TimestampsBeyondInt64NanosecondsAreErrors) {
  const std::string csv = challenge_csv();
  expect_case_error(replace_line(csv, 5, "1.0,1.0,3,900000000000000,car,3,2.0,10,0,0,4.5,1.8"), 5, "timestamp_ms");
  // Steps of 8e9 s and 9e8 s, then one of a nanosecond to frame 1000000: the median step
  // (9e8 s) over a million frames is 9e23 ns.
  const std::string header = csv.substr(0, csv.find('\n') + 1);
  const std::string stretched = header +
                                "1.0,1.0,0,0,car,0,2.0,10,0,0,4.5,1.8\n"
                                "1.0,1.0,1,8000000000000,car,1,2.0,10,0,0,4.5,1.8\n"
                                "1.0,1.0,2,8900000000000,car,2,2.0,10,0,0,4.5,1.8\n"
                                "1.0,1.0,1000000,8900000000001,car,3,2.0,10,0,0,4.5,1.8\n";
  const fs::path root = challenge_layout("stretched", stretched);
  const fs::path file = root / "val" / "DR_Tiny_val.csv";
  try {
    read_interaction_case(file.string(), 1, nullptr, "stretched");
    ADD_FAILURE() << "expected a ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(std::string(e.what()).find("int64 nanoseconds"), std::string::npos) << e.what();
  }
}

// Every track spans the whole time line, so a sparse time axis would turn a small file into
// GBs of tracks: two cars seen once each, a million frames apart, asked for 82 MB; a thousand
// one-row tracks spread over the time line grow with the square of the file. Both are
// errors naming the row after the largest hole, before anything is allocated.
TEST(InteractionChallenge, ASparseTimeLineIsAnErrorNotGigabytesOfTracks) {
  const std::string header = "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  const std::string far_apart = header +
                                "1.0,1.0,0,0,car,0,2.0,10,0,0,4.5,1.8\n"
                                "1.0,2.0,0,0,car,9,2.0,10,0,0,4.5,1.8\n"
                                "1.0,1.0,1000000,100000000,car,3,2.0,10,0,0,4.5,1.8\n"
                                "1.0,2.0,1000000,100000000,car,5,2.0,10,0,0,4.5,1.8\n";
  const ReadError far = expect_case_error(far_apart, 4, "time line");
  EXPECT_NE(far.problem().find("2 tracks over 1000001 steps"), std::string::npos) << far.what();
  EXPECT_NE(far.problem().find("largest hole 1000000 frames up to frame 1000000"), std::string::npos) << far.what();
  EXPECT_NE(far.problem().find("MB"), std::string::npos) << far.what();

  // 2,000 tracks of one row each, 10 frames apart (about 80 KB): 2,000 x 19,991 entries.
  std::ostringstream spread;
  spread << header;
  for (int t = 0; t < 2000; ++t) spread << "1.0," << t << ".0," << 10 * t << "," << 1000 * t << ",car,0,2.0,10,0,0,4.5,1.8\n";
  const ReadError quadratic = expect_case_error(spread.str(), 3, "time line");
  EXPECT_NE(quadratic.problem().find("2000 tracks over 19991 steps"), std::string::npos) << quadratic.what();

  // 40 frames a recorded 1000 s apart: a dense time line as recorded, but samples are cut
  // from it resampled to the benchmark's 0.1 s grid, 390,001 steps for each of 200 tracks.
  std::ostringstream slow;
  slow << header;
  for (int f = 0; f < 40; ++f)
    for (int t = 0; t < 200; ++t) slow << "1.0," << t << ".0," << f << "," << 1000000LL * f << ",car,0,2.0,10,0,0,4.5,1.8\n";
  const ReadError grid = expect_case_error(slow.str(), 202, "time line");
  EXPECT_NE(grid.problem().find("390001 on the benchmark's 0.1 s grid"), std::string::npos) << grid.what();

  // The same rows over a dense time line (every track at every one of 40 frames) load.
  std::ostringstream dense;
  dense << header;
  for (int f = 0; f < 40; ++f)
    for (int t = 0; t < 200; ++t) dense << "1.0," << t << ".0," << f << "," << 100 * f << ",car," << f << ",2.0,10,0,0,4.5,1.8\n";
  const fs::path root = challenge_layout("dense", dense.str());
  const Scene scene = read_interaction_case((root / "val" / "DR_Tiny_val.csv").string(), 1, nullptr, "dense");
  EXPECT_EQ(scene.tracks.size(), 200u);
  EXPECT_EQ(scene.num_steps, 40u);
}

// Truncations and random byte flips of a challenge file: a ReadError or a scene, never a crash.
TEST(InteractionCorruption, TruncatedAndFlippedFilesNeverCrash) {
  const std::string csv = challenge_csv();
  const fs::path root = challenge_layout("corrupt", csv);
  const fs::path file = root / "val" / "DR_Tiny_val.csv";
  std::size_t errors = 0;
  for (std::size_t n = 0; n < csv.size(); n += 97) {
    write_file(file, csv.substr(0, n));
    try {
      read_interaction_case(file.string(), 1, nullptr, "cut");
    } catch (const ReadError& e) {
      ++errors;
      EXPECT_EQ(e.file(), file.string());
    }
  }
  EXPECT_GT(errors, 0u);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    std::string flipped = csv;
    for (int k = 0; k < 4; ++k)
      flipped[std::uniform_int_distribution<std::size_t>(0, flipped.size() - 1)(rng)] =
          static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
    write_file(file, flipped);
    try {
      for (const std::int64_t id : interaction_case_ids(file.string())) read_interaction_case(file.string(), id, nullptr, "x");
    } catch (const ReadError&) {
    }
  }
}

TEST(InteractionChallenge, MissingMapIsReportedAndTheSceneSkipped) {
  const fs::path root = scratch_dir("interaction_no_map");
  write_file(root / "val" / "DR_Tiny_val.csv", challenge_csv());
  write_file(root / "maps" / "README", "no map here");
  const DatasetIndex index = index_dataset(root.string());
  EXPECT_TRUE(index.scenes.empty());
  ASSERT_EQ(index.errors.size(), 1u);
  EXPECT_NE(index.errors[0].find("no maps/DR_Tiny.osm"), std::string::npos) << index.errors[0];
}

}  // namespace
}  // namespace prime::io
