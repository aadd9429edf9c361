// The request limits of web/limits.h, each enforced where it is declared to be: figure
// size, failure-scan size and concurrency, and the time budget of a request run on a
// worker (past it: 504 at once, the work cancelled, nothing cached, the server serving on).
#include "tests/web/web_client.h"
#include "tests/web/worker_gate.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace {

using nlohmann::json;
using prime::web::testing::Reply;
using prime::web::testing::WorkerGate;
using prime::web::testing::TestServer;
using prime::web::testing::first_scene_id;
using prime::web::testing::test_options;

void expect_error(const Reply& reply, int status, const std::string& field, const std::string& says) {
  EXPECT_EQ(reply.status, status) << reply.body;
  const json body = json::parse(reply.body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << reply.body;
  EXPECT_EQ(body["status"], status);
  EXPECT_EQ(body["field"], field) << reply.body;
  EXPECT_NE(body["error"].get<std::string>().find(says), std::string::npos) << reply.body;
}

TEST(RequestLimits, HealthStatesEveryLimitWithItsUnit) {
  TestServer server;
  const json limits = server.get("/api/health").json()["limits"];
  for (const char* name : {"max_figure_side_px", "max_figure_pixels", "max_failure_samples", "max_running_failure_jobs",
                           "failure_job_time_s", "request_time_s"}) {
    ASSERT_TRUE(limits.contains(name)) << name;
    EXPECT_GT(limits[name]["value"].get<double>(), 0.0) << name;
    EXPECT_FALSE(limits[name]["unit"].get<std::string>().empty()) << name;
    EXPECT_FALSE(limits[name]["doc"].get<std::string>().empty()) << name;
  }
}

TEST(RequestLimits, FiguresLargerThanTheLimitsAre400) {
  auto options = test_options();
  options.workbench.limits.max_figure_side_px = 600;
  options.workbench.limits.max_figure_pixels = 500 * 400;
  TestServer server(options);
  const std::string figure = "/api/figure.svg?layers=map,agents&scene=" + first_scene_id(server);
  EXPECT_EQ(server.get(figure + "&size=500x400").status, 200);
  expect_error(server.get(figure + "&size=601x10"), 400, "size", "at most 600");
  expect_error(server.get(figure + "&size=0x10"), 400, "size", "max_figure_side_px");
  expect_error(server.get(figure + "&size=600x400"), 400, "size", "max_figure_pixels");
  EXPECT_EQ(server.get(figure + "&size=400x500").status, 200);
}

TEST(RequestLimits, AFailureScanStopsAtItsSampleLimit) {
  auto options = test_options();
  options.workbench.limits.max_failure_samples = 7;
  TestServer server(options);
  const Reply started = server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 0.0}});
  ASSERT_EQ(started.status, 202) << started.body;
  json report;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    report = server.get("/api/jobs/" + started.json()["job"].get<std::string>()).json();
  } while (report["state"] == "running" && std::chrono::steady_clock::now() < give_up);
  ASSERT_EQ(report["state"], "done") << report.dump();
  const json& summary = report["summary"];
  EXPECT_EQ(summary["samples"].get<std::size_t>() + summary["skipped"].get<std::size_t>(), 7u) << summary.dump();
  EXPECT_TRUE(summary["limited"].get<bool>());
  EXPECT_EQ(summary["max_samples"], 7);
  EXPECT_LT(report["progress"]["scenes_done"].get<int>(), 24);
}

TEST(RequestLimits, OneFailureScanAtATime) {
  WorkerGate hold;
  auto options = test_options();
  options.workers = 1;
  options.before_work = [&hold] { hold.pass(); };
  TestServer server(options);
  const std::string id = first_scene_id(server);
  hold.close();
  // A held prediction keeps the only worker, so the first scan waits, unfinished.
  Reply held;
  std::thread predict([&] { held = server.post_json("/api/predict", {{"scene", id}, {"states", "none"}}); });
  ASSERT_TRUE(hold.wait_entered(1));
  const Reply first = server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 1.0}});
  ASSERT_EQ(first.status, 202) << first.body;
  expect_error(server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 3.0}}), 503, "metric",
               "max_running_failure_jobs");
  // The same scan again is the running job, not a second one.
  const Reply again = server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 1.0}});
  EXPECT_EQ(again.status, 200);
  EXPECT_EQ(again.json()["job"], first.json()["job"]);
  hold.release();
  predict.join();
  EXPECT_EQ(held.status, 200) << held.body;
}

// The only worker is held past the budget: the request is answered 504 at its deadline with
// a JSON error, its work is cancelled when the worker gets to it (nothing cached), and the
// server answers the same request afterwards.
TEST(RequestLimits, ARequestPastItsTimeBudgetIs504AndTheServerServesOn) {
  WorkerGate hold;
  auto options = test_options();
  options.workers = 1;
  options.workbench.limits.request_time_s = 4.0;
  options.before_work = [&hold] { hold.pass(); };
  TestServer server(options);
  const std::string id = first_scene_id(server);
  const json body = {{"scene", id}, {"states", "none"}, {"params", {{"constraints.max_curvature", 0.25}}}};
  hold.close();
  Reply late;
  std::thread predict([&] { late = server.post_json("/api/predict", body); });
  ASSERT_TRUE(hold.wait_entered(1));
  predict.join();  // answered while the worker is still held
  expect_error(late, 504, "", "request_time_s");
  EXPECT_EQ(server.get("/api/health").status, 200);
  hold.release();
  const Reply again = server.post_json("/api/predict", body);
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(again.header("X-Prime-Cache"), "miss");  // the cancelled run left nothing behind
  EXPECT_EQ(server.post_json("/api/predict", body).header("X-Prime-Cache"), "hit");
}

}  // namespace

// The caches' bounds are declared in MB (web/cache_budget.h), reported by /api/health with
// what each holds, and enforced: with a predictions budget between the size of an answer
// without states and one with every state, the first is kept and the second never is, and
// the bytes held stay within the budget.
TEST(CacheBudget, HealthReportsEveryCacheInMegabytesAndTheServerKeepsToThem) {
  json full, lean;
  std::size_t full_bytes = 0, lean_bytes = 0;
  {
    TestServer measure;
    const std::string id = first_scene_id(measure);
    full = {{"scene", id}, {"states", "all"}};
    lean = {{"scene", id}, {"states", "none"}, {"params", {{"constraints.max_curvature", 0.25}}}};
    full_bytes = measure.post_json("/api/predict", full).body.size();
    lean_bytes = measure.post_json("/api/predict", lean).body.size();
  }
  ASSERT_GT(full_bytes, 2 * lean_bytes);
  auto options = test_options();
  const double budget_mb = 1.5 * static_cast<double>(lean_bytes) / 1e6;
  options.workbench.caches.predictions_mb = budget_mb;
  TestServer server(options);
  ASSERT_EQ(server.post_json("/api/predict", full).status, 200);
  EXPECT_EQ(server.post_json("/api/predict", full).header("X-Prime-Cache"), "miss");
  ASSERT_EQ(server.post_json("/api/predict", lean).status, 200);
  EXPECT_EQ(server.post_json("/api/predict", lean).header("X-Prime-Cache"), "hit");

  const json caches = server.get("/api/health").json()["caches"];
  for (const char* name : {"scenes", "grid_scenes", "scene_documents", "predictions", "figures"}) {
    ASSERT_TRUE(caches.contains(name)) << caches.dump();
    EXPECT_GT(caches[name]["max_mb"].get<double>(), 0.0) << name;
    EXPECT_LE(caches[name]["mb"].get<double>(), caches[name]["max_mb"].get<double>()) << name;
  }
  EXPECT_NEAR(caches["predictions"]["max_mb"].get<double>(), budget_mb, 1e-6);
  EXPECT_GT(caches["predictions"]["mb"].get<double>(), 0.0);
  EXPECT_GT(caches["scenes"]["mb"].get<double>(), 0.0);
  EXPECT_GT(caches["max_mb"].get<double>(), 0.0);
}
