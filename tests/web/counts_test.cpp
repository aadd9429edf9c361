// Live constraint tuning: the counts /api/predict reports for a parameter set are exactly
// those of generate_candidates with the same ParamSet.
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "io/candidate_json.h"
#include "io/dataset.h"
#include "pipeline/param_catalog.h"
#include "scene/samples.h"

// After the engine headers: httplib.h's <resolv.h> breaks Eigen.
#include "tests/web/web_client.h"

#include <gtest/gtest.h>

namespace {

using nlohmann::json;
using prime::web::testing::TestServer;

struct Counts {
  std::size_t feasible = 0, rejected = 0, paths = 0;
  std::map<std::string, std::size_t> by_reason;
};

Counts engine_counts(const std::string& scene_id, const prime::ParamSet& params) {
  const auto index = prime::io::index_dataset(std::string(PRIME_SOURCE_DIR) + "/samples");
  const prime::io::SceneEntry* entry = nullptr;
  for (const auto& e : index.scenes)
    if (e.id == scene_id) entry = &e;
  const prime::Scene scene = prime::io::load_scene(*entry);
  const auto selection = prime::select_samples(scene, prime::SampleSettings::from(params));
  const auto set = prime::generate_candidates(scene, selection.samples.at(0), prime::GeneratorSettings::from(params));
  Counts c{set.feasible.size(), set.rejected.size(), set.paths.size(), {}};
  for (auto r : prime::kRejectReasons) c.by_reason[prime::to_string(r)] = set.rejected_by_reason[static_cast<std::size_t>(r)];
  return c;
}

Counts api_counts(const TestServer& server, const std::string& scene_id, const json& params) {
  const auto reply = server.post_json("/api/predict", {{"scene", scene_id}, {"params", params}, {"states", "none"}});
  EXPECT_EQ(reply.status, 200) << reply.body;
  const json body = reply.json();
  Counts c{body["counts"]["feasible"], body["counts"]["rejected"], body["counts"]["paths"], {}};
  for (const auto& [reason, count] : body["rejected_by_reason"].items()) c.by_reason[reason] = count.get<std::size_t>();
  return c;
}

TEST(WebApi, ChangingAParameterChangesCountsExactlyAsTheGenerator) {
  TestServer server;
  const std::string id = server.get("/api/scenes?limit=1").json()["scenes"][0]["id"];
  const json tuned = {{"constraints.max_curvature", 0.05}, {"sampling.offset_count", 5}};
  prime::ParamSet params = prime::default_params();
  const Counts defaults_engine = engine_counts(id, params);
  params.set("constraints.max_curvature", 0.05);
  params.set("sampling.offset_count", 5);
  const Counts tuned_engine = engine_counts(id, params);

  const Counts defaults_api = api_counts(server, id, json::object());
  const Counts tuned_api = api_counts(server, id, tuned);
  EXPECT_EQ(defaults_api.feasible, defaults_engine.feasible);
  EXPECT_EQ(defaults_api.rejected, defaults_engine.rejected);
  EXPECT_EQ(defaults_api.by_reason, defaults_engine.by_reason);
  EXPECT_EQ(tuned_api.feasible, tuned_engine.feasible);
  EXPECT_EQ(tuned_api.rejected, tuned_engine.rejected);
  EXPECT_EQ(tuned_api.paths, tuned_engine.paths);
  EXPECT_EQ(tuned_api.by_reason, tuned_engine.by_reason);
  // The tuning really changed something, so the comparison above is not vacuous.
  EXPECT_NE(tuned_api.feasible + tuned_api.rejected, defaults_api.feasible + defaults_api.rejected);
}

TEST(WebApi, PredictCandidatesMatchTheSharedCandidateJson) {
  TestServer server;
  const std::string id = server.get("/api/scenes?limit=1").json()["scenes"][0]["id"];
  // The plain-array form is io::candidate_json's exactly (the float32 columns: compact_reply_test.cpp).
  const json api = server.post_json("/api/predict", {{"scene", id}, {"encoding", "json"}}).json();
  const auto index = prime::io::index_dataset(std::string(PRIME_SOURCE_DIR) + "/samples");
  const prime::Scene scene = prime::io::load_scene(index.scenes.at(0));
  ASSERT_EQ(scene.id, id);
  const prime::ParamSet params = prime::default_params();
  const auto sample = prime::select_samples(scene, prime::SampleSettings::from(params)).samples.at(0);
  const auto set = prime::generate_candidates(scene, sample, prime::GeneratorSettings::from(params));
  const json expected = prime::io::candidate_set_json(set, prime::io::StateDetail::All, prime::oracle(set, scene, sample));
  EXPECT_EQ(api["feasible_candidates"], expected["feasible_candidates"]);
  EXPECT_EQ(api["rejected_candidates"], expected["rejected_candidates"]);
  EXPECT_EQ(api["paths"], expected["paths"]);
  EXPECT_EQ(api["counts"], expected["counts"]);
  EXPECT_EQ(api["oracle"], expected["oracle"]);
}

}  // namespace
