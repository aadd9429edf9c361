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

TEST(PrimeCliOptions, ValuesOfTheWrongTypeNameTheOptionTheValueAndTheType) {
  const std::string data = " --data " + kSamples;
  expect_refused({
      {"predict" + data + " --scene x --k six", "prime predict: --k six: expected a whole number"},
      {"predict" + data + " --scene x --t0 1.5", "--t0 1.5: expected a whole number"},
      {"serve --port http", "--port http: expected a whole number"},
      {"render" + data + " --out a.png --size 10x", "--size 10x: expected WxH"},
      {"render" + data + " --out a.png --mpp fast", "--mpp fast: expected a number"},
      {"render" + data + " --out a.png --view 1,2", "--view 1,2: expected auto or 3 comma-separated numbers"},
      {"experiment tracking" + data + " --out x --seed -", "--seed -: expected a whole number"},
      {"synth --out x --format xml", "--format xml: expected csv, parquet or both"},
      {"eval" + data + " --split test", "--split test: expected train or val"},
      {"generate" + data + " --scene x --states some", "--states some: expected none, feasible or all"},
      {"data ls" + data + " --setting av9", "--setting av9: expected av1, av2 or interaction"},
  });
}

TEST(PrimeCliOptions, ValuesOutsideTheirDeclaredRangeSayTheRange) {
  const std::string data = " --data " + kSamples;
  expect_refused({
      // --k is predict.k's shortcut: its range is the tunable's declaration, [1, 100].
      {"predict" + data + " --scene x --k 0", "prime predict: --k 0: outside [1, 100]"},
      {"train" + data + " --out m.pt --epochs 0", "--epochs 0: outside [1, 1000]"},
      {"train" + data + " --out m.pt --validate-every 0", "--validate-every 0: expected >= 1"},
      {"serve --port 70000", "--port 70000: outside [0, 65535]"},
      {"serve --workers -1", "--workers -1: outside [1, 64]"},
      {"render" + data + " --out a.png --png-level 12", "--png-level 12: outside [0, 9]"},
      {"render" + data + " --out a.png --grid 40x2 --scenes a", "--grid 40x2: each side must lie in [1, 16]"},
      {"experiment tracking" + data + " --out x --drop-rates 0,2", "--drop-rates 0,2: 2 outside [0, 1]"},
      {"eval" + data + " --threads 0", "--threads 0: outside [1, 256]"},
  });
}

TEST(PrimeCliOptions, ParamAssignmentsAreCheckedAgainstTheDeclaredTunables) {
  const std::string ls = "data ls --data " + kSamples;
  expect_refused({
      {ls + " --param sample.history_s=99", "--param sample.history_s=99: outside [0.5, 10] s"},
      {ls + " --param sample.history_s=long", "--param sample.history_s=long: expected a number"},
      {ls + " --param sampling.offset_count=2.5", "--param sampling.offset_count=2.5: expected a whole number"},
      {ls + " --param sampling.state_fallback=maybe", "expected true, false, 0 or 1"},
      {ls + " --param nope.nothing=1", "--param nope.nothing=1: no tunable named 'nope.nothing'"},
      {ls + " --param sample.history_s", "--param sample.history_s: expected NAME=VALUE"},
      // synth has tunables of its own, and only those.
      {"synth --out x --param sample.history_s=2", "no tunable named 'sample.history_s'"},
  });
  const CliRun ok = run_prime(ls + " --param sampling.state_fallback=false --param sample.history_s=2.5 --json");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_TRUE(json::parse(ok.out).is_array());
}

TEST(PrimeCliOptions, UnknownRepeatedMissingAndStrayArgumentsAreUsageErrors) {
  const std::string ls = "data ls --data " + kSamples;
  expect_refused({
      {ls + " --nope", "unknown option --nope for 'prime data ls' (see --help)"},
      {ls + " --nope=3", "unknown option --nope for 'prime data ls'"},
      {ls + " stray", "unexpected argument 'stray'"},
      {ls + " --data " + kSamples, "--data: given 2 times, once at most"},
      {"data ls --data", "--data: needs a value DIR"},
      {ls + " --json=false", "--json: takes no value"},
      {"data show --data " + kSamples, "missing required option --scene"},
      {"frobnicate", "unknown command 'frobnicate'"},
      {"data frobnicate", "unknown command 'data frobnicate'"},
  });
}

TEST(PrimeCliOptions, TopLevelHelpListsEveryCommandAndTheSettingsWithTheirModels) {
  const CliRun help = run_prime("--help");
  ASSERT_EQ(help.status, 0) << help.err;
  for (const char* command : {"data ls", "data show", "params", "generate", "synth", "render", "train", "predict",
                              "serve", "eval", "experiment tracking", "experiment ablation"})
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
