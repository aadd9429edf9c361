// `prime train --init-from MODEL`: fine-tuning starts from another model's weights, of any
// setting but the same architecture. Tiny network on the committed synthetic scenes.
#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kScene = "0088dc2c-9217-4079-8268-11b446dfdc5f";
const std::string kTiny =
    " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32"
    " --param sample.official_targets=0 --param sample.stride_s=8 --param train.max_candidates=16"
    " --param train.batch=4 --epochs 1 --threads 1 --quiet ";

std::string train(const fs::path& out, const std::string& extra) {
  return "train --data " + kSamples + " --out " + out.string() + " --log " + out.string() + ".log.json" + kTiny + extra;
}

// The network's probability of every feasible candidate of one sample.
std::vector<double> scores(const fs::path& model, const std::string& setting) {
  const auto r = run_prime("predict --data " + kSamples + " --scene " + kScene + " --setting " + setting + " --model " +
                           model.string() + " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32");
  EXPECT_EQ(r.status, 0) << r.err;
  if (r.status != 0) return {};
  return nlohmann::json::parse(r.out).at("scores").get<std::vector<double>>();
}

// Relative: an untrained tiny network scores close to uniform, so absolute differences
// are small either way.
double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (a[i] > 0.0 || b[i] > 0.0) d = std::max(d, std::abs(a[i] - b[i]) / std::max(a[i], b[i]));
  return d;
}

TEST(PrimeTrainInit, FineTuningStartsFromTheGivenWeightsNotAFreshNetwork) {
  const fs::path dir = scratch_dir("train_init");
  const fs::path base = dir / "base.pt", tuned = dir / "tuned.pt", fresh = dir / "fresh.pt";
  ASSERT_EQ(run_prime(train(base, "--setting interaction --param train.seed=3")).status, 0);
  // Another seed, and a learning rate that barely moves the weights in one epoch.
  const auto tuned_run =
      run_prime(train(tuned, "--setting interaction --param train.seed=9 --param train.learning_rate=1e-6 --init-from " +
                                 base.string()));
  ASSERT_EQ(tuned_run.status, 0) << tuned_run.err;
  ASSERT_EQ(run_prime(train(fresh, "--setting interaction --param train.seed=9 --param train.learning_rate=1e-6")).status, 0);

  const auto s_base = scores(base, "interaction"), s_tuned = scores(tuned, "interaction"), s_fresh = scores(fresh, "interaction");
  ASSERT_FALSE(s_base.empty());
  const double tuned_off = largest_difference(s_base, s_tuned), fresh_off = largest_difference(s_base, s_fresh);
  // Measured: 7e-4 (scores print to 5 digits) against 1.5e-2.
  EXPECT_LT(tuned_off, 3e-3) << "fresh: " << fresh_off;  // the start was base's weights
  EXPECT_GT(fresh_off, 6e-3) << "tuned: " << tuned_off;  // which a fresh network does not have

  const auto log = nlohmann::json::parse(prime::testing::read_file(fs::path(tuned.string() + ".log.json")));
  EXPECT_EQ(log.at("initialised_from").at("model").get<std::string>(), base.string());
  EXPECT_EQ(log.at("initialised_from").at("setting").at("name").get<std::string>(), "interaction");
}

TEST(PrimeTrainInit, AnotherSettingIsAStartButAnotherArchitectureIsRefused) {
  const fs::path dir = scratch_dir("train_init_setting");
  const fs::path av1 = dir / "av1.pt", interaction = dir / "interaction.pt";
  ASSERT_EQ(run_prime(train(av1, "")).status, 0);
  const auto across = run_prime(train(interaction, "--setting interaction --init-from " + av1.string()));
  ASSERT_EQ(across.status, 0) << across.err;
  const auto log = nlohmann::json::parse(prime::testing::read_file(fs::path(interaction.string() + ".log.json")));
  EXPECT_EQ(log.at("initialised_from").at("setting").at("name").get<std::string>(), "av1");
  EXPECT_EQ(log.at("setting").at("name").get<std::string>(), "interaction");

  const auto wider = run_prime(train(dir / "wider.pt", "--param model.hidden=32 --init-from " + av1.string()));
  EXPECT_NE(wider.status, 0);
  EXPECT_NE(wider.err.find("another architecture"), std::string::npos) << wider.err;
  EXPECT_NE(wider.err.find(av1.string()), std::string::npos) << wider.err;
  EXPECT_FALSE(fs::exists(dir / "wider.pt"));

  const auto regressor = run_prime(train(dir / "r.pt", "--method regressor --init-from " + av1.string()));
  EXPECT_NE(regressor.status, 0);
  EXPECT_NE(regressor.err.find("--init-from"), std::string::npos) << regressor.err;
}

// --mix-settings: another setting's training samples join the run, but the model is
// validated on, chosen for and recorded as --setting's, and refuses the mixed-in one.
TEST(PrimeTrainMixSettings, OtherHorizonsJoinTrainingButTheModelKeepsItsOwnSetting) {
  const fs::path dir = scratch_dir("train_mix");
  const fs::path alone = dir / "alone.pt", mixed = dir / "mixed.pt";
  ASSERT_EQ(run_prime(train(alone, "--setting interaction")).status, 0);
  const auto run = run_prime(train(mixed, "--setting interaction --mix-settings av1"));
  ASSERT_EQ(run.status, 0) << run.err;
  const auto log_alone = nlohmann::json::parse(prime::testing::read_file(fs::path(alone.string() + ".log.json")));
  const auto log = nlohmann::json::parse(prime::testing::read_file(fs::path(mixed.string() + ".log.json")));
  EXPECT_FALSE(log_alone.contains("mixed_settings"));
  ASSERT_EQ(log.at("mixed_settings").size(), 1u);
  const auto& extra = log["mixed_settings"][0];
  EXPECT_EQ(extra.at("setting").at("name").get<std::string>(), "av1");
  EXPECT_GT(extra.at("train_samples").get<int>(), 0);
  EXPECT_GT(extra.at("val_samples_left_out").get<int>(), 0);  // the validation scenes stay unseen
  EXPECT_EQ(log.at("setting").at("name").get<std::string>(), "interaction");
  // Validation is --setting's alone: the same samples as the run without the mix.
  EXPECT_EQ(log.at("split").dump(), log_alone.at("split").dump());
  const std::string tail = " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32";
  EXPECT_EQ(run_prime("predict --data " + kSamples + " --scene " + kScene + " --setting interaction --model " +
                      mixed.string() + tail)
                .status,
            0);
  const auto refused =
      run_prime("predict --data " + kSamples + " --scene " + kScene + " --setting av1 --model " + mixed.string() + tail);
  EXPECT_NE(refused.status, 0);
  EXPECT_NE(refused.err.find("interaction"), std::string::npos) << refused.err;

  for (const auto& [flags, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--setting interaction --mix-settings av7", "unknown setting 'av7'"},
           {"--setting interaction --mix-settings interaction", "the run's own setting"},
           {"--method regressor --mix-settings av2", "--method prime"}}) {
    const auto bad = run_prime(train(dir / "bad.pt", flags));
    EXPECT_NE(bad.status, 0) << flags;
    EXPECT_NE(bad.err.find(expected), std::string::npos) << flags << ": " << bad.err;
  }
  EXPECT_FALSE(fs::exists(dir / "bad.pt"));
}

}  // namespace
