// The option layer itself (cli/options.h on CLI11), in-process: what each kind of declared
// option accepts, how every refusal reads (`--name value: what was expected`), the exit
// statuses, and the help generated from the declarations. The real commands' declarations
// are checked through the binary in options_cli_test.cpp.
#include "cli/options.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace {

using namespace prime::cli;

// Declared tunables in the engine's form (ParamBinding gives these specs).
const std::vector<prime::ParamSpec> kTunables = {
    {"train.epochs", 20, 1, 1000, 1, "count", "Passes over the training samples"},
    {"sample.history_s", 2, 0.5, 10, 0.1, "s", "Observed history T_P"},
    {"sampling.state_fallback", 1, 0, 1, 1, "bool", "Reference path from the target's own heading"},
};

struct Outcome {
  int status = -1;
  std::string out, err;
  ParsedArgs args;  // what the body saw (when it ran)
  bool ran = false;
};

Outcome run(const std::vector<std::string>& words) {
  Outcome o;
  std::vector<CommandSpec> commands = {
      {"fit model", "fit a model to a dataset",
       {text("data", "DIR", "dataset folder").needed(), flag("json", "print one JSON document"),
        count("k", "N", "modes returned", 1, 100), count("seed", "N", "random seed"),
        number("mpp", "M", "metres per pixel", 0), numbers("view", "auto|cx,cy,w", "view", -kUnbounded, kUnbounded, 3, {"auto"}),
        numbers("rates", "LIST", "drop rates", 0, 1), extent("size", "image size", 4096),
        choice("split", {"train", "val"}, "part of the split"), text("host", "NAME", "also answer for this host").repeated(),
        tunable("epochs", kTunables[0]), param_option(kTunables, "set a declared tunable"),
        {"legacy", "DIR", "declared in the aggregate form"}, {"legacy-switch", "", "a switch in the aggregate form"}},
       [&o](const ParsedArgs& a) {
         o.args = a;
         o.ran = true;
         return 0;
       }},
      {"fit other", "another command of the same group", {flag("json", "print one JSON document")}, [](const ParsedArgs&) { return 0; }},
      {"fail", "a body that fails",
       {choice("how", {"input", "runtime"}, "which error").needed()},
       [](const ParsedArgs& a) -> int {
         if (a.get("how") == "input") throw UsageError("--how: the request itself is at fault");
         throw std::runtime_error("the disk is full");
       }},
  };
  std::vector<const char*> argv{"prime"};
  for (const auto& w : words) argv.push_back(w.c_str());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  o.status = run_command_line(commands, static_cast<int>(argv.size()), argv.data(), "settings: av1, av2\n");
  o.out = ::testing::internal::GetCapturedStdout();
  o.err = ::testing::internal::GetCapturedStderr();
  return o;
}

std::vector<std::string> fit(std::vector<std::string> more) {
  std::vector<std::string> words{"fit", "model", "--data", "d"};
  words.insert(words.end(), more.begin(), more.end());
  return words;
}

void expect_refused(const std::vector<std::string>& words, const std::string& message) {
  const Outcome o = run(words);
  std::string line;
  for (const auto& w : words) line += w + " ";
  EXPECT_EQ(o.status, 2) << line << "\n" << o.err;
  EXPECT_FALSE(o.ran) << line << ": the body must not run";
  EXPECT_NE(o.err.find(message), std::string::npos) << line << "\nwanted: " << message << "\ngot: " << o.err;
}

TEST(CliOptions, EachKindReadsItsValueTyped) {
  const Outcome o = run(fit({"--json", "--k=7", "--seed", "18446744073709551615", "--mpp", "0.25", "--view", "-3,4.5,80",
                             "--rates", "0,0.5,1", "--size", "640x480", "--split", "val", "--host", "a", "--host", "b",
                             "--legacy", "x", "--legacy-switch"}));
  ASSERT_EQ(o.status, 0) << o.err;
  ASSERT_TRUE(o.ran);
  EXPECT_TRUE(o.args.has("json"));
  EXPECT_EQ(o.args.get_count("k"), 7u);
  EXPECT_EQ(o.args.get_count("seed"), 18446744073709551615u);
  EXPECT_EQ(o.args.get_number("mpp"), 0.25);
  EXPECT_EQ(o.args.get_numbers("view"), (std::vector<double>{-3, 4.5, 80}));
  EXPECT_EQ(o.args.get_numbers("rates"), (std::vector<double>{0, 0.5, 1}));
  EXPECT_EQ(o.args.get_extent("size"), (std::pair<int, int>(640, 480)));
  EXPECT_EQ(o.args.get("split"), "val");
  EXPECT_EQ(o.args.all("host"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(o.args.get("legacy"), "x");
  EXPECT_TRUE(o.args.has("legacy-switch"));
  // Options not given: nothing, or the body's fallback.
  EXPECT_FALSE(o.args.has("epochs"));
  EXPECT_EQ(o.args.get_count("epochs", 20), 20u);
  EXPECT_FALSE(o.args.get_number("missing").has_value());
  EXPECT_EQ(run(fit({"--view", "auto"})).status, 0);
}

TEST(CliOptions, ABadValueNamesTheOptionTheValueAndWhatWasExpected) {
  expect_refused(fit({"--k", "0"}), "prime fit model: --k 0: outside [1, 100]");
  expect_refused(fit({"--k", "101"}), "--k 101: outside [1, 100]");
  expect_refused(fit({"--k", "-1"}), "--k -1: outside [1, 100]");
  expect_refused(fit({"--k", "six"}), "--k six: expected a whole number");
  expect_refused(fit({"--k", "2.5"}), "--k 2.5: expected a whole number");
  expect_refused(fit({"--seed", "-1"}), "--seed -1: expected >= 0");
  expect_refused(fit({"--mpp", "-0.5"}), "--mpp -0.5: expected >= 0");
  expect_refused(fit({"--mpp", "inf"}), "--mpp inf: expected a number");
  expect_refused(fit({"--view", "1,2"}), "--view 1,2: expected auto or 3 comma-separated numbers");
  expect_refused(fit({"--rates", "0,1.5"}), "--rates 0,1.5: 1.5 outside [0, 1]");
  expect_refused(fit({"--rates", "0,,1"}), "--rates 0,,1: expected comma-separated numbers");
  expect_refused(fit({"--size", "640"}), "--size 640: expected WxH");
  expect_refused(fit({"--size", "0x480"}), "--size 0x480: each side must lie in [1, 4096]");
  expect_refused(fit({"--split", "test"}), "--split test: expected train or val");
}

TEST(CliOptions, ParamIsCheckedAgainstTheDeclaredTunablesAndShortcutsAgainstTheirs) {
  expect_refused(fit({"--param", "sample.history_s=99"}), "--param sample.history_s=99: outside [0.5, 10] s");
  expect_refused(fit({"--param", "sample.history_s=two"}), "--param sample.history_s=two: expected a number");
  expect_refused(fit({"--param", "train.epochs=2.5"}), "--param train.epochs=2.5: expected a whole number");
  expect_refused(fit({"--param", "sampling.state_fallback=yes"}), "expected true, false, 0 or 1");
  expect_refused(fit({"--param", "nope=1"}), "--param nope=1: no tunable named 'nope'");
  expect_refused(fit({"--param", "sample.history_s"}), "--param sample.history_s: expected NAME=VALUE");
  expect_refused(fit({"--epochs", "0"}), "--epochs 0: outside [1, 1000]");
  const Outcome o = run(fit({"--param", "sampling.state_fallback=false", "--param", "sample.history_s=5", "--epochs", "3"}));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.args.all("param"), (std::vector<std::string>{"sampling.state_fallback=false", "sample.history_s=5"}));
  // The shortcut names its tunable, so the body's ParamSet gets it (params_from_args).
  ASSERT_EQ(o.args.tunables_given().size(), 1u);
  EXPECT_EQ(o.args.tunables_given()[0], (std::pair<std::string, std::string>("epochs", "train.epochs")));
  EXPECT_EQ(o.args.get_count("epochs"), 3u);
}

TEST(CliOptions, UnknownRepeatedMissingAndStrayArgumentsAreUsageErrors) {
  expect_refused(fit({"--nope"}), "prime fit model: unknown option --nope for 'prime fit model' (see --help)");
  expect_refused(fit({"--nope=3"}), "unknown option --nope for 'prime fit model'");
  expect_refused(fit({"stray"}), "unexpected argument 'stray'");
  expect_refused(fit({"--k", "3", "--k", "4"}), "--k: given 2 times, once at most");
  expect_refused(fit({"--json", "--json"}), "--json: given 2 times");
  expect_refused(fit({"--json=false"}), "--json: takes no value");
  expect_refused({"fit", "model", "--data"}, "--data: needs a value DIR");
  expect_refused({"fit", "model", "--json"}, "missing required option --data <DIR>");
  expect_refused({"frobnicate"}, "prime: unknown command 'frobnicate'");
  expect_refused({"fit", "frobnicate"}, "prime: unknown command 'fit frobnicate'");
  expect_refused({"fit"}, "prime: 'fit' needs a command: fit model, fit other");
}

TEST(CliOptions, ExitStatusesTellTheRequestAtFaultFromOtherErrors) {
  const Outcome usage = run({"fail", "--how", "input"});
  EXPECT_EQ(usage.status, 2);
  EXPECT_NE(usage.err.find("prime fail: --how: the request itself is at fault"), std::string::npos) << usage.err;
  const Outcome other = run({"fail", "--how", "runtime"});
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.err.find("prime fail: error: the disk is full"), std::string::npos) << other.err;
  EXPECT_EQ(run({}).status, 2);  // no command: the overview, as a usage error
  EXPECT_EQ(run({"--help"}).status, 0);
  EXPECT_EQ(run({"help"}).status, 0);
}

TEST(CliOptions, HelpIsGeneratedFromTheDeclarations) {
  const Outcome top = run({"--help"});
  ASSERT_EQ(top.status, 0);
  EXPECT_NE(top.out.find("usage: prime <command> [options]"), std::string::npos) << top.out;
  for (const char* line : {"  fit model", "fit a model to a dataset", "  fit other", "  fail", "settings: av1, av2"})
    EXPECT_NE(top.out.find(line), std::string::npos) << line << "\n" << top.out;

  const Outcome help = run({"fit", "model", "--help"});
  ASSERT_EQ(help.status, 0) << help.err;
  EXPECT_FALSE(help.ran);
  for (const char* line : {"usage: prime fit model [options]", "fit a model to a dataset", "--data DIR",
                           "dataset folder; required", "--k N", "modes returned; whole number in [1, 100]",
                           "--seed N", "whole number >= 0", "--size WxH", "each side in [1, 4096]",
                           "--split train|val", "--host NAME", "repeatable", "--rates LIST", "each in [0, 1]",
                           // A tunable shortcut shows its tunable, range and default from the declaration.
                           "--epochs N", "Passes over the training samples (default 20); train.epochs, whole number in [1, 1000]",
                           "--param NAME=VALUE", "--legacy DIR", "--legacy-switch", "-h,--help"})
    EXPECT_NE(help.out.find(line), std::string::npos) << line << "\n" << help.out;
  // The settings footer goes with the commands that take --setting, not with this one.
  EXPECT_EQ(help.out.find("settings: av1, av2"), std::string::npos) << help.out;
}

}  // namespace
