// --model A.pt+B.pt: an ensemble of model files, scored as one (Evaluator::ensemble), for
// every command that loads a model.
#include "cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace {

using nlohmann::json;
using prime::testing::CliRun;
using prime::testing::run_prime;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

TEST(PrimeCliEnsemble, TheModelWithItselfPredictsAsTheModel) {
  const std::string args = "predict --data " + kSamples + " --scene 0088dc2c-9217-4079-8268-11b446dfdc5f --json --model ";
  const CliRun one = run_prime(args + kModel), twice = run_prime(args + kModel + "+" + kModel);
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(twice.status, 0) << twice.err;
  const json a = json::parse(one.out), b = json::parse(twice.out);
  ASSERT_EQ(a.at("trajectories").size(), b.at("trajectories").size());
  for (std::size_t k = 0; k < a["trajectories"].size(); ++k) {
    EXPECT_EQ(a["trajectories"][k].at("candidate_index"), b["trajectories"][k].at("candidate_index")) << "mode " << k;
    EXPECT_NEAR(a["trajectories"][k].at("probability").get<double>(), b["trajectories"][k].at("probability").get<double>(),
                1e-5);
  }
}

TEST(PrimeCliEnsemble, AMissingOrMismatchedMemberIsNamed) {
  const std::string args = "eval --data " + kSamples + " --limit 2 --baselines cv --model ";
  const CliRun missing = run_prime(args + kModel + "+/nonexistent/other.pt");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("/nonexistent/other.pt"), std::string::npos) << missing.err;
  const CliRun empty = run_prime(args + kModel + "+");
  EXPECT_NE(empty.status, 0);
  EXPECT_NE(empty.err.find("empty member"), std::string::npos) << empty.err;
  // The av2 model is trained for another setting than the av1 run asks for.
  const CliRun other = run_prime(args + kModel + "+" + std::string(PRIME_SOURCE_DIR) + "/samples/model/prime_av2.pt");
  EXPECT_NE(other.status, 0);
  EXPECT_NE(other.err.find("prime_av2.pt"), std::string::npos) << other.err;
}

}  // namespace
