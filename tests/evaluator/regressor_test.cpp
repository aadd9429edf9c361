// The learning-only regressor's network: its output contract, model files, and that its
// winner-takes-all training learns (overfits a handful of samples) deterministically.
#include "baselines/regressor.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <cmath>
#include <functional>

namespace prime {
namespace {

// Small enough that a few hundred steps take seconds.
RegressorSettings tiny_regressor() {
  RegressorSettings s;
  s.hidden = 16;
  s.conv_channels = 8;
  s.mlp_hidden = 64;
  return s;
}

std::vector<RegressorExample> regressor_examples(const ModelSettings& inputs, std::size_t limit) {
  std::vector<RegressorExample> out;
  for (const auto& s : testing::sample_scenes()) {
    if (out.size() >= limit) break;
    if (auto ex = make_regressor_example(s.scene, s.sample, s.set, inputs)) out.push_back(std::move(*ex));
  }
  return out;
}

void expect_same_forecast(const Forecast& a, const Forecast& b) {
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  EXPECT_EQ(a.probabilities, b.probabilities);
  for (std::size_t m = 0; m < a.trajectories.size(); ++m) EXPECT_EQ(a.trajectories[m], b.trajectories[m]) << m;
}

TEST(Regressor, DefaultSizeIsComparableToPrimesEvaluator) {
  const Regressor model(RegressorSettings{}, ModelSettings{}, 1);
  std::printf("regressor parameters: %zu\n", model.parameter_count());
  EXPECT_GE(model.parameter_count(), 800000u);
  EXPECT_LE(model.parameter_count(), 1100000u);
}

TEST(Regressor, AFreshModelPredictsKTrajectoriesOfTFPointsWithProbabilitiesSummingToOne) {
  const ModelSettings inputs = testing::tiny_model();
  const Regressor model(tiny_regressor(), inputs, 3);
  const auto& scenes = testing::sample_scenes();
  ASSERT_FALSE(scenes.empty());
  for (std::size_t i = 0; i < std::min<std::size_t>(scenes.size(), 6); ++i) {
    const auto& s = scenes[i];
    ASSERT_EQ(s.sample.future_steps, 30u);
    // With the generator's set, and with an empty one (no path, no state): history only.
    for (const CandidateSet& set : {s.set, CandidateSet{}}) {
      const Forecast f = model.predict(s.scene, s.sample, set);
      ASSERT_EQ(f.trajectories.size(), 6u);
      ASSERT_EQ(f.probabilities.size(), 6u);
      double total = 0.0;
      for (std::size_t m = 0; m < 6; ++m) {
        total += f.probabilities[m];
        if (m > 0) {
          EXPECT_LE(f.probabilities[m], f.probabilities[m - 1]);  // most probable first
        }
        ASSERT_EQ(f.trajectories[m].size(), 30u);
        for (const Vec2& p : f.trajectories[m]) EXPECT_TRUE(std::isfinite(p.x()) && std::isfinite(p.y()));
        // World coordinates: an untrained net stays within tens of metres of the target.
        const Vec2 last = s.scene.find_track(s.sample.target_id)->position[s.sample.t0];
        EXPECT_LT((f.trajectories[m].front() - last).norm(), 100.0);
      }
      EXPECT_NEAR(total, 1.0, 1e-9);
    }
    // Every searched path reaches the network, including when no candidate survives.
    CandidateSet rejected_all = s.set;
    rejected_all.feasible.clear();
    for (auto& p : rejected_all.paths) p.feasible = 0;
    EXPECT_EQ(build_regressor_features(s.scene, s.sample, rejected_all, inputs).num_paths,
              std::min(s.set.paths.size(), inputs.max_paths));
    EXPECT_EQ(model.predict(s.scene, s.sample, rejected_all).trajectories.size(), 6u);
  }
}

TEST(Regressor, AnotherHorizonIsRefusedNamingBothLengths) {
  const Regressor model(tiny_regressor(), testing::tiny_model(), 3);
  const auto& s = testing::sample_scenes().front();
  PredictionSample longer = s.sample;
  longer.future_steps = 60;
  try {
    model.predict(s.scene, longer, s.set);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("30"), std::string::npos) << what;
    EXPECT_NE(what.find("60"), std::string::npos) << what;
  }
}

TEST(Regressor, SaveLoadGivesIdenticalPredictions) {
  const auto dir = testing::scratch_dir("regressor_model_file");
  const std::string path = (dir / "r.pt").string();
  const Regressor model(tiny_regressor(), testing::tiny_model(), 5);
  model.save(path, R"({"note": "round trip"})");
  const Regressor loaded = Regressor::load(path);
  EXPECT_EQ(loaded.parameter_count(), model.parameter_count());
  EXPECT_EQ(loaded.settings().values(), model.settings().values());
  EXPECT_EQ(loaded.settings().future_steps, 30u);
  EXPECT_EQ(loaded.settings().history_steps, 20u);
  EXPECT_EQ(loaded.inputs().values(), model.inputs().values());
  EXPECT_NE(loaded.notes_json().find("round trip"), std::string::npos);
  for (const auto& s : testing::sample_scenes())
    expect_same_forecast(model.predict(s.scene, s.sample, s.set), loaded.predict(s.scene, s.sample, s.set));
  // A different seed really gives other weights, so the comparison above can fail.
  const Regressor other(tiny_regressor(), testing::tiny_model(), 6);
  const auto& s = testing::sample_scenes().front();
  EXPECT_NE(other.predict(s.scene, s.sample, s.set).trajectories[0], model.predict(s.scene, s.sample, s.set).trajectories[0]);
}

TEST(Regressor, BadFilesGiveModelFileErrors) {
  const auto dir = testing::scratch_dir("regressor_bad_files");
  const std::string good = (dir / "good.pt").string();
  Regressor(tiny_regressor(), testing::tiny_model(), 1).save(good);
  const std::string bytes = testing::read_file(good);

  EXPECT_NE(testing::model_file_error_of([&] { Regressor::load((dir / "absent.pt").string()); }).find("not found"), std::string::npos);

  testing::write_file(dir / "short.pt", bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(testing::model_file_error_of([&] { Regressor::load((dir / "short.pt").string()); }).find("truncated"), std::string::npos);

  testing::write_file(dir / "header_only.pt", bytes.substr(0, bytes.find('\n') + 10));
  EXPECT_NE(testing::model_file_error_of([&] { Regressor::load((dir / "header_only.pt").string()); }).find("model file"), std::string::npos);

  // PRIME's evaluator file is another format.
  Evaluator(testing::tiny_model(), 1).save((dir / "prime.pt").string());
  const std::string other = testing::model_file_error_of([&] { Regressor::load((dir / "prime.pt").string()); });
  EXPECT_NE(other.find("is not a PRIME-REGRESSOR"), std::string::npos) << other;

  // A header from another build: a tunable this build does not know.
  std::string renamed = bytes;
  const auto at = renamed.find("regressor.modes");
  ASSERT_NE(at, std::string::npos);
  renamed.replace(at, 15, "regressor.nodes");
  testing::write_file(dir / "renamed.pt", renamed);
  const std::string incompatible = testing::model_file_error_of([&] { Regressor::load((dir / "renamed.pt").string()); });
  EXPECT_NE(incompatible.find("unknown regressor.nodes"), std::string::npos) << incompatible;
  EXPECT_NE(incompatible.find("missing regressor.modes"), std::string::npos) << incompatible;
}

TEST(RegressorTraining, AFewEpochsOverfitAHandfulOfSamplesDeterministically) {
  const ModelSettings inputs = testing::tiny_model();
  const auto examples = regressor_examples(inputs, 6);
  ASSERT_EQ(examples.size(), 6u);
  TrainSettings ts;
  ts.batch = 6;
  ts.micro_batch = 3;
  ts.learning_rate = 1e-2;
  ts.lr_step_epochs = 1000;
  ts.drop_augmentation = false;
  ts.scale_min = ts.scale_max = 1.0;

  Regressor model(tiny_regressor(), inputs, 7);
  RegressorTrainer trainer(model, ts);
  const double before = trainer.validate(examples, 2.0).loss;
  EpochStats last;
  for (std::size_t epoch = 0; epoch < 150; ++epoch) last = trainer.train_epoch(examples, epoch);
  const RegressorTrainer::Validation after = trainer.validate(examples, 2.0);
  double fde = 0.0;
  for (const auto& e : after.errors) fde += e.fde / static_cast<double>(after.errors.size());
  std::printf("WTA loss %.3f -> %.3f after 150 steps (train loss %.3f), minFDE6 on the same samples %.2f m\n", before,
              after.loss, last.loss, fde);
  EXPECT_LT(after.loss, 0.25 * before);
  EXPECT_EQ(after.errors.size(), examples.size());

  // Same seed, same data, augmentation on: the same losses and weights, step for step.
  TrainSettings augmented = ts;
  augmented.drop_augmentation = true;
  augmented.scale_min = 0.75;
  augmented.scale_max = 1.25;
  Regressor a(tiny_regressor(), inputs, 9), b(tiny_regressor(), inputs, 9);
  RegressorTrainer ta(a, augmented), tb(b, augmented);
  for (std::size_t epoch = 0; epoch < 3; ++epoch) {
    const double la = ta.train_epoch(examples, epoch).loss, lb = tb.train_epoch(examples, epoch).loss;
    EXPECT_EQ(la, lb) << epoch;
  }
  const auto& s = testing::sample_scenes().front();
  expect_same_forecast(a.predict(s.scene, s.sample, s.set), b.predict(s.scene, s.sample, s.set));
}

// As PRIME's trainer: a sample's weight is its share of the WTA loss.
TEST(RegressorTraining, ASamplesLossWeightScalesItsShareOfTheLoss) {
  const ModelSettings inputs = testing::tiny_model();
  const auto examples = regressor_examples(inputs, 4);
  ASSERT_EQ(examples.size(), 4u);
  TrainSettings ts;
  ts.batch = 4;  // one optimizer step
  const auto& s = testing::sample_scenes().front();
  const auto epoch_loss = [&](float weight, Forecast* after) {
    std::vector<RegressorExample> weighted = examples;
    for (auto& ex : weighted) ex.weight = weight;
    Regressor model(tiny_regressor(), inputs, 4);
    RegressorTrainer trainer(model, ts);
    const double loss = trainer.train_epoch(weighted, 0).loss;
    if (after) *after = model.predict(s.scene, s.sample, s.set);
    return loss;
  };
  const Forecast untrained = Regressor(tiny_regressor(), inputs, 4).predict(s.scene, s.sample, s.set);
  Forecast after_zero;
  EXPECT_EQ(epoch_loss(0.0f, &after_zero), 0.0);
  expect_same_forecast(after_zero, untrained);
  const double one = epoch_loss(1.0f, nullptr);
  EXPECT_GT(one, 0.0);
  EXPECT_NEAR(epoch_loss(2.0f, nullptr), 2.0 * one, 1e-4 * one);
}

// Largest mean distance to the truth of any mode on any of the examples after overfitting
// them with the given relaxation.
double worst_mode_ade_after_training(double relaxed_wta) {
  const ModelSettings inputs = testing::tiny_model();
  const auto examples = regressor_examples(inputs, 6);
  TrainSettings ts;
  ts.batch = 6;
  ts.learning_rate = 1e-2;
  ts.lr_step_epochs = 1000;
  ts.drop_augmentation = false;
  ts.scale_min = ts.scale_max = 1.0;
  RegressorSettings rs = tiny_regressor();
  rs.relaxed_wta = relaxed_wta;
  Regressor model(rs, inputs, 7);
  RegressorTrainer trainer(model, ts);
  for (std::size_t epoch = 0; epoch < 150; ++epoch) trainer.train_epoch(examples, epoch);
  double worst = 0.0;
  for (const auto& ex : examples) {
    const auto out = model.forward({&ex.features})[0];
    for (double ade : mode_ade(out.modes, rs.modes, ex.truth, ex.truth_valid)) worst = std::max(worst, ade);
  }
  return worst;
}

TEST(RegressorTraining, RelaxedWinnerTakesAllLeavesNoModeUntrained) {
  // Pure WTA trains only the winners: a mode that never wins keeps whatever the shared
  // layers make of it. With 5 % of the loss spread over the losers every mode is pulled
  // towards the data.
  const double pure = worst_mode_ade_after_training(0.0);
  const double relaxed = worst_mode_ade_after_training(0.05);
  std::printf("worst mode ADE on the training samples: pure WTA %.2f m, relaxed %.2f m\n", pure, relaxed);
  // Measured: 19.8 m and 8.1 m (the losers share 1 % of the loss each, so they converge
  // slowly). The first check says a dead mode really occurs here, so the second can fail.
  EXPECT_GT(pure, 10.0);
  EXPECT_LT(relaxed, 0.5 * pure);
}

TEST(RegressorTraining, CheckpointRestoresWeightsAndRejectsOtherArchitectures) {
  const auto dir = testing::scratch_dir("regressor_checkpoint");
  const std::string path = (dir / "r.ckpt").string();
  const ModelSettings inputs = testing::tiny_model();
  Regressor model(tiny_regressor(), inputs, 4);
  RegressorTrainer trainer(model, TrainSettings{});
  trainer.train_epoch(regressor_examples(inputs, 4), 0);
  trainer.save_checkpoint(path, 1, R"({"epochs": [1]})");

  Regressor fresh(tiny_regressor(), inputs, 99);
  RegressorTrainer resumed(fresh, TrainSettings{});
  const auto r = resumed.load_checkpoint(path);
  EXPECT_EQ(r.epochs_done, 1u);
  EXPECT_NE(r.log_json.find("epochs"), std::string::npos);
  const auto& s = testing::sample_scenes().front();
  expect_same_forecast(model.predict(s.scene, s.sample, s.set), fresh.predict(s.scene, s.sample, s.set));

  RegressorSettings wider = tiny_regressor();
  wider.mlp_hidden = 128;
  Regressor different(wider, inputs, 1);
  RegressorTrainer t(different, TrainSettings{});
  const std::string why = testing::model_file_error_of([&] { t.load_checkpoint(path); });
  EXPECT_NE(why.find("regressor.mlp_hidden"), std::string::npos) << why;
}

}  // namespace
}  // namespace prime
