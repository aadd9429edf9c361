// Runs the real `prime` binary the way users and scripts do.
#include "cli_runner.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using prime::testing::read_file;
using prime::testing::scratch_dir;
using prime::testing::write_file;
using prime::testing::CliRun;
using prime::testing::run_prime;

TEST(PrimeCli, HelpListsEverySubcommandAndEachHasItsOwnHelp) {
  const CliRun help = run_prime("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* cmd : {"data ls", "data show", "params", "generate"}) {
    EXPECT_NE(help.out.find(cmd), std::string::npos) << cmd;
    const CliRun sub = run_prime(std::string(cmd) + " --help");
    EXPECT_EQ(sub.status, 0) << cmd;
    EXPECT_NE(sub.out.find("usage: prime " + std::string(cmd)), std::string::npos) << sub.out;
  }
}

TEST(PrimeCli, UsageErrorsExitTwoWithAMessage) {
  CliRun r = run_prime("data ls --nope");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown option --nope"), std::string::npos) << r.err;
  r = run_prime("data ls");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--data"), std::string::npos) << r.err;
  r = run_prime("frobnicate");
  EXPECT_EQ(r.status, 2);
  r = run_prime("data ls --data . --param sample.history_s=99");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("outside [0.5, 10]"), std::string::npos) << r.err;
}

TEST(PrimeCli, ParamsJsonListsDeclaredTunables) {
  const CliRun r = run_prime("params --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const json list = json::parse(r.out);
  ASSERT_TRUE(list.is_array());
  bool found = false;
  for (const auto& p : list) {
    for (const char* key : {"name", "default", "min", "max", "step", "unit", "doc"}) EXPECT_TRUE(p.contains(key));
    found |= p["name"] == "sample.history_s";
  }
  EXPECT_TRUE(found);
}

TEST(PrimeCli, DataLsListsEverySharedScene) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const CliRun r = run_prime("data ls --json --data " + data.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const json list = json::parse(r.out);
  ASSERT_FALSE(list.empty());
  std::map<std::string, int> formats;
  for (const auto& s : list) {
    for (const char* key : {"id", "format", "lanes", "tracks", "duration_s", "samples"}) ASSERT_TRUE(s.contains(key));
    ++formats[s["format"].get<std::string>()];
    if (s["id"] == "0a1e6f0a-1817-4a98-b02e-db8c9327d151") {
      EXPECT_EQ(s["lanes"], 71);
      EXPECT_EQ(s["tracks"], 58);
      EXPECT_NEAR(s["duration_s"].get<double>(), 10.9, 1e-9);
    }
  }
  // The data grows over time: every format it holds is listed, whatever the counts.
  EXPECT_GE(formats["commonroad"], 1);
  EXPECT_GE(formats["av2-sensor"], 1);
  EXPECT_GE(formats["av2-forecasting"], 1);

  const CliRun text = run_prime("data ls --data " + data.string());
  EXPECT_EQ(text.status, 0);
  // The summary counts what the JSON listed; the one known bad file (shape positions, see the
  // data README) is named on stderr and does not stop the others.
  const std::string loaded = std::to_string(list.size()) + " scenes, ";
  EXPECT_NE(text.out.find(loaded), std::string::npos) << text.out;
  if (text.out.find(loaded + "1 failed") != std::string::npos)
    EXPECT_NE(text.err.find("DEU_A9-3_1_T-1"), std::string::npos) << text.err;
  else
    EXPECT_NE(text.out.find(loaded + "0 failed"), std::string::npos) << text.out;
}

TEST(PrimeCli, DataShowPrintsOneSceneWithItsSamplesInBothSettings) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string id = "0a1e6f0a-1817-4a98-b02e-db8c9327d151";
  for (const char* setting : {"av1", "av2"}) {
    const CliRun r = run_prime("data show --data " + data.string() + " --scene " + id + " --setting " + setting);
    ASSERT_EQ(r.status, 0) << r.err;
    const json scene = json::parse(r.out);
    EXPECT_EQ(scene["focal_track_id"], "138951");
    EXPECT_EQ(scene["num_steps"], 110);
    ASSERT_FALSE(scene["samples"].empty());
    EXPECT_EQ(scene["samples"][0]["target"], "138951");
    EXPECT_EQ(scene["samples"][0]["t0"], 49);
    EXPECT_EQ(scene["samples"][0]["future_steps"], std::string(setting) == "av1" ? 30 : 60);
  }
  const CliRun missing = run_prime("data show --data " + data.string() + " --scene nope");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no scene 'nope'"), std::string::npos);
}

TEST(PrimeCli, ABadSceneIsReportedAndTheRestStillLoad) {
  const fs::path dir = scratch_dir("cli_bad_scene");
  const std::string header =
      "observed,track_id,object_type,object_category,timestep,position_x,position_y,heading,velocity_x,"
      "velocity_y,scenario_id,start_timestamp,end_timestamp,num_timestamps,focal_track_id,city,map_id,slice_id\n";
  const std::string map =
      "{\"lane_segments\": {\"1\": {\"id\": 1, \"is_intersection\": false, \"lane_type\": \"VEHICLE\", "
      "\"left_lane_boundary\": [{\"x\": 0, \"y\": 3.5}, {\"x\": 10, \"y\": 3.5}], "
      "\"right_lane_boundary\": [{\"x\": 0, \"y\": 0}, {\"x\": 10, \"y\": 0}], \"successors\": [], "
      "\"predecessors\": [], \"left_neighbor_id\": null, \"right_neighbor_id\": null}}, \"drivable_areas\": {}}";
  auto rows = [](const std::string& id, const std::string& x) {
    return "True,7,vehicle,3,0," + x + ",2.0,0.0,1.0,0.0," + id + ",0,100000000,2,7,austin,1,a\n" +
           "False,7,vehicle,3,1,1.6,2.0,0.0,1.0,0.0," + id + ",0,100000000,2,7,austin,1,a\n";
  };
  write_file(dir / "good" / "scenario_good.csv", header + rows("good", "1.5"));
  write_file(dir / "good" / "log_map_archive_good.json", map);
  write_file(dir / "bad" / "scenario_bad.csv", header + rows("bad", "oops"));
  write_file(dir / "bad" / "log_map_archive_bad.json", map);
  const CliRun r = run_prime("data ls --json --data " + dir.string());
  EXPECT_EQ(r.status, 0) << r.err;
  const json list = json::parse(r.out);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["id"], "good");
  EXPECT_NE(r.err.find("scenario_bad.csv: line 2, column position_x"), std::string::npos) << r.err;
}

}  // namespace

namespace {

TEST(PrimeCliGenerate, OneSampleAsJsonWithStatesAndReasons) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const CliRun r = run_prime("generate --data " + data.string() + " --scene USA_US101-24_2_T-1 --states all");
  ASSERT_EQ(r.status, 0) << r.err;
  const json set = json::parse(r.out);
  EXPECT_EQ(set["scene"], "USA_US101-24_2_T-1");
  ASSERT_GT(set["counts"]["feasible"].get<int>(), 0);
  EXPECT_EQ(set["counts"]["candidates"].get<int>(),
            set["counts"]["feasible"].get<int>() + set["counts"]["rejected"].get<int>());
  const json& c = set["feasible_candidates"][0];
  for (const char* key : {"path", "speed_index", "offset_index", "end_speed", "end_offset", "states"}) EXPECT_TRUE(c.contains(key));
  for (const char* key : {"t", "x", "y", "heading", "v", "a", "kappa", "s", "d"}) EXPECT_EQ(c["states"][key].size(), 30u);
  if (!set["rejected_candidates"].empty()) {
    const json& rej = set["rejected_candidates"][0];
    EXPECT_TRUE(rej.contains("reason"));
    EXPECT_TRUE(rej.contains("reject_step"));
  }
  EXPECT_TRUE(set.contains("oracle"));
  EXPECT_TRUE(set["rejected_by_reason"].contains("curvature"));
}

TEST(PrimeCliGenerate, ParametersChangeTheCandidateSet) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string base = "generate --states none --data " + data.string() + " --scene USA_US101-24_2_T-1";
  const json wide = json::parse(run_prime(base).out);
  const json narrow = json::parse(run_prime(base + " --param sampling.offset_count=3 --param sampling.speed_count=5").out);
  EXPECT_EQ(narrow["counts"]["candidates"].get<int>(), 15 * narrow["counts"]["paths"].get<int>());
  EXPECT_LT(narrow["counts"]["candidates"].get<int>(), wide["counts"]["candidates"].get<int>());
  const CliRun bad = run_prime(base + " --param sampling.offset_count=0");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("sampling.offset_count"), std::string::npos) << bad.err;
}

TEST(PrimeCliGenerate, StatsJsonHasTheCoverageReport) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const CliRun r = run_prime("generate --stats --json --limit 40 --data " + (data / "commonroad").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const json report = json::parse(r.out);
  for (const char* key : {"samples", "paths_per_target", "feasible_per_target", "rejected_by_reason", "oracle_minADE",
                          "oracle_minFDE", "oracle_MR", "candidates_per_ms"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_EQ(report["samples"], 40);
  EXPECT_TRUE(report["rejected_by_reason"].is_object());
  EXPECT_GE(report["oracle_MR"].get<double>(), 0.0);
  EXPECT_LE(report["oracle_MR"].get<double>(), 1.0);
}

}  // namespace

namespace {

TEST(PrimeCliRender, SelectedLayerDrawsTheShippedModelsKChoices) {
  const fs::path out = scratch_dir("cli_render_selected") / "selected.svg";
  const CliRun r = run_prime("render --data " + std::string(PRIME_SOURCE_DIR) +
                             "/samples --scene 0088dc2c-9217-4079-8268-11b446dfdc5f --layers map,gt,selected --out " +
                             out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  EXPECT_NE(svg.find("data-layer=\"selected\""), std::string::npos);
  std::size_t selected = 0;
  for (std::size_t at = svg.find("data-kind=\"selected\""); at != std::string::npos;
       at = svg.find("data-kind=\"selected\"", at + 1))
    ++selected;
  EXPECT_EQ(selected, 6u);  // K = 6 by default
  const CliRun missing = run_prime("render --data " + std::string(PRIME_SOURCE_DIR) +
                                   "/samples --scene 0088dc2c-9217-4079-8268-11b446dfdc5f --model /nonexistent.pt --out " +
                                   out.string());
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("/nonexistent.pt"), std::string::npos) << missing.err;
}

}  // namespace

namespace {

TEST(PrimeCliRender, FailureGridShowsTheWorstSamplesWorstFirst) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const fs::path out = scratch_dir("cli_render_failures") / "failures.svg";
  const CliRun r = run_prime("render --grid 3x1 --failures --limit 60 --size 300x300 --data " +
                             (data / "commonroad").string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string svg = read_file(out);
  std::vector<double> fdes;
  for (std::size_t at = svg.find("minFDE6 "); at != std::string::npos; at = svg.find("minFDE6 ", at + 1))
    fdes.push_back(std::stod(svg.substr(at + 8, 8)));
  // At most the 3 tiles asked for, each a miss, worst first (how many of the first 60
  // samples miss depends on the data, which grows).
  ASSERT_GE(fdes.size(), 1u);
  ASSERT_LE(fdes.size(), 3u);
  for (double f : fdes) EXPECT_GT(f, 2.0);  // every tile is a miss
  for (std::size_t i = 1; i < fdes.size(); ++i) EXPECT_GE(fdes[i - 1], fdes[i]);
  EXPECT_EQ(run_prime("render --failures --data " + data.string() + " --out " + out.string()).status, 2);
}

}  // namespace

namespace {

TEST(PrimeCliRender, CompareDrawsOneSampleTwiceSideBySide) {
  const fs::path out = scratch_dir("cli_render_compare") / "compare.svg";
  const std::string base = "render --data " + std::string(PRIME_SOURCE_DIR) +
                           "/samples --scene 0088dc2c-9217-4079-8268-11b446dfdc5f --size 400x400 --out " + out.string();
  CliRun r = run_prime(base + " --compare modes");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string svg = read_file(out);
  EXPECT_NE(svg.find("candidate set"), std::string::npos);
  EXPECT_NE(svg.find("PRIME, K selected"), std::string::npos);
  EXPECT_NE(r.out.find("800x400"), std::string::npos) << r.out;
  r = run_prime(base + " --compare ranker");
  ASSERT_EQ(r.status, 0) << r.err;
  svg = read_file(out);
  EXPECT_NE(svg.find("lane-following ranker"), std::string::npos);
  EXPECT_EQ(run_prime(base + " --compare nonsense").status, 2);
}

}  // namespace
