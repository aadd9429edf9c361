// Finished runs read back for browsing (pipeline/run_records.h): a shard folder gives exactly
// the records its jobs wrote, in sample order; a folder with a missing or unfinished shard, a
// lone shard file, a malformed per-sample line and a run made on other data are refused with
// the file (and line) named; imported predictions are scored as `prime eval --import` scores
// them, so a method's own forecasts imported reproduce its records.
#include "io/av2_submission.h"
#include "pipeline/run_records.h"
#include "pipeline/run_records_fixture.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace prime;
using namespace prime::pipeline;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(RunRecords, AShardFolderGivesTheRecordsItsJobsWroteInSampleOrder) {
  const fs::path dir = prime::testing::scratch_dir("run_records/shards");
  const auto made = prime::testing::make_shard_run(dir, kSamples, 12);
  ASSERT_EQ(made.records.size(), 12u);
  const RunRecords run = read_run(dir.string());
  EXPECT_EQ(run.source, RunSource::Shards);
  EXPECT_EQ(run.files.size(), 3u);
  EXPECT_EQ(run.methods, made.methods);
  EXPECT_EQ(run.run, made.run);
  ASSERT_EQ(run.records.size(), made.records.size());
  for (std::size_t i = 0; i < run.records.size(); ++i) EXPECT_EQ(run.records[i], made.records[i]) << "record " << i;
  EXPECT_EQ(run.date.size(), 20u);  // 2026-12-16T08:55:46Z
  const io::DatasetIndex index = index_or_fail(kSamples);
  EXPECT_NO_THROW(check_run_data(run, index));
}

TEST(RunRecords, AFolderWithAMissingShardIsRefusedNamingIt) {
  const fs::path dir = prime::testing::scratch_dir("run_records/missing");
  prime::testing::make_shard_run(dir, kSamples, 9);
  fs::remove(dir / "eval-shard-1-of-3.jsonl");
  const std::string why = message_of([&] { read_run(dir.string()); });
  EXPECT_NE(why.find("shard 1 of 3 is missing"), std::string::npos) << why;
  EXPECT_NE(why.find(dir.string()), std::string::npos) << why;
}

TEST(RunRecords, AShardWithoutItsEndLineIsRefusedAsUnfinished) {
  const fs::path dir = prime::testing::scratch_dir("run_records/unfinished");
  prime::testing::make_shard_run(dir, kSamples, 9);
  const fs::path file = dir / "eval-shard-2-of-3.jsonl";
  std::string text = prime::testing::read_file(file);
  text.erase(text.rfind("{\"end\""));
  prime::testing::write_file(file, text);
  const std::string why = message_of([&] { read_run(dir.string()); });
  EXPECT_NE(why.find(file.string()), std::string::npos) << why;
  EXPECT_NE(why.find("did not finish"), std::string::npos) << why;
}

TEST(RunRecords, ALoneShardFileIsRefusedPointingAtItsFolder) {
  const fs::path dir = prime::testing::scratch_dir("run_records/lone");
  prime::testing::make_shard_run(dir, kSamples, 6);
  const std::string why = message_of([&] { read_run((dir / "eval-shard-0-of-3.jsonl").string()); });
  EXPECT_NE(why.find("give its folder " + dir.string()), std::string::npos) << why;
}

TEST(RunRecords, APerSampleFileKeepsItsRecordsAndNamesABadLine) {
  const fs::path dir = prime::testing::scratch_dir("run_records/per_sample");
  const auto made = prime::testing::make_shard_run(dir / "shards", kSamples, 6);
  std::string text;
  for (auto it = made.records.rbegin(); it != made.records.rend(); ++it) text += it->dump() + "\n";  // any order
  prime::testing::write_file(dir / "run.jsonl", text);
  const RunRecords run = read_run((dir / "run.jsonl").string());
  EXPECT_EQ(run.source, RunSource::PerSample);
  EXPECT_EQ(run.methods, made.methods);
  ASSERT_EQ(run.records.size(), made.records.size());
  for (std::size_t i = 0; i < run.records.size(); ++i) EXPECT_EQ(run.records[i], made.records[i]);

  prime::testing::write_file(dir / "bad.jsonl", made.records[0].dump() + "\n{\"index\": 1, \"scene\": \"x\"}\n");
  const std::string why = message_of([&] { read_run((dir / "bad.jsonl").string()); });
  EXPECT_NE(why.find("bad.jsonl: line 2"), std::string::npos) << why;
  EXPECT_NE(why.find("\"target\""), std::string::npos) << why;
}

TEST(RunRecords, ARunMadeOnOtherDataIsRefused) {
  const fs::path dir = prime::testing::scratch_dir("run_records/other_data");
  prime::testing::make_shard_run(dir, kSamples, 6);
  const RunRecords run = read_run(dir.string());
  const fs::path other = prime::testing::scratch_dir("run_records/other_data_root");
  fs::create_directory_symlink(fs::path(kSamples) / "scenes" / run.records[0]["scene"].get<std::string>(),
                               other / run.records[0]["scene"].get<std::string>());
  const std::string why = message_of([&] { check_run_data(run, index_or_fail(other.string())); });
  EXPECT_NE(why.find("made on --data " + kSamples), std::string::npos) << why;
  EXPECT_NE(why.find("serves " + other.string()), std::string::npos) << why;
}

TEST(RunRecords, ImportedForecastsOfAMethodReproduceItsRecords) {
  // Constant velocity's own forecasts in the exchange form, imported: the same metrics.
  const fs::path dir = prime::testing::scratch_dir("run_records/imported");
  const io::DatasetIndex index = index_or_fail(kSamples);
  const ParamSet params = default_params();
  const RunSettings settings = RunSettings::from(params);
  const MethodSet cv({"cv"}, MethodModels{});
  SampleFilter filter;
  filter.limit = 8;
  std::vector<json> records;
  std::string lines;
  for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
        std::map<std::string, Forecast> forecasts;
        records.push_back(evaluate_sample(scene, sample, i, cv, settings, &forecasts));
        lines += prediction_line(scene.id, sample.target_id, sample.t0, forecasts.at("cv")).dump() + "\n";
      },
      "test");
  prime::testing::write_file(dir / "cv_predictions.jsonl", lines);
  RunRecords run = read_run((dir / "cv_predictions.jsonl").string());
  EXPECT_EQ(run.source, RunSource::Exchange);
  EXPECT_EQ(run.methods, std::vector<std::string>{"cv_predictions"});
  score_imported_run(run, index, settings, json::object());
  ASSERT_EQ(run.records.size(), records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(run.records[i]["index"], records[i]["index"]);
    EXPECT_EQ(run.records[i]["methods"]["cv_predictions"], records[i]["methods"]["cv"]) << "sample " << i;
    EXPECT_EQ(run.records[i]["oracle_fde"], records[i]["oracle_fde"]);
  }
  EXPECT_EQ(run.run["import"], (dir / "cv_predictions.jsonl").string());

  // A prediction for a window the dataset does not give is named, not dropped.
  json stray = json::parse(lines.substr(0, lines.find('\n')));
  stray["t0"] = 3;
  prime::testing::write_file(dir / "stray.jsonl", lines + stray.dump() + "\n");
  RunRecords strays = read_run((dir / "stray.jsonl").string());
  const std::string why = message_of([&] { score_imported_run(strays, index, settings, json::object()); });
  EXPECT_NE(why.find("no sample " + sample_key(stray["scene"], stray["target"], 3)), std::string::npos) << why;
}

TEST(RunRecords, AnAv2SubmissionIsARunScoredOnItsScenarios) {
  // Constant velocity's focal-track forecasts at the AV2 setting, written as a challenge
  // submission: the run holds one record per focal track with cv's own metrics.
  const fs::path dir = prime::testing::scratch_dir("run_records/submission");
  const io::DatasetIndex index = index_or_fail(kSamples);
  ParamSet params = default_params();
  apply_setting(params, "av2");
  const RunSettings settings = RunSettings::from(params);
  const MethodSet cv({"cv"}, MethodModels{});
  SampleFilter filter;
  filter.limit = 10;
  std::map<std::string, json> focal_records;
  std::vector<io::SubmissionForecast> submission;
  for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
        if (sample.origin != SampleOrigin::Focal) return;
        std::map<std::string, Forecast> forecasts;
        focal_records[sample_key(scene.id, sample.target_id, sample.t0)] = evaluate_sample(scene, sample, i, cv, settings, &forecasts);
        submission.push_back({scene.id, sample.target_id, forecasts.at("cv").trajectories, forecasts.at("cv").probabilities});
      },
      "test");
  ASSERT_GE(submission.size(), 2u);
  io::write_av2_submission_file((dir / "cv.parquet").string(), submission);
  RunRecords run = read_run((dir / "cv.parquet").string());
  EXPECT_EQ(run.source, RunSource::Submission);
  score_imported_run(run, index, settings, json::object());
  ASSERT_EQ(run.records.size(), submission.size());
  for (const json& r : run.records) {
    const json& expected = focal_records.at(sample_key(r["scene"], r["target"], r["t0"]));
    EXPECT_EQ(r["methods"]["cv"], expected["methods"]["cv"]) << r["scene"];
  }
}

}  // namespace
