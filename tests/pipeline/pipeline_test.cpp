// The pipeline library on its own: the report's formula on hand-computed records, the
// exchange form's exact round trip, sample resolution and its typed errors, the split file,
// the settings, the registry, and a run that meets a sample without truth and a method that
// throws.
#include "io/dataset.h"
#include "pipeline/dataset_source.h"
#include "pipeline/forecaster.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "pipeline/param_catalog.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace prime;
using namespace prime::pipeline;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";

json method_record(double ade1, double fde1, bool mr1, double ade6, double fde6, bool mr6, double p_best,
                   std::size_t infeasible) {
  // p- and brier- terms as forecast_metrics defines them: minX + (-log p_best), + (1 - p_best)^2.
  return {{"minADE1", ade1},    {"minFDE1", fde1},   {"MR1", mr1},
          {"minADE6", ade6},    {"minFDE6", fde6},   {"MR6", mr6},
          {"best", 0},          {"p_minADE6", ade6 - std::log(p_best)},
          {"p_minFDE6", fde6 - std::log(p_best)},    {"brier_minFDE6", fde6 + (1 - p_best) * (1 - p_best)},
          {"p_best", p_best},   {"trajectories", 6}, {"infeasible", infeasible}};
}

json record(std::size_t index, const std::string& source, bool oracle_miss, const json& prime) {
  return {{"index", index},        {"scene", "s" + std::to_string(index)}, {"target", "t"}, {"t0", 19},
          {"source", source},      {"scored", true},        {"feasible", 10},
          {"oracle_fde", 0.5},     {"oracle_miss", oracle_miss},          {"prime_fallback", false},
          {"fallbacks", json::array()}, {"imported_missing", false},    {"methods", {{"prime", prime}}}};
}

TEST(EvalReport, MeansAndRatesOfHandComputedRecords) {
  // p_best = 1 and 0.5: -log 1 = 0, -log 0.5 = 0.693147..., (1 - 0.5)^2 = 0.25.
  std::vector<json> records = {
      record(0, "real", false, method_record(1.0, 2.0, false, 0.5, 1.0, false, 1.0, 0)),
      record(1, "real", true, method_record(3.0, 4.0, true, 1.5, 3.0, true, 0.5, 3)),
      record(2, "synthetic", false, method_record(2.0, 2.5, true, 1.0, 2.5, true, 1.0, 6)),
  };
  records.push_back({{"index", 3}, {"scene", "x"}, {"target", "t"}, {"t0", 5}, {"source", "real"}, {"scored", false},
                     {"metrics", "no ground truth"}});
  records.push_back({{"index", 4}, {"scene", "y"}, {"target", "u"}, {"t0", 7}, {"source", "real"}, {"scored", false},
                     {"failed", "regressor: trained for 30 future steps, asked for 60"}});
  const json r = summarize_records(records, {"prime"});
  EXPECT_EQ(r["samples"], 3);
  EXPECT_DOUBLE_EQ(r["oracle_MR"].get<double>(), 1.0 / 3.0);
  const json& p = r["methods"]["prime"];
  EXPECT_DOUBLE_EQ(p["minADE1"].get<double>(), 2.0);        // (1 + 3 + 2) / 3
  EXPECT_DOUBLE_EQ(p["minFDE1"].get<double>(), 8.5 / 3.0);  // (2 + 4 + 2.5) / 3
  EXPECT_DOUBLE_EQ(p["MR1"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p["minADE6"].get<double>(), 1.0);        // (0.5 + 1.5 + 1) / 3
  EXPECT_DOUBLE_EQ(p["minFDE6"].get<double>(), 6.5 / 3.0);
  EXPECT_NEAR(p["p_minFDE6"].get<double>(), (1.0 + 3.0 + 0.693147180559945 + 2.5) / 3.0, 1e-12);
  EXPECT_NEAR(p["p_minADE6"].get<double>(), (0.5 + 1.5 + 0.693147180559945 + 1.0) / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(p["brier_minFDE6"].get<double>(), (1.0 + 3.25 + 2.5) / 3.0);
  EXPECT_DOUBLE_EQ(p["MR6"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(p["infeasible"].get<double>(), 9.0 / 18.0);  // 0 + 3 + 6 of 3 x 6 trajectories
  // Real scenes apart: samples 0 and 1 only.
  EXPECT_EQ(r["by_source"]["real"]["samples"], 2);
  EXPECT_DOUBLE_EQ(r["by_source"]["real"]["methods"]["prime"]["minFDE6"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(r["by_source"]["real"]["oracle_MR"].get<double>(), 0.5);
  EXPECT_EQ(r["samples_without_full_truth"], 1);
  ASSERT_EQ(r["samples_failed"].size(), 1u);
  EXPECT_EQ(r["samples_failed"][0]["scene"], "y");
  EXPECT_NE(r["samples_failed"][0]["reason"].get<std::string>().find("regressor"), std::string::npos);
}

TEST(EvalReport, EveryRecordingSourceIsReportedApart) {
  // Two freeway samples (one with an oracle miss) and one intersection: each source its own means.
  std::vector<json> records = {
      record(0, "real", false, method_record(1.0, 2.0, false, 0.5, 1.0, false, 1.0, 0)),
      record(1, "real", true, method_record(3.0, 4.0, true, 1.5, 3.0, true, 0.5, 3)),
      record(2, "real", false, method_record(2.0, 2.5, true, 1.0, 2.5, true, 1.0, 6)),
  };
  records[0]["dataset"] = records[1]["dataset"] = "ngsim-us101";
  records[2]["dataset"] = "interaction";
  const json r = summarize_records(records, {"prime"});
  ASSERT_EQ(r["by_dataset"].size(), 2u) << r["by_dataset"];
  EXPECT_EQ(r["by_dataset"]["ngsim-us101"]["samples"], 2);
  EXPECT_DOUBLE_EQ(r["by_dataset"]["ngsim-us101"]["oracle_MR"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(r["by_dataset"]["ngsim-us101"]["methods"]["prime"]["minFDE6"].get<double>(), 2.0);  // (1 + 3) / 2
  EXPECT_EQ(r["by_dataset"]["interaction"]["samples"], 1);
  EXPECT_DOUBLE_EQ(r["by_dataset"]["interaction"]["methods"]["prime"]["MR6"].get<double>(), 1.0);
  // Pooled by dataset: one NGSIM location of two samples and another of one.
  records[2]["dataset"] = "ngsim-lankershim";
  const json pooled = summarize_records(records, {"prime"});
  ASSERT_EQ(pooled["by_family"].size(), 1u) << pooled["by_family"];
  EXPECT_EQ(pooled["by_family"]["ngsim"]["samples"], 3);
  EXPECT_DOUBLE_EQ(pooled["by_family"]["ngsim"]["methods"]["prime"]["minFDE6"].get<double>(), 6.5 / 3.0);  // (1 + 3 + 2.5) / 3
  EXPECT_DOUBLE_EQ(pooled["by_family"]["ngsim"]["methods"]["prime"]["MR6"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(pooled["by_dataset"].size(), 2u);
  // A record written before "dataset" existed counts under its real/synthetic source.
  records[2].erase("dataset");
  EXPECT_EQ(summarize_records(records, {"prime"})["by_dataset"]["real"]["samples"], 1);
}

TEST(DatasetSource, ADatasetIsItsSourcesNameUpToTheFirstDash) {
  EXPECT_EQ(dataset_family("ngsim-lankershim"), "ngsim");
  EXPECT_EQ(dataset_family("av2-sensor"), "av2");
  EXPECT_EQ(dataset_family("commonroad-germany"), "commonroad");
  EXPECT_EQ(dataset_family("interaction"), "interaction");
  EXPECT_EQ(dataset_family(""), "");
}

TEST(DatasetSource, NamesTheRecordingAScenesComesFrom) {
  Scene scene;
  scene.source.format = SourceFormat::CommonRoad;
  for (const auto& [id, source] : {std::pair{"USA_US101-1_1_T-1", "ngsim-us101"}, {"USA_Peach-2_1_T-1", "ngsim-peachtree"},
                                   {"USA_Lanker-1_2_T-1", "ngsim-lankershim"}, {"DEU_Flensburg-1_1_T-1", "commonroad-germany"}}) {
    scene.id = id;
    EXPECT_EQ(dataset_source(scene), source) << id;
  }
  scene.source.format = SourceFormat::Av2Sensor;
  EXPECT_EQ(dataset_source(scene), "av2-sensor");
}

TEST(ExchangeForm, AWrittenLineReadsBackAsTheSameDoubles) {
  Forecast f;
  f.trajectories = {{Vec2(0.1 + 0.2, 1.0 / 3.0), Vec2(-1234567.890123456789, 1e-17)},
                    {Vec2(std::nextafter(2.0, 3.0), 4.0), Vec2(5.5, -0.0)}};
  f.probabilities = {1.0 / 3.0, 2.0 / 3.0};
  const fs::path file = prime::testing::scratch_dir("exchange_form") / "p.jsonl";
  prime::testing::write_file(file, prediction_line("scene", "track", 49, f).dump() + "\n");
  const auto read = read_predictions(file.string());
  ASSERT_EQ(read.count("scene/track/49"), 1u);
  const Forecast& g = read.at("scene/track/49");
  ASSERT_EQ(g.trajectories.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_EQ(g.trajectories[i][j].x(), f.trajectories[i][j].x()) << i << "," << j;
      EXPECT_EQ(g.trajectories[i][j].y(), f.trajectories[i][j].y()) << i << "," << j;
    }
  EXPECT_EQ(g.probabilities, f.probabilities);
}

TEST(SampleResolution, DefaultTargetAndExactWindowsWithTypedErrors) {
  const io::DatasetIndex index = index_or_fail(kSamples);
  const Scene scene = io::load_scene(index.scenes.front());
  const SampleSettings settings = SampleSettings::from(default_params());
  const PredictionSample first = resolve_sample(scene, settings, std::nullopt, std::nullopt);
  EXPECT_EQ(first.target_id, select_samples(scene, settings).samples.front().target_id);
  const PredictionSample exact = resolve_sample(scene, settings, first.target_id, first.t0);
  EXPECT_EQ(exact.t0, first.t0);
  EXPECT_EQ(exact.future_steps, first.future_steps);
  try {
    resolve_sample(scene, settings, std::string("no-such-track"), std::nullopt);
    ADD_FAILURE() << "an unknown track was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "target");
    EXPECT_EQ(e.kind(), InputError::Kind::NotFound);
  }
  try {
    resolve_sample(scene, settings, first.target_id, scene.num_steps);
    ADD_FAILURE() << "a t0 past the end was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "t0");
    EXPECT_NE(std::string(e.what()).find("valid:"), std::string::npos) << e.what();
  }
  try {
    find_scene(index, "nope");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scene");
    EXPECT_EQ(e.kind(), InputError::Kind::NotFound);
  }
}

TEST(SplitFile, ReadsEachPartAndNamesWhatIsWrong) {
  const fs::path dir = prime::testing::scratch_dir("split_file");
  prime::testing::write_file(dir / "split.json",
                             R"({"name": "t", "doc": "two scenes", "train": ["a", "b"], "val": ["c"]})");
  EXPECT_EQ(read_split((dir / "split.json").string(), "train"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(read_split((dir / "split.json").string(), "val"), (std::vector<std::string>{"c"}));
  prime::testing::write_file(dir / "bad.json", R"({"train": ["a", 3]})");
  for (const auto& [file, part, expected] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"bad.json", "train", "train[1]"}, {"bad.json", "val", "no \"val\""}, {"none.json", "val", "cannot open"},
           {"split.json", "test", "train or val"}}) {
    try {
      read_split((dir / file).string(), part);
      ADD_FAILURE() << file << " " << part;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "split");
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

// The committed split names scenes by the id the readers give them: a listed id that no scene
// of ../shared/data has (a renamed reader, a typo) silently sends that recording to the
// val_fraction rule instead of the side the split chose.
TEST(SplitFile, EveryIdOfTheCommittedSplitIsASceneOfTheSharedData) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const io::DatasetIndex index = index_or_fail(data.string());
  std::set<std::string> ids;
  for (const auto& entry : index.scenes) ids.insert(entry.id);
  const std::string file = std::string(PRIME_SOURCE_DIR) + "/" + kDefaultSplitFile;
  std::set<std::string> train;
  for (const auto& id : read_split(file, "train")) {
    train.insert(id);
    EXPECT_TRUE(ids.count(id)) << "train id " << id << " is no scene of " << data;
  }
  ASSERT_FALSE(train.empty());
  const auto val = read_split(file, "val");
  ASSERT_FALSE(val.empty());
  for (const auto& id : val) {
    EXPECT_TRUE(ids.count(id)) << "val id " << id << " is no scene of " << data;
    EXPECT_FALSE(train.count(id)) << id << " is on both sides";
  }
}

TEST(BenchmarkSettings, EachPresetSetsItsHorizonsThroughTheOneFunction) {
  for (const auto& [name, history, future] :
       std::vector<std::tuple<std::string, double, double>>{{"av1", 2.0, 3.0}, {"av2", 5.0, 6.0}, {"interaction", 1.0, 3.0}}) {
    ParamSet params = default_params();
    apply_setting(params, name);
    EXPECT_DOUBLE_EQ(params.get("sample.history_s"), history) << name;
    EXPECT_DOUBLE_EQ(params.get("sample.future_s"), future) << name;
  }
  ParamSet params = default_params();
  try {
    apply_setting(params, "av3");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "setting");
    EXPECT_NE(std::string(e.what()).find("interaction"), std::string::npos) << e.what();
  }
}

TEST(ForecasterRegistry, ListsEveryMethodOnceAndRefusesUnknownBaselines) {
  std::vector<std::string> names;
  for (const auto& e : forecasters()) names.push_back(e.name);
  EXPECT_EQ(names, (std::vector<std::string>{"prime", "cv", "ranker", "regressor", "nn", "imported"}));
  EXPECT_EQ(method_list("ranker,cv,ranker"), (std::vector<std::string>{"prime", "ranker", "cv"}));
  try {
    method_list("cv,prime");
    ADD_FAILURE() << "prime is not a baseline";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "baselines");
    EXPECT_NE(std::string(e.what()).find("cv, ranker, regressor and nn"), std::string::npos) << e.what();
  }
  // A method whose model is not loaded says so when the run is put together.
  EXPECT_THROW(MethodSet({"prime"}, MethodModels{}), InputError);
}

// A method that cannot serve one scene's samples.
class FailsOnOneScene : public Forecaster {
 public:
  explicit FailsOnOneScene(std::string scene) : scene_(std::move(scene)) {}
  MethodForecast predict(const ForecastInput& in) const override {
    if (in.scene.id == scene_) throw std::runtime_error("cannot serve this scene");
    return {Forecast{{Polyline(in.sample.future_steps, in.state.position)}, {1.0}}};
  }

 private:
  std::string scene_;
};

TEST(DatasetRun, AFailingMethodIsNamedAndCountedAndASampleWithoutTruthIsPredictedButNotScored) {
  const io::DatasetIndex index = index_or_fail(kSamples);
  const RunSettings settings = RunSettings::from(default_params());
  std::vector<std::pair<std::string, std::unique_ptr<Forecaster>>> list;
  list.emplace_back("odd", std::make_unique<FailsOnOneScene>(index.scenes[1].id));
  const MethodSet methods(std::move(list));
  SampleFilter filter;
  filter.limit = 12;
  std::vector<json> records;
  const DatasetWalk walk = for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
        records.push_back(evaluate_sample(scene, sample, i, methods, settings));
      },
      "test");
  ASSERT_EQ(records.size(), 12u);
  std::size_t odd = 0;
  for (const json& r : records) {
    const bool is_odd = r["scene"] == index.scenes[1].id;
    odd += is_odd;
    EXPECT_EQ(r["scored"].get<bool>(), !is_odd) << r.dump();
    if (is_odd) {
      EXPECT_EQ(r["failed"], "odd: cannot serve this scene");
    }
  }
  ASSERT_GT(odd, 0u);
  ASSERT_LT(odd, records.size());
  const json report = summarize_records(records, {"odd"});
  EXPECT_EQ(report["samples"], 12 - odd);
  EXPECT_EQ(report["samples_failed"].size(), odd);
  EXPECT_EQ(walk.samples_visited, 12u);

  // The truth removed (as in an AV2 test scenario): predicted, not scored, not failed.
  Scene scene = io::load_scene(index.scenes.front());
  const PredictionSample sample = select_samples(scene, settings.samples).samples.front();
  Track& target = *const_cast<Track*>(scene.find_track(sample.target_id));
  for (std::size_t k = sample.t0 + 1; k < target.steps(); ++k) target.valid[k] = 0;
  const MethodSet cv({"cv"}, MethodModels{});
  std::map<std::string, Forecast> forecasts;
  const json r = evaluate_sample(scene, sample, 0, cv, settings, &forecasts);
  EXPECT_FALSE(r["scored"].get<bool>());
  EXPECT_EQ(r["metrics"], "no ground truth");
  EXPECT_FALSE(r.contains("failed"));
  ASSERT_EQ(forecasts.count("cv"), 1u);
  EXPECT_EQ(forecasts["cv"].trajectories.front().size(), sample.future_steps);
}

}  // namespace
