// What a model was trained on, beside what it is scored on: `prime train` records its
// training samples' initial-speed bands in the model file, and `prime eval` breaks its
// metrics down by band and warns where the scored samples lie where the model saw few.
#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using prime::testing::CliRun;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kTiny =
    " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32"
    " --param sample.official_targets=0 --param sample.stride_s=8 --param train.max_candidates=16"
    " --param train.batch=4 --epochs 1 --threads 1 --quiet ";

json model_header(const fs::path& model) {
  std::ifstream in(model);
  std::string tag, header;
  std::getline(in, tag);
  std::getline(in, header);
  return json::parse(header);
}

json eval_json(const std::string& args, CliRun* run = nullptr) {
  const CliRun r = run_prime("eval " + args + " --json");
  EXPECT_EQ(r.status, 0) << args << "\n" << r.err;
  if (run) *run = r;
  return r.status == 0 ? json::parse(r.out) : json::object();
}

std::size_t band_sum(const json& bands) {
  std::size_t n = 0;
  for (const auto& [band, count] : bands.items()) n += count.get<std::size_t>();
  return n;
}

TEST(PrimeTrainTrainingDomain, TheModelRecordsItsTrainingSamplesSpeedsAndEvalReadsThem) {
  const fs::path dir = scratch_dir("training_domain");
  const fs::path model = dir / "tiny.pt";
  const CliRun trained = run_prime("train --data " + kSamples + " --out " + model.string() + " --log " +
                                   (dir / "log.json").string() + kTiny);
  ASSERT_EQ(trained.status, 0) << trained.err;
  const json split = model_header(model).at("notes").at("split");
  ASSERT_TRUE(split.contains("training_domain")) << split.dump(1);
  std::size_t train_samples = 0;
  for (const char* part : {"real", "synthetic"})
    if (split.contains(part)) train_samples += split[part].at("train_samples").get<std::size_t>();
  ASSERT_GT(train_samples, 0u);
  // Every training sample in exactly one band; the validation side in none.
  EXPECT_EQ(band_sum(split["training_domain"].at("speed_bands")), train_samples);
  EXPECT_FALSE(split.contains("loss_weights")) << "train.speed_balance is 0 by default: every sample weighs 1";

  const json r = eval_json("--data " + kSamples + " --model " + model.string() +
                           " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32"
                           " --param sample.official_targets=0 --param sample.stride_s=8 --baselines cv");
  ASSERT_TRUE(r.contains("training_domain")) << r.dump(1).substr(0, 600);
  EXPECT_EQ(r["training_domain"].at("from").get<std::string>(), "recorded in " + model.string());
  EXPECT_EQ(r["training_domain"].at("training_samples").get<std::size_t>(), train_samples);
  // The scored samples' bands are the report's by_speed groups.
  std::size_t scored = 0;
  for (const auto& [band, g] : r.at("by_speed").items()) scored += g.at("samples").get<std::size_t>();
  EXPECT_EQ(scored, r.at("samples").get<std::size_t>());
  EXPECT_EQ(r["training_domain"].at("scored_samples").get<std::size_t>(), scored);
}

// train.speed_balance 1: every speed band of the training side carries the same share of
// the loss, the weights average 1, and the model's notes say so per band.
TEST(PrimeTrainTrainingDomain, SpeedBalanceOneGivesEveryBandTheSameShareOfTheLoss) {
  const fs::path dir = scratch_dir("speed_balance");
  const fs::path model = dir / "tiny.pt";
  const CliRun trained = run_prime("train --data " + kSamples + " --out " + model.string() + " --log " +
                                   (dir / "log.json").string() + kTiny + " --param train.speed_balance=1");
  ASSERT_EQ(trained.status, 0) << trained.err;
  const json split = model_header(model).at("notes").at("split");
  ASSERT_TRUE(split.contains("loss_weights")) << split.dump(1);
  const json& bands = split["loss_weights"].at("bands");
  ASSERT_GE(bands.size(), 2u) << "the sample scenes hold targets of more than one speed band: " << bands.dump();
  std::size_t samples = 0;
  double weighted = 0.0, first_share = -1.0;
  for (const auto& [band, b] : bands.items()) {
    const auto n = b.at("samples").get<std::size_t>();
    const double share = static_cast<double>(n) * b.at("weight").get<double>();
    samples += n;
    weighted += share;
    if (first_share < 0) first_share = share;
    EXPECT_NEAR(share, first_share, 1e-4 * first_share) << band;
    // A recorded band count is the training-domain count of that band.
    EXPECT_EQ(n, split.at("training_domain").at("speed_bands").at(band).get<std::size_t>()) << band;
  }
  EXPECT_EQ(samples, band_sum(split["training_domain"]["speed_bands"]));
  EXPECT_NEAR(weighted, static_cast<double>(samples), 1e-3 * static_cast<double>(samples));
}

// The shipped av2 model was trained on freeway and AV2 windows (the only recordings long
// enough for 5 s + 6 s on the training side): a handful of them start below 6 m/s, while
// INTERACTION EP0's targets mostly wait at its stop lines. Its model file predates the
// record, so eval counts the training side of the split its notes name.
TEST(PrimeCliEvalTrainingDomain, TheAv2ModelWarnsThatItSawFewSlowStartsOnAnUnseenIntersection) {
  PRIME_REQUIRE_SHARED_DATA(data);
  CliRun run;
  const json r = eval_json("--data " + data.string() + " --setting av2 --scenes DR_USA_Intersection_EP0_000 --limit 40 "
                           "--baselines cv", &run);
  const json& domain = r.at("training_domain");
  EXPECT_NE(domain.at("from").get<std::string>().find("counted on the training side of"), std::string::npos) << domain.dump(1);
  EXPECT_TRUE(domain.at("bands")[0].at("under_represented")) << domain.dump(1);  // 0-3 m/s
  EXPECT_LT(domain.at("bands")[0].at("training_samples").get<std::size_t>(), 100u);
  ASSERT_TRUE(domain.at("warning").is_string());
  EXPECT_NE(domain["warning"].get<std::string>().find("0-3 m/s"), std::string::npos);
  EXPECT_NE(run.err.find("eval: warning: targets' initial speed"), std::string::npos) << run.err;
}

// The av1 model trained on hundreds of slow NGSIM and German windows: on the same scenes it
// has no reason to warn, although those windows are a small share of its training set.
TEST(PrimeCliEvalTrainingDomain, TheAv1ModelSawEnoughSlowTrafficToSayNothing) {
  PRIME_REQUIRE_SHARED_DATA(data);
  CliRun run;
  const json r = eval_json("--data " + data.string() + " --scenes DR_USA_Intersection_EP0_000 --limit 40 --baselines cv", &run);
  const json& domain = r.at("training_domain");
  ASSERT_TRUE(domain.contains("bands")) << domain.dump(1);
  EXPECT_GE(domain["bands"][0].at("training_samples").get<std::size_t>(), 100u);
  EXPECT_GT(domain["bands"][0].at("scored_share").get<double>(), 0.10);  // the case the rule is about
  EXPECT_TRUE(domain.at("warning").is_null()) << domain["warning"];
  EXPECT_EQ(run.err.find("eval: warning"), std::string::npos) << run.err;
}

}  // namespace
