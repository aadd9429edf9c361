// prime experiment curves: training logs in, their per-epoch series out (JSON and SVG), and a
// log that is not one named by file and field.
#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using prime::testing::run_prime;

fs::path write_log(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// Validation every other epoch, as `prime train --validate-every 2` logs it.
const char* kTwoEpochsValidatedOnce = R"({"model_epoch": 2, "epochs": [
  {"epoch": 1, "train_loss": 3.0},
  {"epoch": 2, "train_loss": 2.5, "val_loss": 4.0, "val_real": {"MR6": 0.25, "minFDE6": 1.5, "samples": 8}}]})";
const char* kThreeEpochs = R"({"epochs": [
  {"epoch": 1, "train_loss": 2.0, "val_loss": 3.5, "val_real": {"MR6": 0.5, "minFDE6": 2.0}},
  {"epoch": 2, "train_loss": 1.9, "val_loss": 3.0, "val_real": {"MR6": 0.375, "minFDE6": 1.75}},
  {"epoch": 3, "train_loss": 1.8, "val_loss": 3.25, "val_real": {"MR6": 0.375, "minFDE6": 1.8}}]})";

TEST(PrimeExperimentCurves, EveryLoggedValueIsInTheJsonAndTheSvgAndUnmeasuredOnesAreNull) {
  const fs::path dir = prime::testing::scratch_dir("experiment_curves");
  const fs::path a = write_log(dir, "a.json", kTwoEpochsValidatedOnce), b = write_log(dir, "b.json", kThreeEpochs);
  const auto run = run_prime("experiment curves --logs " + a.string() + "," + b.string() + " --names Base,full --out " +
                             (dir / "out").string() + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["name"], "Base");
  EXPECT_EQ(j["runs"][0]["model_epoch"], 2);
  EXPECT_TRUE(j["runs"][0]["val_minFDE6"][0].is_null());
  EXPECT_DOUBLE_EQ(j["runs"][0]["val_minFDE6"][1].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["runs"][1]["val_MR6"][1].get<double>(), 0.375);
  EXPECT_EQ(j["runs"][1]["epochs"], nlohmann::json::parse("[1, 2, 3]"));
  EXPECT_EQ(nlohmann::json::parse(prime::testing::read_file(dir / "out" / "curves.json"))["runs"], j["runs"]);
  const std::string svg = prime::testing::read_file(dir / "out" / "curves.svg");
  // Base was validated at epoch 2 only: one minFDE6 marker, none at epoch 1.
  EXPECT_NE(svg.find("data-category=\"2\" data-series=\"Base\" data-value=\"1.5\""), std::string::npos);
  EXPECT_EQ(svg.find("data-category=\"1\" data-series=\"Base\""), std::string::npos);
  EXPECT_NE(svg.find("data-category=\"3\" data-series=\"full\" data-value=\"1.8\""), std::string::npos);
  // The table names the epoch that validated best.
  const auto table = run_prime("experiment curves --logs " + b.string() + " --out " + (dir / "out2").string());
  ASSERT_EQ(table.status, 0) << table.err;
  EXPECT_NE(table.out.find("1.750 (  2)"), std::string::npos) << table.out;
}

TEST(PrimeExperimentCurves, ALogThatIsNotOneIsNamedByFileAndField) {
  const fs::path dir = prime::testing::scratch_dir("experiment_curves_bad");
  const fs::path bad = write_log(dir, "bad.json", R"({"epochs": [{"epoch": 1, "train_loss": "low"}]})");
  auto run = run_prime("experiment curves --logs " + bad.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("bad.json: epochs[0].train_loss: expected a number"), std::string::npos) << run.err;
  const fs::path order = write_log(dir, "order.json", R"({"epochs": [{"epoch": 2}, {"epoch": 1}]})");
  run = run_prime("experiment curves --logs " + order.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("epochs[1].epoch: expected epochs in increasing order"), std::string::npos) << run.err;
  const fs::path huge = write_log(dir, "huge.json", R"({"epochs": [{"epoch": 4000000000}]})");
  run = run_prime("experiment curves --logs " + huge.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("epochs[0].epoch: expected a whole number in [1, 1000]"), std::string::npos) << run.err;
  const fs::path text = write_log(dir, "text.json", "epoch 1: loss 2");
  run = run_prime("experiment curves --logs " + text.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("text.json: not JSON"), std::string::npos) << run.err;
  run = run_prime("experiment curves --logs " + bad.string() + "," + order.string() + " --names one --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("--names gives 1 names for 2 logs"), std::string::npos) << run.err;
}

}  // namespace
