// What playback asks of the server: the evaluator's workers score side by side with the
// numbers of a serial run, a frame can come without the evaluator ("score": false), and a
// reply can carry only the state columns the map draws ("state_fields").
#include "evaluator/evaluator.h"  // engine headers before httplib (its <resolv.h> breaks Eigen)

#include "tests/web/web_client.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

namespace prime::web::testing {
namespace {

using nlohmann::json;

const std::string kModel = std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt";

std::shared_ptr<const Evaluator> shipped_model() {
  static const auto model = std::make_shared<const Evaluator>(Evaluator::load(kModel));
  return model;
}

WorkbenchOptions options_with_model() {
  WorkbenchOptions options = test_options().workbench;
  options.model = shipped_model();
  return options;
}

// The reply without what depends on the clock.
json without_timings(const std::string& text) {
  json reply = json::parse(text);
  reply.erase("server_ms");
  reply.erase("timing_ms");
  if (reply["prediction"].is_object()) reply["prediction"].erase("evaluator_ms");
  return reply;
}

std::string request_body(const std::string& scene, const std::string& target, std::size_t t0, const json& extra = json::object()) {
  json body{{"scene", scene}, {"target", target}, {"t0", t0}};
  for (const auto& [k, v] : extra.items()) body[k] = v;
  return body.dump();
}

struct FirstSample {
  std::string scene, target;
  std::size_t t0 = 0;
};

FirstSample first_sample(Workbench& workbench) {
  const json page = workbench.scenes({{"limit", "1"}});
  FirstSample s;
  s.scene = page["scenes"][0]["id"];
  const json reply = json::parse(*workbench.predict(workbench.parse_predict(json{{"scene", s.scene}, {"states", "none"}}.dump())));
  s.target = reply["sample"]["target"];
  s.t0 = reply["sample"]["t0"];
  return s;
}

TEST(PlaybackFrames, WorkersScoringAtOnceGiveTheRepliesOfOneScoringAfterTheOther) {
  Workbench serial(options_with_model()), parallel(options_with_model());
  const FirstSample s = first_sample(serial);
  constexpr std::size_t kSteps = 6;
  std::vector<json> expected;
  for (std::size_t k = 0; k < kSteps; ++k)
    expected.push_back(without_timings(*serial.predict(serial.parse_predict(request_body(s.scene, s.target, s.t0 + k)))));
  // Every step on its own thread, all started together, twice over (two threads per sample
  // race for the same cache entry too).
  std::vector<std::string> got(2 * kSteps);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < got.size(); ++i)
    threads.emplace_back([&, i] { got[i] = *parallel.predict(parallel.parse_predict(request_body(s.scene, s.target, s.t0 + i % kSteps))); });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < got.size(); ++i) {
    const json reply = without_timings(got[i]);
    ASSERT_TRUE(reply["prediction"].is_object()) << "step " << i % kSteps << " was not scored";
    EXPECT_EQ(reply, expected[i % kSteps]) << "step " << i % kSteps;
  }
}

TEST(PlaybackFrames, AnUnscoredFrameIsTheScoredRepliesCandidatesWithoutTheEvaluator) {
  Workbench workbench(options_with_model());
  const FirstSample s = first_sample(workbench);
  json scored = without_timings(*workbench.predict(workbench.parse_predict(request_body(s.scene, s.target, s.t0 + 1))));
  json frame = without_timings(
      *workbench.predict(workbench.parse_predict(request_body(s.scene, s.target, s.t0 + 1, {{"score", false}}))));
  EXPECT_TRUE(scored["scored"].get<bool>());
  EXPECT_FALSE(frame["scored"].get<bool>());
  ASSERT_TRUE(scored["prediction"].is_object());
  EXPECT_TRUE(frame["prediction"].is_null());
  EXPECT_TRUE(frame["metrics"].is_null());
  for (const char* key : {"feasible_candidates", "rejected_candidates", "feasible_states", "rejected_states", "ground_truth",
                          "counts", "paths", "sample"})
    EXPECT_EQ(frame[key], scored[key]) << key;
  EXPECT_THROW(workbench.parse_predict(request_body(s.scene, s.target, s.t0, {{"score", "no"}})), ApiError);
}

TEST(PlaybackFrames, StateFieldsSendOnlyTheNamedColumnsWithTheFullReplysValues) {
  Workbench workbench(test_options().workbench);
  const FirstSample s = first_sample(workbench);
  const json full = json::parse(*workbench.predict(workbench.parse_predict(request_body(s.scene, s.target, s.t0))));
  const std::string light_text =
      *workbench.predict(workbench.parse_predict(request_body(s.scene, s.target, s.t0, {{"state_fields", {"x", "y"}}})));
  const json light = json::parse(light_text);
  EXPECT_EQ(light["state_columns"]["fields"], json({"x", "y"}));
  for (const char* list : {"feasible_states", "rejected_states"}) {
    ASSERT_TRUE(light[list].is_object()) << list;
    EXPECT_EQ(light[list]["steps"], full[list]["steps"]);
    EXPECT_EQ(light[list]["columns"].size(), 2u);
    EXPECT_EQ(light[list]["columns"]["x"], full[list]["columns"]["x"]);
    EXPECT_EQ(light[list]["columns"]["y"], full[list]["columns"]["y"]);
  }
  EXPECT_EQ(light["feasible_candidates"], full["feasible_candidates"]);
  EXPECT_LT(light_text.size() * 2, workbench.predict(workbench.parse_predict(request_body(s.scene, s.target, s.t0)))->size());

  const auto field_of_error = [&](const json& extra) {
    try {
      workbench.parse_predict(request_body(s.scene, s.target, s.t0, extra));
    } catch (const ApiError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field_of_error({{"state_fields", {"x", "speed_of_light"}}}), "state_fields");
  EXPECT_EQ(field_of_error({{"state_fields", {"x", "x"}}}), "state_fields");
  EXPECT_EQ(field_of_error({{"state_fields", json::array()}}), "state_fields");
  EXPECT_EQ(field_of_error({{"state_fields", {"x"}}, {"encoding", "json"}}), "state_fields");
}

}  // namespace
}  // namespace prime::web::testing
