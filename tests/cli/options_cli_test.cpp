// The command line's declared options (cli/options.h on CLI11), as users meet them: a bad
// value is refused before any work starts, naming the option, the value and what was
// expected; --help is generated from the same declarations, tunable shortcuts included.
#include "cli_runner.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace {

using nlohmann::json;
using prime::testing::CliRun;
using prime::testing::run_prime;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

struct Refusal {
  std::string args;
  std::string message;  // what stderr must say
};

void expect_refused(const std::vector<Refusal>& cases) {
  for (const Refusal& c : cases) {
    const CliRun r = run_prime(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\nwanted: " << c.message << "\ngot: " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << ": a refused command line prints no report\n" << r.out;
  }
}

TEST(PrimeCliOptions, EachCommandRefusesBadValuesByItsDeclarations) {
  const std::string data = " --data " + kSamples;
  expect_refused({
      // --k is predict.k's shortcut: its range is the tunable's declaration, [1, 100].
      {"predict" + data + " --scene x --k 0", "prime predict: --k 0: outside [1, 100]"},
      {"train" + data + " --out m.pt --epochs 0", "prime train: --epochs 0: outside [1, 1000]"},
      {"serve --port 70000", "prime serve: --port 70000: outside [0, 65535]"},
      {"render" + data + " --out a.png --png-level 12", "--png-level 12: outside [0, 9]"},
      {"render" + data + " --out a.png --view 1,2", "--view 1,2: expected auto or 3 comma-separated numbers"},
      {"experiment tracking" + data + " --out x --drop-rates 0,2", "--drop-rates 0,2: 2 outside [0, 1]"},
      {"eval" + data + " --split test", "prime eval: --split test: expected train or val"},
      {"generate" + data + " --scene x --t0 1.5", "--t0 1.5: expected a whole number"},
      {"data ls" + data + " --setting av9", "--setting av9: expected av1, av2 or interaction"},
      {"data ls" + data + " --param sample.history_s=99", "--param sample.history_s=99: outside [0.5, 10] s"},
      {"data ls" + data + " --param sampling.offset_count=2.5", "--param sampling.offset_count=2.5: expected a whole number"},
      // synth has tunables of its own, and only those.
      {"synth --out x --param sample.history_s=2", "--param sample.history_s=2: no tunable named 'sample.history_s'"},
      {"synth --out x --format xml", "--format xml: expected csv, parquet or both"},
      {"data show" + data, "missing required option --scene"},
      {"data ls" + data + " --nope", "unknown option --nope for 'prime data ls' (see --help)"},
  });
}

TEST(PrimeCliOptions, TopLevelHelpListsEveryCommandAndTheSettingsWithTheirModels) {
  const CliRun help = run_prime("--help");
  ASSERT_EQ(help.status, 0) << help.err;
  for (const char* command : {"data ls", "data show", "params", "generate", "synth", "render", "train", "predict",
                              "serve", "eval", "experiment tracking", "experiment ablation", "experiment curves"})
    EXPECT_NE(help.out.find("\n  " + std::string(command) + " "), std::string::npos) << command << "\n" << help.out;
  for (const char* setting : {"av1", "av2", "interaction", "prime_av2.pt", "regressor.pt"})
    EXPECT_NE(help.out.find(setting), std::string::npos) << setting;
  // No arguments at all: the same overview, and a usage error.
  const CliRun bare = run_prime("");
  EXPECT_EQ(bare.status, 2);
  EXPECT_NE(bare.out.find("experiment ablation"), std::string::npos);
}

TEST(PrimeCliOptions, CommandHelpShowsEachOptionWithWhatItTakes) {
  const CliRun serve = run_prime("serve --help");
  ASSERT_EQ(serve.status, 0) << serve.err;
  EXPECT_NE(serve.out.find("usage: prime serve [options]"), std::string::npos) << serve.out;
  EXPECT_NE(serve.out.find("--port P"), std::string::npos) << serve.out;
  EXPECT_NE(serve.out.find("whole number in [0, 65535]"), std::string::npos) << serve.out;
  EXPECT_NE(serve.out.find("--allow-host NAME"), std::string::npos) << serve.out;
  EXPECT_NE(serve.out.find("repeatable"), std::string::npos) << serve.out;
  const CliRun synth = run_prime("synth --help");
  EXPECT_NE(synth.out.find("--format csv|parquet|both"), std::string::npos) << synth.out;
  EXPECT_NE(synth.out.find("required"), std::string::npos) << synth.out;
}

TEST(PrimeCliOptions, ATunableShortcutTakesItsHelpFromTheDeclaration) {
  const json params = json::parse(run_prime("params --json").out);
  json k;
  for (const auto& p : params)
    if (p["name"] == "predict.k") k = p;
  ASSERT_FALSE(k.is_null());
  const CliRun help = run_prime("predict --help");
  ASSERT_EQ(help.status, 0) << help.err;
  EXPECT_NE(help.out.find(k["doc"].get<std::string>()), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("predict.k"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("default 6"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("whole number in [1, 100]"), std::string::npos) << help.out;
}

TEST(PrimeCliOptions, ATunableShortcutSetsItsTunableAfterParam) {
  const auto ids = json::parse(run_prime("data ls --data " + kSamples + " --json").out);
  ASSERT_FALSE(ids.empty());
  const std::string base = "predict --data " + kSamples + " --scene " + ids[0]["id"].get<std::string>() + " --model " + kModel;
  const CliRun two = run_prime(base + " --param predict.k=5 --k 2");
  ASSERT_EQ(two.status, 0) << two.err;
  EXPECT_EQ(json::parse(two.out)["trajectories"].size(), 2u);
  const CliRun five = run_prime(base + " --param predict.k=5");
  ASSERT_EQ(five.status, 0) << five.err;
  EXPECT_EQ(json::parse(five.out)["trajectories"].size(), 5u);
}

}  // namespace
