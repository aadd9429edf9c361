// The web API and `prime eval` run the same pipeline, so the same request gives the same
// numbers exactly: a model-backed prediction with a sampling step other than the scene's,
// and the failure browser's "fallback" list against eval's fallback count.
#include "evaluator/evaluator.h"  // engine headers before httplib (its <resolv.h> breaks Eigen)

#include "cli/cli_runner.h"
#include "tests/web/web_client.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <set>
#include <thread>

namespace {

using nlohmann::json;
using prime::web::testing::Reply;
using prime::web::testing::TestServer;
using prime::web::testing::test_options;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";
const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

std::vector<json> read_lines(const std::string& path) {
  std::vector<json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

json finished_job(const TestServer& server, const std::string& id) {
  json report;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    report = server.get("/api/jobs/" + id).json();
  } while (report["state"] == "running" && std::chrono::steady_clock::now() < deadline);
  return report;
}

TEST(WebAndCli, ASamplingStepOtherThanTheScenesGivesTheSameMetricsThroughTheApiAndPrimeEval) {
  auto options = test_options();
  options.workbench.data_root = kSamples;
  options.workbench.model = std::make_shared<const prime::Evaluator>(prime::Evaluator::load(kModel));
  TestServer server(options);
  const std::string scene = server.get("/api/scenes?limit=1").json()["scenes"][0]["id"];

  // The generator samples states every 0.2 s; the scenes are at 0.1 s, and so is the truth.
  const Reply reply = server.post_json(
      "/api/predict", {{"scene", scene}, {"params", {{"sampling.dt", 0.2}}}, {"states", "none"}});
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json api = reply.json();
  ASSERT_TRUE(api["metrics"].is_object()) << api["metrics"];
  ASSERT_FALSE(api["metrics"].contains("error")) << api["metrics"];
  ASSERT_DOUBLE_EQ(api["sample"]["dt"].get<double>(), 0.1);

  // prime eval on that scene's first sample (the API's default sample) with the same step.
  const std::string per_sample = (prime::testing::scratch_dir("web_cli_dt") / "records.jsonl").string();
  const auto run = prime::testing::run_prime("eval --data " + kSamples + " --model " + kModel + " --scenes " + scene +
                                             " --limit 1 --baselines cv --param sampling.dt=0.2 --per-sample " + per_sample +
                                             " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto records = read_lines(per_sample);
  ASSERT_EQ(records.size(), 1u);
  const json& record = records[0];
  EXPECT_EQ(record["target"], api["sample"]["target"]);
  EXPECT_EQ(record["t0"], api["sample"]["t0"]);
  const json& cli = record["methods"]["prime"];
  // Full precision on both sides: equal doubles, not numbers within a rounding step.
  EXPECT_EQ(api["metrics"]["k1"]["minADE"].get<double>(), cli["minADE1"].get<double>());
  EXPECT_EQ(api["metrics"]["k1"]["minFDE"].get<double>(), cli["minFDE1"].get<double>());
  EXPECT_EQ(api["metrics"]["k1"]["MR"].get<int>(), cli["MR1"].get<bool>() ? 1 : 0);
  EXPECT_EQ(api["metrics"]["k6"]["minADE"].get<double>(), cli["minADE6"].get<double>());
  EXPECT_EQ(api["metrics"]["k6"]["minFDE"].get<double>(), cli["minFDE6"].get<double>());
  EXPECT_EQ(api["metrics"]["k6"]["p_minFDE"].get<double>(), cli["p_minFDE6"].get<double>());
  EXPECT_EQ(api["metrics"]["k6"]["brier_minFDE"].get<double>(), cli["brier_minFDE6"].get<double>());
  EXPECT_EQ(api["metrics"]["k6"]["best"], cli["best"]);
  EXPECT_EQ(api["metrics"]["infeasible"], cli["infeasible"]);
}

TEST(WebAndCli, TheFailureBrowsersFallbackListIsExactlyTheSamplesPrimeEvalCountsAsFallbacks) {
  // A curvature limit so tight that some samples keep no feasible candidate (and no
  // reference path from the target's own state to fall back on, nor stopping profiles).
  const std::string param = "constraints.max_curvature";
  const double limit = 0.05;
  const std::string per_sample = (prime::testing::scratch_dir("web_cli_fallback") / "records.jsonl").string();
  const auto run = prime::testing::run_prime("eval --data " + kSamples + " --model " + kModel + " --baselines cv --param " +
                                             param + "=0.05 --param sampling.state_fallback=0 --param sampling.stop_profiles=0 --per-sample " + per_sample + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const json report = json::parse(run.out);
  std::set<std::string> eval_fallbacks;
  for (const json& r : read_lines(per_sample))
    if (r["prime_fallback"].get<bool>())
      eval_fallbacks.insert(r["scene"].get<std::string>() + "/" + r["target"].get<std::string>() + "/" + r["t0"].dump());
  ASSERT_FALSE(eval_fallbacks.empty()) << "the tight limit should leave some sample without a candidate";
  EXPECT_EQ(report["prime_fallbacks_to_cv"], eval_fallbacks.size());
  EXPECT_EQ(report["fallbacks_to_cv"]["prime"]["synthetic"], eval_fallbacks.size());

  auto options = test_options();
  options.workbench.data_root = kSamples;
  TestServer server(options);  // no model: the fallback list needs none
  const Reply started = server.post_json("/api/failures", {{"metric", "fallback"}, {"threshold", 1}, {"params", {{param, limit}, {"sampling.state_fallback", 0}, {"sampling.stop_profiles", 0}}}});
  ASSERT_EQ(started.status, 202) << started.body;
  const json job = finished_job(server, started.json()["job"]);
  ASSERT_EQ(job["state"], "done") << job.dump();
  std::set<std::string> listed;
  for (const json& row : job["worst"])
    listed.insert(row["scene"].get<std::string>() + "/" + row["target"].get<std::string>() + "/" + row["t0"].dump());
  EXPECT_EQ(listed, eval_fallbacks);
}

}  // namespace
