// The JSON API of `prime serve` against an in-process server on the committed samples:
// every route, bad input answered with a JSON 4xx while the server keeps serving, and the
// bounded queue refusing work with 503 when full.
#include "pipeline/param_catalog.h"
#include "tests/web/web_client.h"
#include "tests/web/worker_gate.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>

namespace {

using nlohmann::json;
using prime::web::testing::Reply;
using prime::web::testing::WorkerGate;
using prime::web::testing::TestServer;
using prime::web::testing::first_scene_id;
using prime::web::testing::test_options;

void expect_json_error(const Reply& reply, int status, const std::string& field) {
  EXPECT_EQ(reply.status, status) << reply.body;
  EXPECT_NE(reply.content_type.find("application/json"), std::string::npos) << reply.content_type;
  const json body = json::parse(reply.body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << reply.body;
  EXPECT_TRUE(body.contains("error")) << reply.body;
  EXPECT_FALSE(body["error"].get<std::string>().empty());
  ASSERT_TRUE(body.contains("field")) << reply.body;
  if (!field.empty()) {
    EXPECT_EQ(body["field"], field) << reply.body;
  }
}

void expect_healthy(const TestServer& server) {
  const Reply health = server.get("/api/health");
  ASSERT_EQ(health.status, 200);
  EXPECT_EQ(health.json()["status"], "ok");
}

TEST(WebApi, HealthReportsScenesAndNoModel) {
  TestServer server;
  const Reply reply = server.get("/api/health");
  ASSERT_EQ(reply.status, 200);
  EXPECT_EQ(reply.content_type, "application/json");
  const json body = reply.json();
  EXPECT_EQ(body["status"], "ok");
  EXPECT_EQ(body["scenes"], 24);
  EXPECT_FALSE(body["model"]["loaded"].get<bool>());
  EXPECT_FALSE(body["model"]["message"].get<std::string>().empty());
  EXPECT_FALSE(reply.header("Server-Timing").empty());
}

TEST(WebApi, ParamsListEveryDeclaredTunable) {
  TestServer server;
  const json body = server.get("/api/params").json();
  const auto specs = prime::all_param_specs();
  ASSERT_EQ(body["params"].size(), specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const json& p = body["params"][i];
    EXPECT_EQ(p["name"], specs[i].name);
    EXPECT_EQ(p["default"].get<double>(), specs[i].default_value);
    EXPECT_EQ(p["min"].get<double>(), specs[i].min);
    EXPECT_EQ(p["max"].get<double>(), specs[i].max);
    EXPECT_EQ(p["step"].get<double>(), specs[i].step);
    EXPECT_EQ(p["unit"], specs[i].unit);
    EXPECT_EQ(p["doc"], specs[i].doc);
  }
  // Every group once, saying whether the page draws sliders for it: the constraints do, the
  // network's architecture (fixed by the model file) does not.
  std::map<std::string, json> groups;
  for (const json& g : body["groups"]) EXPECT_TRUE(groups.emplace(g["name"], g).second) << g;
  for (const json& p : body["params"]) EXPECT_TRUE(groups.count(p["group"])) << p["group"];
  EXPECT_TRUE(groups.at("constraints")["sliders"].get<bool>());
  EXPECT_FALSE(groups.at("model")["sliders"].get<bool>());
}

// `prime serve --setting ... --param ...` serves those tunables: a request that names none
// gets them, and /api/params gives them to the page as its defaults.
TEST(WebApi, TheServedTunablesAreTheDefaultsOfEveryRequest) {
  auto options = test_options();
  prime::ParamSet served = prime::default_params();
  served.set("sample.history_s", 1.0);
  options.workbench.defaults = served;
  TestServer server(options);
  // Held by name: a range-for over a member of the temporary reply reads freed memory (ASan).
  const json params = server.get("/api/params").json();
  for (const json& p : params["params"])
    if (p["name"] == "sample.history_s") EXPECT_EQ(p["default"].get<double>(), 1.0);
  const json body = server.post_json("/api/predict", {{"scene", first_scene_id(server)}, {"states", "none"}}).json();
  EXPECT_EQ(body["sample"]["history_steps"].get<int>(), 10) << body["sample"];
  TestServer plain;
  const json other = plain.post_json("/api/predict", {{"scene", first_scene_id(plain)}, {"states", "none"}}).json();
  EXPECT_EQ(other["sample"]["history_steps"].get<int>(), 20) << other["sample"];
}

TEST(WebApi, ScenesPageAndFilter) {
  TestServer server;
  const json page = server.get("/api/scenes?offset=2&limit=5").json();
  EXPECT_EQ(page["total"], 24);
  ASSERT_EQ(page["scenes"].size(), 5u);
  const json& first = page["scenes"][0];
  for (const char* key : {"id", "format", "source", "duration_s", "samples"}) EXPECT_TRUE(first.contains(key)) << key;
  EXPECT_GT(first["samples"].get<int>(), 0);
  const json all = server.get("/api/scenes?limit=100").json();
  EXPECT_EQ(all["scenes"].size(), 24u);
  EXPECT_EQ(all["scenes"][2]["id"], first["id"]);
  const std::string id = first["id"];
  const json filtered = server.get("/api/scenes?filter=" + id.substr(0, 8)).json();
  ASSERT_GE(filtered["total"].get<int>(), 1);
  EXPECT_EQ(filtered["scenes"][0]["id"], id);
  EXPECT_EQ(server.get("/api/scenes?filter=no-such-scene-anywhere").json()["total"], 0);
  expect_json_error(server.get("/api/scenes?offset=abc"), 400, "offset");
  expect_json_error(server.get("/api/scenes?limit=-1"), 400, "limit");
  expect_json_error(server.get("/api/scenes?limit=100000"), 400, "limit");
}

TEST(WebApi, SceneDocumentHasMapTracksAndSamples) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const Reply reply = server.get("/api/scenes/" + id);
  ASSERT_EQ(reply.status, 200);
  const json scene = reply.json();
  EXPECT_EQ(scene["id"], id);
  ASSERT_FALSE(scene["map"]["lanes"].empty());
  const json& lane = scene["map"]["lanes"][0];
  EXPECT_GE(lane["centerline"].size(), 2u);
  EXPECT_FALSE(lane["left"].empty());
  EXPECT_FALSE(lane["right"].empty());
  EXPECT_TRUE(scene["map"].contains("drivable_areas"));
  ASSERT_FALSE(scene["tracks"].empty());
  const std::size_t steps = scene["num_steps"];
  for (const json& track : scene["tracks"]) {
    EXPECT_EQ(track["x"].size(), steps);
    EXPECT_EQ(track["y"].size(), steps);
    EXPECT_EQ(track["valid"].size(), steps);
    EXPECT_TRUE(track.contains("type"));
    EXPECT_TRUE(track.contains("role"));
  }
  ASSERT_FALSE(scene["samples"].empty());
  EXPECT_TRUE(scene["samples"][0].contains("target"));
  expect_json_error(server.get("/api/scenes/no-such-scene"), 404, "scene");
}

TEST(WebApi, PredictGivesCandidatesAndSaysNoModel) {
  TestServer server;
  const std::string id = first_scene_id(server);
  // States as plain number arrays (the page asks for float32 columns: web_reply_test.cpp).
  const Reply reply = server.post_json("/api/predict", {{"scene", id}, {"encoding", "json"}});
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json body = reply.json();
  EXPECT_EQ(body["scene"], id);
  EXPECT_GT(body["counts"]["candidates"].get<int>(), 0);
  EXPECT_EQ(body["counts"]["feasible"].get<std::size_t>(), body["feasible_candidates"].size());
  EXPECT_EQ(body["counts"]["rejected"].get<std::size_t>(), body["rejected_candidates"].size());
  ASSERT_FALSE(body["feasible_candidates"].empty());
  const json& c = body["feasible_candidates"][0];
  for (const char* key : {"end_speed", "end_offset", "speed_index", "offset_index", "path"}) EXPECT_TRUE(c.contains(key));
  EXPECT_FALSE(c["states"]["v"].empty());
  if (!body["rejected_candidates"].empty()) {
    const json& r = body["rejected_candidates"][0];
    EXPECT_TRUE(r.contains("reason"));
    EXPECT_TRUE(r.contains("reject_step"));
    EXPECT_FALSE(r["states"]["x"].empty());
  }
  EXPECT_TRUE(body.contains("rejected_by_reason"));
  EXPECT_TRUE(body.contains("oracle"));
  EXPECT_TRUE(body.contains("timing_ms"));
  EXPECT_FALSE(body["paths"].empty());
  EXPECT_FALSE(body["model"]["loaded"].get<bool>());
  EXPECT_TRUE(body["prediction"].is_null());
  EXPECT_TRUE(body["metrics"].is_null());
  EXPECT_EQ(body["ground_truth"]["x"].size(), body["sample"]["future_steps"].get<std::size_t>());
  EXPECT_EQ(reply.header("X-Prime-Cache"), "miss");
  // The same request again comes from the result cache, byte for byte.
  const Reply again = server.post_json("/api/predict", {{"scene", id}, {"encoding", "json"}});
  EXPECT_EQ(again.header("X-Prime-Cache"), "hit");
  EXPECT_EQ(again.body, reply.body);
  // Fewer states on request.
  const json lean = server.post_json("/api/predict", {{"scene", id}, {"states", "none"}}).json();
  EXPECT_FALSE(lean["feasible_candidates"][0].contains("states"));
  EXPECT_EQ(lean["counts"], body["counts"]);
}

TEST(WebApi, PredictAtChosenTargetAndStep) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const json scene = server.get("/api/scenes/" + id).json();
  const json& sample = scene["samples"][0];
  const std::size_t t0 = sample["t0"].get<std::size_t>() + 1;
  const json body = server.post_json("/api/predict", {{"scene", id}, {"target", sample["target"]}, {"t0", t0}}).json();
  EXPECT_EQ(body["target"], sample["target"]);
  EXPECT_EQ(body["t0"], t0);
}

TEST(WebApi, BadInputGivesJsonErrorsAndTheServerKeepsServing) {
  TestServer server;
  const std::string id = first_scene_id(server);
  expect_json_error(server.post("/api/predict", "{\"scene\": "), 400, "body");
  expect_json_error(server.post("/api/predict", "[1, 2]"), 400, "body");
  expect_json_error(server.post_json("/api/predict", json::object()), 400, "scene");
  expect_json_error(server.post_json("/api/predict", {{"scene", 42}}), 400, "scene");
  expect_json_error(server.post_json("/api/predict", {{"scene", "no-such-scene"}}), 404, "scene");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"surprise", 1}}), 400, "surprise");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"params", {{"no.such_param", 1}}}}), 400,
                    "params.no.such_param");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"params", {{"constraints.max_curvature", 1e6}}}}),
                    400, "params.constraints.max_curvature");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"params", {{"constraints.max_curvature", "high"}}}}),
                    400, "params.constraints.max_curvature");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"params", json::array()}}), 400, "params");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"t0", "ten"}}), 400, "t0");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"t0", -3}}), 400, "t0");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"t0", 100000}}), 400, "t0");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"target", "no-such-track"}}), 404, "target");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"k", 2.5}}), 400, "k");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"k", 100000}}), 400, "k");
  expect_json_error(server.post_json("/api/predict", {{"scene", id}, {"states", "some"}}), 400, "states");
  const std::string huge = "{\"scene\": \"" + std::string(3u << 20, 'x') + "\"}";
  expect_json_error(server.post("/api/predict", huge), 413, "body");
  expect_json_error(server.get("/api/no-such-route"), 404, "path");
  expect_json_error(server.post("/api/no-such-route", "{}"), 404, "");
  expect_json_error(server.get("/api/jobs/job-999"), 404, "id");
  expect_healthy(server);
  EXPECT_EQ(server.post_json("/api/predict", {{"scene", id}}).status, 200);
}

// JSON numbers beyond a double (nlohmann's parser throws out_of_range, not parse_error, for
// them) are bad input like any malformed body: a 400 naming the body, on every POST route.
// Found by fuzzing (fuzz/regression/predict_request/crash-number-beyond-double).
TEST(WebApi, ANumberBeyondADoubleIsA400NamingTheBody) {
  TestServer server;
  const std::string id = first_scene_id(server);
  for (const char* number : {"2e308", "-1e999"}) {
    expect_json_error(server.post("/api/predict", "{\"scene\": \"" + id + "\", \"params\": {\"sampling.speed_count\": " + number + "}}"),
                      400, "body");
    expect_json_error(server.post("/api/forecast", "{\"scene\": \"" + id + "\", \"t0\": " + number + "}"), 400, "body");
    expect_json_error(server.post("/api/failures", std::string("{\"threshold\": ") + number + "}"), 400, "body");
  }
  expect_healthy(server);
}

TEST(WebApi, StaticFilesWithContentTypesAndNoTraversal) {
  TestServer server;
  const Reply index = server.get("/");
  ASSERT_EQ(index.status, 200) << index.body;
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_NE(index.body.find("<html"), std::string::npos);
  EXPECT_EQ(server.get("/index.html").body, index.body);
  const Reply app = server.get("/app.js");
  ASSERT_EQ(app.status, 200);
  EXPECT_EQ(app.content_type, "text/javascript; charset=utf-8");
  const Reply css = server.get("/style.css");
  ASSERT_EQ(css.status, 200);
  EXPECT_EQ(css.content_type, "text/css; charset=utf-8");
  expect_json_error(server.get("/no-such-file.js"), 404, "path");
  for (const char* target : {"/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/%2E%2E/%2e%2e/etc/passwd",
                             "/js/../../CMakeLists.txt", "/..%2fCMakeLists.txt", "//etc/passwd", "/..",
                             "/%5c..%5cCMakeLists.txt"}) {
    const Reply reply = server.raw_get(target);
    EXPECT_GE(reply.status, 400) << target;
    EXPECT_LT(reply.status, 500) << target;
    EXPECT_EQ(reply.body.find("cmake_minimum_required"), std::string::npos) << target;
    EXPECT_EQ(reply.body.find("root:"), std::string::npos) << target;
    EXPECT_TRUE(json::parse(reply.body, nullptr, false).contains("error")) << target << ": " << reply.body;
  }
  expect_healthy(server);
}

TEST(WebApi, FiguresAsSvgAndPng) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const Reply svg = server.get("/api/figure.svg?scene=" + id + "&size=400x300&layers=map,agents,candidates,history,gt");
  ASSERT_EQ(svg.status, 200) << svg.body;
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_NE(svg.body.find("<svg"), std::string::npos);
  const Reply png = server.get("/api/figure.png?scene=" + id + "&size=200x200&param=constraints.max_curvature%3D0.2");
  EXPECT_EQ(server.get("/api/figure.svg?scene=" + id + "&size=200x200&p.constraints.max_curvature=0.2").status, 200);
  ASSERT_EQ(png.status, 200) << png.body;
  EXPECT_EQ(png.content_type, "image/png");
  EXPECT_EQ(png.body.substr(1, 3), "PNG");
  expect_json_error(server.get("/api/figure.svg?scene=" + id + "&layers=map,bogus"), 400, "layers");
  expect_json_error(server.get("/api/figure.svg?scene=" + id + "&layers=selected"), 409, "layers");
  expect_json_error(server.get("/api/figure.svg?scene=" + id + "&size=big"), 400, "size");
  expect_json_error(server.get("/api/figure.svg?scene=" + id + "&p.constraints.max_speed=-1"), 400,
                    "params.constraints.max_speed");
  expect_json_error(server.get("/api/figure.png?scene=nope"), 404, "scene");
  expect_json_error(server.get("/api/figure.svg?scene=" + id + "&colour=red"), 400, "colour");
  expect_healthy(server);
}

TEST(WebApi, FailureJobRunsInTheBackgroundAndSortsWorstFirst) {
  TestServer server;
  // Starting work is a POST; a GET is no route.
  EXPECT_EQ(server.get("/api/failures?metric=oracleFDE").status, 404);
  expect_json_error(server.post_json("/api/failures", {{"metric", "minFDE6"}, {"threshold", 2}}), 409, "metric");
  expect_json_error(server.post_json("/api/failures", {{"metric", "bogus"}}), 400, "metric");
  expect_json_error(server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", -1}}), 400, "threshold");
  expect_json_error(server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"params", {{"nope", 1}}}}), 400, "params.nope");
  const Reply started = server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 0.5}});
  ASSERT_EQ(started.status, 202) << started.body;
  const std::string job = started.json()["job"];
  const Reply reused = server.post_json("/api/failures", {{"metric", "oracleFDE"}, {"threshold", 0.5}});
  ASSERT_EQ(reused.status, 200);
  EXPECT_EQ(reused.json()["job"], job);
  EXPECT_TRUE(reused.json()["reused"].get<bool>());
  json report;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    report = server.get("/api/jobs/" + job).json();
    ASSERT_TRUE(report.contains("progress"));
  } while (report["state"] == "running" && std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(report["state"], "done") << report.dump();
  EXPECT_EQ(report["progress"]["scenes_done"], 24);
  EXPECT_GT(report["summary"]["samples"].get<int>(), 0);
  const json& worst = report["worst"];
  for (std::size_t i = 0; i < worst.size(); ++i) {
    EXPECT_GE(worst[i]["value"].get<double>(), 0.5);
    if (i > 0) {
      EXPECT_GE(worst[i - 1]["value"].get<double>(), worst[i]["value"].get<double>());
    }
    for (const char* key : {"scene", "target", "t0"}) EXPECT_TRUE(worst[i].contains(key));
  }
}

TEST(WebApi, FullQueueAnswers503WithRetryAfter) {
  WorkerGate gate;
  auto options = test_options();
  options.workers = 1;
  options.queue = 1;
  options.before_work = [&gate] { gate.pass(); };
  TestServer server(options);
  // Listing scenes loads them on a worker, before the gate closes; listed once, a page is
  // answered from the HTTP thread.
  const std::string id = first_scene_id(server);
  ASSERT_EQ(server.get("/api/scenes?limit=2").status, 200);
  gate.close();
  // Distinct parameters, so no answer comes from the result cache.
  auto predict = [&](double curvature) {
    return server.post_json("/api/predict", {{"scene", id}, {"states", "none"},
                                             {"params", {{"constraints.max_curvature", curvature}}}});
  };
  Reply running, waiting;
  std::thread first([&] { running = predict(0.30); });
  ASSERT_TRUE(gate.wait_entered(1));
  std::thread second([&] { waiting = predict(0.31); });
  for (int i = 0; i < 300 && server.get("/api/health").json()["queue"]["waiting"] != 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.get("/api/health").json()["queue"]["waiting"], 1);
  const Reply refused = predict(0.32);
  expect_json_error(refused, 503, "");
  EXPECT_EQ(refused.header("Retry-After"), "1");
  // Cheap routes do not queue, so they still answer.
  expect_healthy(server);
  EXPECT_EQ(server.get("/api/scenes?limit=2").status, 200);
  gate.release();
  first.join();
  second.join();
  EXPECT_EQ(running.status, 200) << running.body;
  EXPECT_EQ(waiting.status, 200) << waiting.body;
  EXPECT_EQ(predict(0.32).status, 200);
}

}  // namespace
