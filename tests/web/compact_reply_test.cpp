// The predict reply as the page gets it: per-step states as float32 columns that decode to
// the same states as the plain arrays, a declared budget on what one reply may carry, counts
// that must be whole, and the sampling view of a scene (t0 range per target on the 10 Hz
// grid, and what to change when a scene gives no sample).
#include "support/test_support.h"
#include "web/json_views.h"
#include "web/web_client.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace prime::web::testing {
namespace {

using nlohmann::json;

std::vector<std::uint8_t> from_base64(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (char ch : text) {
    int v = -1;
    if (ch >= 'A' && ch <= 'Z') v = ch - 'A';
    else if (ch >= 'a' && ch <= 'z') v = ch - 'a' + 26;
    else if (ch >= '0' && ch <= '9') v = ch - '0' + 52;
    else if (ch == '+') v = 62;
    else if (ch == '/') v = 63;
    if (v < 0) continue;  // padding
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>(buffer >> bits));
    }
  }
  return out;
}

// A column of `total` float32 values from its four byte planes.
std::vector<float> decode_column(const std::string& base64, std::size_t total) {
  const std::vector<std::uint8_t> planes = from_base64(base64);
  EXPECT_EQ(planes.size(), total * 4);
  std::vector<float> values(total);
  for (std::size_t i = 0; i < total && planes.size() == total * 4; ++i) {
    std::uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits |= static_cast<std::uint32_t>(planes[b * total + i]) << (8 * b);
    std::memcpy(&values[i], &bits, 4);
  }
  return values;
}

TEST(CompactReply, Float32ColumnsDecodeToTheStatesOfThePlainArrays) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const json plain = server.post_json("/api/predict", {{"scene", id}, {"encoding", "json"}}).json();
  const Reply compact_reply = server.post_json("/api/predict", {{"scene", id}});
  ASSERT_EQ(compact_reply.status, 200) << compact_reply.body;
  const json compact = compact_reply.json();
  EXPECT_EQ(compact["counts"], plain["counts"]);
  ASSERT_TRUE(compact.contains("state_columns"));
  for (const char* list : {"feasible", "rejected"}) {
    const json& candidates = compact[std::string(list) + "_candidates"];
    const json& block = compact[std::string(list) + "_states"];
    const json& reference = plain[std::string(list) + "_candidates"];
    ASSERT_EQ(block["steps"].size(), candidates.size());
    std::size_t total = 0;
    for (const auto& n : block["steps"]) total += n.get<std::size_t>();
    for (const auto& column : kStateColumns) {
      const std::vector<float> values = decode_column(block["columns"][column.name].get<std::string>(), total);
      std::size_t at = 0;
      for (std::size_t k = 0; k < candidates.size(); ++k) {
        EXPECT_FALSE(candidates[k].contains("states"));
        const json& expected = reference[k]["states"][column.name];
        ASSERT_EQ(expected.size(), block["steps"][k].get<std::size_t>());
        for (std::size_t i = 0; i < expected.size(); ++i, ++at) {
          // Both round: the arrays to 1e-3 (1e-5 for angles), the columns to the quantum
          // and then to float32.
          const double tolerance = column.quantum + 1e-3 + std::abs(expected[i].get<double>()) * 1e-7;
          EXPECT_NEAR(values[at], expected[i].get<double>(), tolerance) << list << " " << k << " " << column.name << " " << i;
        }
      }
    }
  }
  // Every candidate keeps its sampling parameters in the compact form too.
  const json& c = compact["feasible_candidates"][0];
  for (const char* key : {"path", "speed_index", "offset_index", "end_speed", "end_offset"}) EXPECT_TRUE(c.contains(key)) << key;
  // The compact reply is the smaller one, before any compression.
  EXPECT_LT(compact_reply.body.size(), server.post_json("/api/predict", {{"scene", id}, {"encoding", "json"}}).body.size() * 3 / 4);
}

TEST(CompactReply, AReplyAboveTheCandidateBudgetIsRefusedWithWhatToChange) {
  ServerOptions options = test_options();
  options.workbench.budget.max_candidates = 50;
  TestServer server(options);
  const std::string id = first_scene_id(server);
  const Reply refused = server.post_json("/api/predict", {{"scene", id}});
  ASSERT_EQ(refused.status, 422) << refused.body;
  const std::string message = refused.json()["error"].get<std::string>();
  EXPECT_NE(message.find("serve.max_candidates"), std::string::npos) << message;
  EXPECT_NE(message.find("sampling.offset_count"), std::string::npos) << message;
  // Without states the same sample is small, and served.
  EXPECT_EQ(server.post_json("/api/predict", {{"scene", id}, {"states", "none"}}).status, 200);
  // The budget is declared like every tunable, and /api/params says what this server runs with.
  const json params = server.get("/api/params").json();
  bool listed = false;
  for (const auto& limit : params["server_limits"])
    if (limit["name"] == "serve.max_candidates") {
      listed = true;
      EXPECT_EQ(limit["value"], 50);
      EXPECT_FALSE(limit["doc"].get<std::string>().empty());
      EXPECT_EQ(limit["unit"], "candidates");
    }
  EXPECT_TRUE(listed);
}

TEST(CompactReply, TheStateBudgetCountsStepsSoAFineTimeStepIsRefused) {
  ServerOptions options = test_options();
  options.workbench.budget.max_states = 20000;  // the default set at sampling.dt 0.05 s: 630 x 60
  TestServer server(options);
  const std::string id = first_scene_id(server);
  const Reply fine = server.post_json("/api/predict", {{"scene", id}, {"params", {{"sampling.dt", 0.05}}}});
  ASSERT_EQ(fine.status, 422) << fine.body;
  EXPECT_NE(fine.json()["error"].get<std::string>().find("serve.max_states"), std::string::npos);
}

TEST(CompactReply, CountTunablesTakeWholeNumbersOnly) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const Reply fraction = server.post_json("/api/predict", {{"scene", id}, {"params", {{"sampling.offset_count", 2.5}}}});
  ASSERT_EQ(fraction.status, 400) << fraction.body;
  EXPECT_EQ(fraction.json()["field"], "params.sampling.offset_count");
  EXPECT_NE(fraction.json()["error"].get<std::string>().find("whole number"), std::string::npos);
  EXPECT_EQ(server.post_json("/api/predict", {{"scene", id}, {"params", {{"sampling.offset_count", 3}}}, {"states", "none"}}).status, 200);
  // /api/params says which tunables are counts, so the page can step them by one.
  bool offset_count_is_integer = false, max_speed_is_integer = true;
  const json params = server.get("/api/params").json();
  for (const auto& p : params["params"]) {
    if (p["name"] == "sampling.offset_count") offset_count_is_integer = p["integer"].get<bool>();
    if (p["name"] == "constraints.max_speed") max_speed_is_integer = p["integer"].get<bool>();
  }
  EXPECT_TRUE(offset_count_is_integer);
  EXPECT_FALSE(max_speed_is_integer);
}

TEST(SceneSampling, EverySampleLiesInItsTargetsT0RangeOnTheBenchmarkGrid) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const json scene = server.get("/api/scenes/" + id).json();
  const json& sampling = scene["sampling"];
  EXPECT_DOUBLE_EQ(sampling["dt"].get<double>(), 0.1);
  ASSERT_FALSE(sampling["samples"].empty());
  ASSERT_TRUE(sampling["usable"].get<bool>());
  const std::size_t history = sampling["history_steps"], future = sampling["future_steps"];
  EXPECT_EQ(sampling["t0_range"]["min"].get<std::size_t>(), history - 1);
  EXPECT_EQ(sampling["t0_range"]["max"].get<std::size_t>() + future + 1, sampling["num_steps"].get<std::size_t>());
  for (const auto& s : sampling["samples"]) {
    bool found = false;
    for (const auto& t : sampling["targets"])
      if (t["id"] == s["target"]) {
        found = true;
        EXPECT_LE(t["t0_min"].get<std::size_t>(), s["t0"].get<std::size_t>());
        EXPECT_GE(t["t0_max"].get<std::size_t>(), s["t0"].get<std::size_t>());
      }
    EXPECT_TRUE(found) << s.dump();
  }
  // Each end of a target's range is a t0 the server predicts at.
  const json& t = sampling["targets"][0];
  for (const char* end : {"t0_min", "t0_max"})
    EXPECT_EQ(server.post_json("/api/predict", {{"scene", id}, {"target", t["id"]}, {"t0", t[end]}, {"states", "none"}}).status, 200)
        << end;
}

TEST(SceneSampling, AShortSceneSaysWhichTunablesWouldMakeItUsable) {
  TestServer server;
  const std::string id = first_scene_id(server);
  const json scene = server.get("/api/scenes/" + id).json();
  const double duration = scene["sampling"]["num_steps"].get<double>() * 0.1;
  // History and future together longer than the scene.
  const double history = std::min(10.0, std::ceil(duration)), future = std::min(10.0, std::ceil(duration));
  const Reply reply = server.get("/api/scenes/" + id + "/samples?p.sample.history_s=" + std::to_string(history) +
                                 "&p.sample.future_s=" + std::to_string(future));
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json sampling = reply.json();
  EXPECT_FALSE(sampling["usable"].get<bool>());
  EXPECT_TRUE(sampling["t0_range"].is_null());
  EXPECT_TRUE(sampling["samples"].empty());
  const std::string hint = sampling["hint"].get<std::string>();
  EXPECT_NE(hint.find("sample.history_s"), std::string::npos) << hint;
  EXPECT_NE(hint.find("sample.future_s"), std::string::npos) << hint;
  EXPECT_EQ(server.get("/api/scenes/" + id + "/samples?bogus=1").status, 400);
}

TEST(WebMethods, TheMethodsRouteListsThePipelinesForecasters) {
  TestServer server;
  const Reply reply = server.get("/api/methods");
  ASSERT_EQ(reply.status, 200) << reply.body;
  std::vector<std::string> names;
  const json body = reply.json();
  for (const auto& m : body["methods"]) {
    names.push_back(m["name"]);
    EXPECT_FALSE(m["doc"].get<std::string>().empty());
    // No model is loaded in this test: only the methods that need none run here, and the
    // others say why not.
    const bool needs_a_model = m["name"] == "prime" || m["name"] == "regressor" || m["name"] == "nn" || m["name"] == "imported";
    EXPECT_EQ(m["served"].get<bool>(), !needs_a_model) << m;
    if (needs_a_model) EXPECT_FALSE(m["why_not"].get<std::string>().empty()) << m;
  }
  for (const char* expected : {"prime", "cv"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
}

// A 5 Hz recording (inD): the scene view keeps the raw 0.2 s steps, while samples are cut
// on the 10 Hz grid and predicted there.
TEST(SceneSampling, ARecordingAtAnotherRateGivesSamplesOnTheGridAndKeepsItsRawSteps) {
  PRIME_REQUIRE_SHARED_DATA(data);
  ServerOptions options = test_options();
  options.workbench.data_root = (data / "commonroad" / "germany").string();
  TestServer server(options);
  const std::string id = "DEU_AachenBendplatz-1_90_T-300";
  const Reply reply = server.get("/api/scenes/" + id);
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json scene = reply.json();
  EXPECT_NEAR(scene["dt"].get<double>(), 0.2, 1e-9);
  EXPECT_EQ(scene["tracks"][0]["x"].size(), scene["num_steps"].get<std::size_t>());
  const json& sampling = scene["sampling"];
  EXPECT_GT(sampling["num_steps"].get<std::size_t>(), scene["num_steps"].get<std::size_t>());
  ASSERT_FALSE(sampling["samples"].empty());
  const json& s = sampling["samples"][0];
  const Reply predicted =
      server.post_json("/api/predict", {{"scene", id}, {"target", s["target"]}, {"t0", s["t0"]}, {"states", "none"}});
  ASSERT_EQ(predicted.status, 200) << predicted.body;
  EXPECT_EQ(predicted.json()["sample"]["future_steps"], 30);
  EXPECT_NEAR(predicted.json()["sample"]["dt"].get<double>(), 0.1, 1e-9);
}

}  // namespace
}  // namespace prime::web::testing
