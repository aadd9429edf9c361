// prime eval, its shards and merge, generate --stats shards, and the experiment commands,
// run end to end on the committed synthetic samples (no ../shared needed).
#include "cli_runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using prime::testing::CliRun;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

json run_json(const std::string& args) {
  const CliRun r = run_prime(args);
  EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
  try {
    return json::parse(r.out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << args << ": stdout is not one JSON document: " << e.what() << "\n" << r.out.substr(0, 400);
    return json::object();
  }
}

TEST(PrimeCliEval, TableOneColumnsForEveryMethodOnATinySet) {
  const json r = run_json("eval --data " + kSamples + " --model " + kModel + " --limit 12 --json");
  EXPECT_EQ(r["samples"], 12);
  for (const char* m : {"prime", "cv", "ranker"})
    for (const char* k : {"minADE1", "minFDE1", "MR1", "minADE6", "minFDE6", "p_minADE6", "p_minFDE6", "brier_minFDE6",
                          "MR6", "infeasible"}) {
      ASSERT_TRUE(r["methods"][m].contains(k)) << m << " " << k;
      EXPECT_GE(r["methods"][m][k].get<double>(), 0.0);
    }
  // Six trajectories can only do better than the most likely one.
  EXPECT_LE(r["methods"]["prime"]["minFDE6"].get<double>(), r["methods"]["prime"]["minFDE1"].get<double>());
  // CV has one trajectory of probability 1: -log 1 = 0 is added.
  EXPECT_DOUBLE_EQ(r["methods"]["cv"]["p_minFDE6"].get<double>(), r["methods"]["cv"]["minFDE6"].get<double>());
  // Synthetic scenes are reported apart, and here they are all there is.
  EXPECT_EQ(r["by_source"]["synthetic"]["samples"], 12);
  EXPECT_FALSE(r["by_source"].contains("real"));
}

TEST(PrimeCliEval, MergedShardsEqualASingleRunExactly) {
  const fs::path dir = scratch_dir("eval_shards");
  const std::string common = "eval --data " + kSamples + " --model " + kModel + " --limit 15 --json";
  const json single = run_json(common);
  for (int i = 0; i < 3; ++i) {
    const json part = run_json(common + " --shard " + std::to_string(i) + "/3 --out " + dir.string());
    EXPECT_EQ(part["samples"], 5) << "shard " << i;  // 15 samples, every third
    EXPECT_TRUE(fs::exists(dir / ("eval-shard-" + std::to_string(i) + "-of-3.jsonl")));
  }
  json merged = run_json("eval --merge " + dir.string() + " --json");
  EXPECT_EQ(merged["shard"], "merged 3 shards");
  json a = single, b = merged;
  a.erase("shard");
  b.erase("shard");
  EXPECT_EQ(a, b) << "single:\n" << a.dump(1) << "\nmerged:\n" << b.dump(1);
}

TEST(PrimeCliEval, MergeRefusesMissingForeignOrUnfinishedShards) {
  const fs::path dir = scratch_dir("eval_shards_bad");
  const std::string common = "eval --data " + kSamples + " --model " + kModel + " --limit 4 --baselines cv";
  ASSERT_EQ(run_prime(common + " --shard 0/2 --out " + dir.string()).status, 0);
  CliRun r = run_prime("eval --merge " + dir.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("shard 1 of 2 is missing"), std::string::npos) << r.err;

  // Shard 1 of another run (other tunables) must not be merged with it.
  ASSERT_EQ(run_prime(common + " --shard 1/2 --param constraints.max_speed=20 --out " + dir.string()).status, 0)
      << "the tunable name may have changed: see prime params";
  r = run_prime("eval --merge " + dir.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("differs"), std::string::npos) << r.err;

  // A job killed mid-way leaves a file without its end line.
  ASSERT_EQ(run_prime(common + " --shard 1/2 --out " + dir.string()).status, 0);
  const fs::path file = dir / "eval-shard-1-of-2.jsonl";
  std::string text = prime::testing::read_file(file);
  text.erase(text.rfind("{\"end\""));
  prime::testing::write_file(file, text);
  r = run_prime("eval --merge " + dir.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("no end line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("eval-shard-1-of-2.jsonl"), std::string::npos) << r.err;
}

TEST(PrimeCliEval, ABadShardArgumentIsAUsageError) {
  for (const char* bad : {"3/3", "1", "a/b", "-1/2", "1/0"}) {
    const CliRun r = run_prime("eval --data " + kSamples + " --shard " + std::string(bad));
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("--shard expects I/N"), std::string::npos) << r.err;
  }
}

TEST(PrimeCliGenerate, StatsShardsMergeToTheSingleRunsCoverage) {
  const fs::path dir = scratch_dir("generate_shards");
  const std::string common = "generate --stats --data " + kSamples + " --limit 10 --json";
  json single = run_json(common);
  for (int i = 0; i < 2; ++i) run_json(common + " --shard " + std::to_string(i) + "/2 --out " + dir.string());
  json merged = run_json("generate --stats --merge " + dir.string() + " --json");
  // Everything but the timings, which differ from run to run.
  for (json* j : {&single, &merged})
    for (const char* k : {"shard", "time_per_target_ms", "time_per_target_ms_median", "candidates_per_ms"}) j->erase(k);
  EXPECT_EQ(single, merged);
  EXPECT_EQ(merged["samples"], 10);
}

TEST(PrimeCliExperiment, TrackingReportsEveryRateAndTheRelativeIncrease) {
  const fs::path dir = scratch_dir("experiment_tracking");
  const json r = run_json("experiment tracking --data " + kSamples + " --model " + kModel +
                          " --baselines cv,ranker --limit 8 --drop-rates 0,0.3,0.6 --json --out " + dir.string());
  EXPECT_EQ(r["drop_rates"].size(), 3u);
  EXPECT_EQ(r["headline_source"], "synthetic");
  const json& s = r["sources"]["synthetic"];
  EXPECT_EQ(s["samples"], 8);
  for (const char* m : {"prime", "cv", "ranker"}) {
    const json& series = s["methods"][m];
    ASSERT_EQ(series["MR6"].size(), 3u) << m;
    ASSERT_EQ(series["minFDE6"].size(), 3u) << m;
    const double at0 = series["minFDE6"][0].get<double>(), last = series["minFDE6"][2].get<double>();
    EXPECT_NEAR(series["relative_increase_minFDE6"].get<double>(), (last - at0) / at0, 1e-12) << m;
  }
  // Rate 0 is the plain evaluation of the same samples.
  const json plain = run_json("eval --data " + kSamples + " --model " + kModel + " --baselines cv,ranker --limit 8 --json");
  EXPECT_EQ(r["reports"][0]["methods"], plain["methods"]);
  // Dropping history points changes what the state estimate sees.
  EXPECT_NE(s["methods"]["cv"]["minFDE6"][0], s["methods"]["cv"]["minFDE6"][2]);
  EXPECT_TRUE(fs::exists(dir / "tracking.json"));
  const std::string svg = prime::testing::read_file(dir / "tracking.svg");
  EXPECT_NE(svg.find("data-series=\"prime\""), std::string::npos);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
}

TEST(PrimeCliExperiment, AblationNamesVariantsFromTheirArchitectureAndCountsParameters) {
  const fs::path dir = scratch_dir("experiment_ablation");
  const json r = run_json("experiment ablation --data " + kSamples + " --models " + kModel + "," + kModel +
                          " --limit 4 --json --out " + dir.string());
  ASSERT_EQ(r["variants"].size(), 2u);
  EXPECT_EQ(r["variants"][0]["name"], "full (prime)");  // one architecture twice: told apart by file
  EXPECT_GT(r["variants"][0]["parameters"].get<double>(), 1e5);
  EXPECT_EQ(r["variants"][0]["by_source"], r["variants"][1]["by_source"]);  // the same model twice
  for (const char* k : {"p_minADE6", "p_minFDE6", "MR6"})
    EXPECT_TRUE(r["variants"][0]["by_source"]["synthetic"].contains(k)) << k;
  EXPECT_TRUE(fs::exists(dir / "ablation.svg"));
  // The same model twice differs by nothing, and the interval says so.
  EXPECT_EQ(r["paired_differences"]["reference"], "full (prime)");
  ASSERT_TRUE(r["variants"][0].contains("vs_reference")) << r["variants"][0].dump();
  EXPECT_FALSE(r["variants"][1].contains("vs_reference"));
  const json& d = r["variants"][0]["vs_reference"];
  EXPECT_EQ(d["samples"], r["variants"][0]["samples"]);  // --limit 4, every one scored
  for (const char* k : {"MR6", "minFDE6", "MR1", "minFDE1"})
    for (const char* q : {"mean", "low", "high"}) EXPECT_EQ(d[k][q].get<double>(), 0.0) << k << " " << q;
  const CliRun bad = run_prime("experiment ablation --data " + kSamples + " --models /nonexistent.pt --out " + dir.string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("/nonexistent.pt"), std::string::npos) << bad.err;
}

// experiment calibrate: a fit that lowers its own objective from where it starts, and
// top-pick metrics that are exactly what `prime eval` reports with the same powers.
TEST(PrimeCliExperiment, CalibrateFitsTheModeProbabilitiesAndAgreesWithEval) {
  const fs::path dir = scratch_dir("experiment_calibrate");
  const std::string powers = " --param predict.mass_power=0.9 --param predict.spread_power=0.7";
  const json r = run_json("experiment calibrate --data " + kSamples + " --model " + kModel + " --limit 24 --json --out " +
                          dir.string() + powers);
  ASSERT_TRUE(r.contains("fit")) << r.dump();
  EXPECT_EQ(r["start"]["mass_power"].get<double>(), 0.9);
  EXPECT_EQ(r["start"]["spread_power"].get<double>(), 0.7);
  EXPECT_LE(r["fit"]["log_loss"].get<double>(), r["start"]["log_loss"].get<double>());
  EXPECT_TRUE(r["fit"]["converged"].get<bool>());
  EXPECT_EQ(r["samples"], 24);
  EXPECT_EQ(r["by_source"]["all"]["samples"], 24);
  EXPECT_NE(r["flags"].get<std::string>().find("--param predict.spread_power="), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "calibration.json"));
  const json e = run_json("eval --data " + kSamples + " --model " + kModel + " --limit 24 --json" + powers);
  EXPECT_NEAR(r["by_source"]["all"]["start"]["MR1"].get<double>(), e["methods"]["prime"]["MR1"].get<double>(), 1e-9);
  EXPECT_NEAR(r["by_source"]["all"]["start"]["minFDE1"].get<double>(), e["methods"]["prime"]["minFDE1"].get<double>(),
              1e-6);
}

}  // namespace

namespace {

TEST(PrimeCliEval, AnAv2SubmissionScoresExactlyLikeThePredictionsItWasWrittenFrom) {
  const fs::path dir = scratch_dir("eval_submission");
  const std::string file = (dir / "submission.parquet").string();
  const std::string records = (dir / "imported.jsonl").string();
  // The AV2 setting's own model: the AV1 one refuses a 6 s horizon.
  const std::string common = "eval --data " + kSamples + " --model " + std::string(PRIME_SOURCE_DIR) +
                             "/samples/model/prime_av2.pt --setting av2 --limit 6 --baselines cv";
  run_json(common + " --submission " + file + " --json");
  ASSERT_TRUE(fs::exists(file));
  const json scored = run_json(common + " --import " + file + " --import-name submitted --per-sample " + records + " --json");
  // The single-agent challenge file holds the focal track of each scenario: every other
  // scored agent is missing from it, and every focal one scores exactly as PRIME did
  // (parquet keeps every double).
  std::size_t imported = 0, missing = 0;
  std::set<std::string> scenarios;
  std::ifstream in(records);
  for (std::string line; std::getline(in, line);) {
    const json r = json::parse(line);
    if (r["imported_missing"].get<bool>()) {
      ++missing;
      continue;
    }
    ++imported;
    EXPECT_TRUE(scenarios.insert(r["scene"].get<std::string>()).second) << "two forecasts for " << r["scene"];
    json submitted = r["methods"]["submitted"], prime = r["methods"]["prime"];
    EXPECT_EQ(submitted, prime) << line;
  }
  EXPECT_GT(imported, 0u);
  EXPECT_GT(missing, 0u);  // the samples' scenes have scored agents beside the focal one
  EXPECT_EQ(scored["imported_missing"], missing);
}

TEST(PrimeCliEval, ALongLogCannotBeWrittenAsAnAv2Submission) {
  PRIME_REQUIRE_SHARED_DATA(data);
  // An NGSIM log has several windows per (scenario, track); a submission holds one.
  const fs::path dir = scratch_dir("eval_submission_log");
  const CliRun several = run_prime("eval --data " + data.string() + " --model " + std::string(PRIME_SOURCE_DIR) +
                                   "/samples/model/prime_av2.pt --setting av2 --scenes USA_US101-24_2_T-1 --limit 40 --baselines cv --submission " +
                                   (dir / "s.parquet").string());
  EXPECT_EQ(several.status, 2) << several.err;
  EXPECT_NE(several.err.find("one forecast per (scenario, track)"), std::string::npos) << several.err;
  EXPECT_FALSE(fs::exists(dir / "s.parquet"));
}

}  // namespace

namespace {

const std::string kRegressor = std::string(PRIME_SOURCE_DIR) + "/samples/model/regressor.pt";

TEST(PrimeCliEval, ExportedPredictionsScoreExactlyLikePrimeWhenImportedAndABadLineIsNamed) {
  const fs::path dir = scratch_dir("eval_exchange");
  const std::string file = (dir / "prime.jsonl").string();
  const std::string common = "eval --data " + kSamples + " --model " + kModel + " --limit 8 --baselines cv";
  const json written = run_json(common + " --export " + file + " --json");
  const json scored = run_json(common + " --import " + file + " --import-name other --json");
  EXPECT_EQ(scored["imported_missing"], 0);
  // The exchange form writes each double as the shortest decimal that reads back as the
  // same double: import(export(x)) reproduces every metric and the curvature audit exactly.
  const json& prime = written["methods"]["prime"];
  ASSERT_EQ(prime.size(), 10u);
  for (const auto& [k, v] : prime.items()) EXPECT_EQ(scored["methods"]["other"][k], v) << k;
  for (const auto& [source, g] : written["by_source"].items())
    EXPECT_EQ(scored["by_source"][source]["methods"]["other"], g["methods"]["prime"]) << source;

  std::string text = prime::testing::read_file(file);
  text.insert(text.find('\n') + 1, "{\"scene\": \"x\", \"trajectories\": 3}\n");
  prime::testing::write_file(dir / "bad.jsonl", text);
  const CliRun bad = run_prime(common + " --import " + (dir / "bad.jsonl").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find("bad.jsonl: line 2"), std::string::npos) << bad.err;
}

TEST(PrimeCliEval, TheLearnedRegressorAndNnMapStandBesideTheOthers) {
  // nn learns from the scenes a run does not evaluate: evaluate two, learn from the rest.
  const std::string scenes = "0088dc2c-9217-4079-8268-11b446dfdc5f,04611213-9462-45f5-8436-2726a3052067";
  const json r = run_json("eval --data " + kSamples + " --model " + kModel + " --regressor " + kRegressor +
                          " --baselines cv,regressor,nn --scenes " + scenes + " --json");
  EXPECT_EQ(r["samples"], 5);
  EXPECT_EQ(r["regressor_model"], kRegressor);
  for (const char* m : {"regressor", "nn"}) {
    const json& x = r["methods"][m];
    EXPECT_GT(x["minFDE1"].get<double>(), 0.0) << m;
    EXPECT_LE(x["minFDE6"].get<double>(), x["minFDE1"].get<double>()) << m;
    EXPECT_GE(x["infeasible"].get<double>(), 0.0) << m;
  }
  // Without a held-out split nn would find every query in its own library.
  const CliRun all = run_prime("eval --data " + kSamples + " --model " + kModel + " --baselines nn --limit 2");
  EXPECT_EQ(all.status, 2);
  EXPECT_NE(all.err.find("--held-out or --scenes"), std::string::npos) << all.err;
}

}  // namespace
