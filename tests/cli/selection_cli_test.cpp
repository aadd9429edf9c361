// The command-line papercuts of issue 20: one declaration of the sample-selection options
// for every dataset command, --split, predict --json, fallbacks named by method and source.
#include "cli_runner.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using prime::testing::CliRun;
using prime::testing::run_prime;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

json run_json(const std::string& args) {
  const CliRun r = run_prime(args);
  EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
  return json::parse(r.out, nullptr, false);
}

std::vector<std::string> scene_ids() {
  std::vector<std::string> ids;
  for (const auto& s : run_json("data ls --data " + kSamples + " --json")) ids.push_back(s["id"]);
  return ids;
}

TEST(PrimeCliSelection, EveryDatasetCommandTakesTheSameSelectionOptions) {
  for (const std::string command : {"eval", "generate", "render", "experiment tracking", "experiment ablation"}) {
    const CliRun help = run_prime(command + " --help");
    ASSERT_EQ(help.status, 0) << command;
    for (const char* option : {"--scenes", "--limit", "--shard", "--split", "--split-file"})
      EXPECT_NE(help.out.find(option), std::string::npos) << command << " lacks " << option;
  }
}

TEST(PrimeCliSelection, GenerateStatsTakesScenesLimitAndSplit) {
  const auto ids = scene_ids();
  ASSERT_GE(ids.size(), 3u);
  const json two = run_json("generate --stats --data " + kSamples + " --scenes " + ids[0] + "," + ids[1] + " --json");
  EXPECT_EQ(two["scenes"]["selected"], 2);
  const json limited = run_json("generate --stats --data " + kSamples + " --limit 3 --json");
  EXPECT_EQ(limited["samples"], 3);

  const fs::path dir = prime::testing::scratch_dir("cli_split");
  const std::string split = (dir / "split.json").string();
  prime::testing::write_file(split, json{{"name", "test"}, {"doc", "first scene held out"},
                                         {"train", std::vector<std::string>(ids.begin() + 1, ids.end())},
                                         {"val", {ids[0]}}}.dump());
  const json val = run_json("generate --stats --data " + kSamples + " --split val --split-file " + split + " --json");
  EXPECT_EQ(val["scenes"]["selected"], 1);
  const json train = run_json("generate --stats --data " + kSamples + " --split train --split-file " + split + " --json");
  EXPECT_EQ(train["scenes"]["selected"], ids.size() - 1);
  const json all = run_json("generate --stats --data " + kSamples + " --json");
  EXPECT_EQ(val["samples"].get<int>() + train["samples"].get<int>(), all["samples"].get<int>());

  // The same selection through eval: the val part is the first scene's samples.
  const json eval = run_json("eval --data " + kSamples + " --model " + kModel + " --split val --split-file " + split +
                             " --baselines cv --json");
  EXPECT_EQ(eval["samples"], val["samples"]);

  const CliRun bad = run_prime("eval --data " + kSamples + " --split test --split-file " + split);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("train or val"), std::string::npos) << bad.err;
  const CliRun missing = run_prime("eval --data " + kSamples + " --split val --split-file " + (dir / "none.json").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
}

TEST(PrimeCliPredict, AcceptsJsonLikeEveryReportCommandAndSaysSoInItsHelp) {
  const auto ids = scene_ids();
  const CliRun plain = run_prime("predict --data " + kSamples + " --scene " + ids[0] + " --model " + kModel);
  const CliRun with_json = run_prime("predict --data " + kSamples + " --scene " + ids[0] + " --model " + kModel + " --json");
  ASSERT_EQ(with_json.status, 0) << with_json.err;
  const json a = json::parse(plain.out), b = json::parse(with_json.out);
  a.at("trajectories");
  EXPECT_EQ(a["trajectories"], b["trajectories"]);
  // Each mode carries what its probability was made of (mode_calibration.h), most probable first.
  double previous = 1.0;
  for (const auto& t : a["trajectories"]) {
    EXPECT_GE(t.at("mass").get<double>(), 0.0);
    EXPECT_GT(t.at("spread_m").get<double>(), 0.0);
    EXPECT_LE(t.at("probability").get<double>(), previous);
    previous = t["probability"].get<double>();
  }
  EXPECT_NE(run_prime("predict --help").out.find("--json"), std::string::npos);
}

TEST(PrimeCliEval, FallbacksToCvAreCountedByMethodAndSourceAndNamed) {
  // A curvature limit so tight that some samples keep no feasible candidate (and no
  // reference path from the target's own state to fall back on, nor stopping profiles,
  // whose d(s) keeps a creeping car's offset within any curvature limit).
  const std::string args = "eval --data " + kSamples + " --model " + kModel +
                           " --baselines cv,ranker --param constraints.max_curvature=0.05 --param sampling.state_fallback=0"
                           " --param sampling.stop_profiles=0";
  const json r = run_json(args + " --json");
  const std::size_t n = r["prime_fallbacks_to_cv"];
  ASSERT_GT(n, 0u);
  EXPECT_EQ(r["fallbacks_to_cv"]["prime"]["synthetic"], n);
  EXPECT_EQ(r["fallbacks_to_cv"]["ranker"]["synthetic"], n);  // both start from the same empty set
  EXPECT_FALSE(r["fallbacks_to_cv"].contains("cv"));
  const CliRun table = run_prime(args);
  ASSERT_EQ(table.status, 0) << table.err;
  EXPECT_NE(table.out.find("fell back to CV"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("ranker     synthetic " + std::to_string(n)), std::string::npos) << table.out;
}

TEST(PrimeCliSettings, TheInteractionSettingIsOneSecondObservedAndThreePredicted) {
  const auto ids = scene_ids();
  // No PRIME model is shipped for this setting: the AV1 one is refused, and the refusal names
  // the preset's horizons.
  const CliRun refused = run_prime("eval --data " + kSamples + " --model " + kModel + " --setting interaction --limit 3");
  EXPECT_NE(refused.status, 0);
  EXPECT_NE(refused.err.find("interaction (1 s observed + 3 s future, 0.1 s steps)"), std::string::npos) << refused.err;
  // The generator takes the setting as it is: its coverage report states the horizons.
  const json stats = run_json("generate --stats --data " + kSamples + " --setting interaction --limit 3 --json");
  ASSERT_FALSE(stats.is_discarded());
  EXPECT_DOUBLE_EQ(stats["setting"]["history_s"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(stats["setting"]["future_s"].get<double>(), 3.0);
  const CliRun bad = run_prime("generate --data " + kSamples + " --scene " + ids[0] + " --setting av3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("interaction"), std::string::npos) << bad.err;
}

}  // namespace

namespace {

// A scene recorded at 5 Hz (inD, Aachen Bendplatz) gives samples on the benchmark's 10 Hz
// grid, and every method, the learned regressor with its fixed 30-step head included,
// scores them: one odd rate never ends a dataset run.
TEST(PrimeCliEval, ARecordingAtAnotherRateIsScoredOnTheBenchmarkGridByEveryMethod) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const std::string scene = "DEU_AachenBendplatz-1_90_T-300";
  const json r = run_json("eval --data " + (data / "commonroad" / "germany").string() + " --scenes " + scene +
                          " --model " + kModel + " --baselines cv,regressor --limit 8 --json");
  ASSERT_FALSE(r.is_discarded());
  EXPECT_EQ(r["samples"], 8);
  EXPECT_TRUE(r["samples_failed"].empty()) << r["samples_failed"].dump();
  for (const char* method : {"prime", "cv", "regressor"})
    EXPECT_GT(r["methods"][method]["minFDE6"].get<double>(), 0.0) << method;
  EXPECT_EQ(r["methods"]["prime"]["infeasible"].get<double>(), 0.0);
}

}  // namespace
