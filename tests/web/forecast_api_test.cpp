// The compare tab's methods and the page's downloads: POST /api/forecast runs the
// pipeline's Forecaster registry on one sample as `prime eval` does (PRIME's numbers equal
// the predict reply's), says why a method cannot run here, and the figure routes draw the
// evaluator's scores and leave out the rejection reasons the page hides.
#include "baselines/regressor.h"  // engine headers before httplib (its <resolv.h> breaks Eigen)
#include "evaluator/evaluator.h"

#include "tests/web/web_client.h"

#include <gtest/gtest.h>

#include <numeric>
#include <string>

namespace prime::web::testing {
namespace {

using nlohmann::json;

const std::string kModels = std::string(PRIME_SOURCE_DIR) + "/samples/model/";

ServerOptions options_with_models(bool regressor) {
  ServerOptions options = test_options();
  static const auto model = std::make_shared<const Evaluator>(Evaluator::load(kModels + "prime.pt"));
  static const auto baseline = std::make_shared<const Regressor>(Regressor::load(kModels + "regressor.pt"));
  options.workbench.model = model;
  if (regressor) options.workbench.regressor = baseline;
  else options.workbench.regressor_message = "no regressor loaded (test)";
  return options;
}

const json& method(const json& reply, const std::string& name) {
  for (const json& m : reply["methods"])
    if (m["name"] == name) return m;
  static const json none;
  ADD_FAILURE() << "no method " << name << " in " << reply.dump().substr(0, 400);
  return none;
}

TEST(ForecastApi, EveryServedMethodForecastsTheSampleAndPrimeMatchesThePredictReply) {
  TestServer server(options_with_models(true));
  const std::string scene = first_scene_id(server);
  const json predicted = server.post_json("/api/predict", {{"scene", scene}, {"states", "none"}}).json();
  const Reply reply = server.post_json("/api/forecast", {{"scene", scene}});
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json forecast = reply.json();
  EXPECT_EQ(forecast["sample"]["target"], predicted["sample"]["target"]);
  EXPECT_EQ(forecast["sample"]["t0"], predicted["sample"]["t0"]);
  const std::size_t steps = forecast["sample"]["future_steps"];
  for (const char* name : {"prime", "cv", "ranker", "regressor"}) {
    const json& m = method(forecast, name);
    ASSERT_FALSE(m.contains("error")) << name << ": " << m["error"];
    ASSERT_FALSE(m["trajectories"].empty()) << name;
    EXPECT_LE(m["trajectories"].size(), 6u) << name;
    double total = 0.0;
    for (const json& t : m["trajectories"]) {
      EXPECT_EQ(t["x"].size(), steps) << name;
      total += t["probability"].get<double>();
    }
    EXPECT_NEAR(total, 1.0, 1e-3) << name;
    ASSERT_TRUE(m["metrics"].contains("k6")) << name << ": " << m["metrics"];
  }
  // PRIME through the registry is the predict route's PRIME: the same metrics, exactly.
  for (const char* k : {"k1", "k6"})
    for (const char* metric : {"minADE", "minFDE"})
      EXPECT_EQ(method(forecast, "prime")["metrics"][k][metric].get<double>(), predicted["metrics"][k][metric].get<double>())
          << k << " " << metric;
  // A method that learned nothing differs from the learned ones somewhere.
  EXPECT_NE(method(forecast, "cv")["trajectories"][0]["x"], method(forecast, "prime")["trajectories"][0]["x"]);
}

TEST(ForecastApi, AMethodWithoutItsModelIsNamedWithTheReasonAndUnknownNamesAreRefused) {
  TestServer server(options_with_models(false));
  const std::string scene = first_scene_id(server);
  const json listed = server.get("/api/methods").json();
  bool regressor_listed = false;
  for (const json& m : listed["methods"])
    if (m["name"] == "regressor") {
      regressor_listed = true;
      EXPECT_FALSE(m["served"].get<bool>());
      EXPECT_NE(m["why_not"].get<std::string>().find("regressor"), std::string::npos) << m;
    }
  EXPECT_TRUE(regressor_listed);
  const json served = listed["served"];
  EXPECT_NE(std::find(served.begin(), served.end(), "cv"), served.end());

  const json by_default = server.post_json("/api/forecast", {{"scene", scene}}).json();
  for (const json& m : by_default["methods"]) EXPECT_NE(m["name"], "regressor") << "the default runs only what is served";
  const json asked = server.post_json("/api/forecast", {{"scene", scene}, {"methods", {"cv", "regressor"}}}).json();
  ASSERT_EQ(asked["methods"].size(), 2u);
  EXPECT_FALSE(method(asked, "cv").contains("error"));
  EXPECT_TRUE(method(asked, "regressor").contains("error"));
  EXPECT_FALSE(method(asked, "regressor").contains("trajectories"));

  const Reply unknown = server.post_json("/api/forecast", {{"scene", scene}, {"methods", {"cv", "crystal_ball"}}});
  EXPECT_EQ(unknown.status, 400);
  EXPECT_EQ(unknown.json()["field"], "methods");
  EXPECT_EQ(server.post_json("/api/forecast", {{"scene", scene}, {"states", "all"}}).status, 400);
  EXPECT_EQ(server.post_json("/api/forecast", {{"scene", "no-such-scene"}}).status, 404);
}

TEST(FigureDownloads, HiddenReasonsAreLeftOutAndTheScoresLayerIsDrawn) {
  TestServer server(options_with_models(false));
  const std::string scene = first_scene_id(server);
  // A tight curvature limit: candidates rejected for curvature (drawn in that reason's colour).
  const std::string base = "/api/figure.svg?scene=" + scene + "&p.constraints.max_curvature=0.08&no-legend=1&layers=rejected";
  const json reasons = server.post_json("/api/predict", {{"scene", scene}, {"states", "none"}}).json()["reasons"];
  std::string curvature_colour;
  for (const json& r : reasons)
    if (r["name"] == "curvature") curvature_colour = r["colour"];
  ASSERT_FALSE(curvature_colour.empty());
  const Reply shown = server.get(base);
  const Reply hidden = server.get(base + "&hide=curvature");
  ASSERT_EQ(shown.status, 200) << shown.body;
  ASSERT_EQ(hidden.status, 200) << hidden.body;
  EXPECT_NE(shown.body.find(curvature_colour), std::string::npos) << "no curvature rejection drawn in " << curvature_colour;
  EXPECT_EQ(hidden.body.find(curvature_colour), std::string::npos) << "hide=curvature still draws them";
  EXPECT_LT(hidden.body.size(), shown.body.size());
  const Reply bad = server.get(base + "&hide=curvature,telepathy");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["field"], "hide");

  // The scores layer: the best-scored candidate in the colour map's top stop.
  const Reply scores = server.get("/api/figure.svg?scene=" + scene + "&no-legend=1&layers=map,scores");
  ASSERT_EQ(scores.status, 200) << scores.body;
  const Reply no_scores = server.get("/api/figure.svg?scene=" + scene + "&no-legend=1&layers=map");
  EXPECT_NE(scores.body.find("#fde725"), std::string::npos);
  EXPECT_EQ(no_scores.body.find("#fde725"), std::string::npos);

  TestServer without_model;
  EXPECT_EQ(without_model.get("/api/figure.svg?scene=" + scene + "&layers=map,scores").status, 409);
}

}  // namespace
}  // namespace prime::web::testing
