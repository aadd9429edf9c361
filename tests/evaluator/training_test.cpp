#include "evaluator/trainer.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <cmath>
#include <set>

namespace prime {
namespace {

// The network's own learning signal on the sample scenes. It once stalled at the uniform
// level (train loss ln 48, held-out loss rising) when the generator copied each target's
// current lateral offset onto every path, also where that offset lies beyond the sampled
// span (another lane): this test caught it.
TEST(EvaluatorTraining, AFewHundredStepsReduceTheValidationLoss) {
  const ModelSettings model_settings = testing::tiny_model();
  const auto examples = testing::examples_for(model_settings, true);
  // Split by scene: the last quarter of the scenes (by id) validates.
  std::set<std::string> scenes;
  for (const auto& ex : examples) scenes.insert(ex.scene_id);
  const std::vector<std::string> ids(scenes.begin(), scenes.end());
  const std::set<std::string> val_scenes(ids.begin() + static_cast<long>(ids.size() * 3 / 4), ids.end());
  std::vector<TrainingExample> train, val;
  for (const auto& ex : examples) (val_scenes.count(ex.scene_id) ? val : train).push_back(ex);
  ASSERT_GE(train.size(), 10u);
  ASSERT_GE(val.size(), 3u);

  Evaluator model(model_settings, 5);
  TrainSettings ts;
  ts.batch = 4;
  ts.micro_batch = 4;
  ts.max_candidates = 48;
  ts.keep_nearest = 8;
  ts.learning_rate = 1e-2;
  ts.lr_step_epochs = 1000;
  Trainer trainer(model, ts);
  const PredictSettings ps;
  const ValidationResult before = trainer.validate(val, ps, 2.0);
  std::size_t steps = 0;
  EpochStats last;
  for (std::size_t epoch = 0; steps < 250; ++epoch) {
    last = trainer.train_epoch(train, epoch);
    steps += (train.size() + ts.batch - 1) / ts.batch;
  }
  const ValidationResult after = trainer.validate(val, ps, 2.0);
  std::printf("%zu training, %zu validation samples; validation loss %.3f -> %.3f after %zu steps (train loss %.3f, %.0f samples/s)\n", train.size(), val.size(), before.loss, after.loss,
              steps, last.loss, last.samples_per_s);
  // Deterministic (fixed seeds); the margin is a fraction of what this tiny net gains here
  // (6.12 -> 5.99), so a broken loss, label or gradient path fails it.
  EXPECT_LT(after.loss, before.loss - 0.05);
  EXPECT_EQ(after.errors.size(), val.size());
}

TEST(EvaluatorTraining, SameSeedSameWeights) {
  const ModelSettings model_settings = testing::tiny_model();
  auto examples = testing::examples_for(model_settings);
  examples.resize(std::min<std::size_t>(examples.size(), 8));
  TrainSettings ts;
  ts.batch = 4;
  ts.max_candidates = 32;
  Evaluator a(model_settings, 2), b(model_settings, 2);
  Trainer ta(a, ts), tb(b, ts);
  ta.train_epoch(examples, 0);
  tb.train_epoch(examples, 0);
  const SampleFeatures& f = examples.front().features;
  EXPECT_EQ(a.score(f), b.score(f));
}

// A sample's weight is its share of the loss: weight 0 teaches nothing (Adam moves no
// weight on a zero gradient), weight 2 doubles the loss of one batch before any step.
TEST(EvaluatorTraining, ASamplesLossWeightScalesItsShareOfTheLoss) {
  const ModelSettings model_settings = testing::tiny_model();
  auto examples = testing::examples_for(model_settings);
  examples.resize(std::min<std::size_t>(examples.size(), 6));
  ASSERT_GE(examples.size(), 2u);
  TrainSettings ts;
  ts.batch = examples.size();  // one optimizer step, after every loss is taken
  ts.max_candidates = 32;
  const SampleFeatures& f = examples.front().features;
  const auto epoch_loss = [&](float weight, std::vector<float>* scores_after) {
    std::vector<TrainingExample> weighted = examples;
    for (auto& ex : weighted) ex.weight = weight;
    Evaluator model(model_settings, 3);
    Trainer trainer(model, ts);
    const double loss = trainer.train_epoch(weighted, 0).loss;
    if (scores_after) *scores_after = model.score(f);
    return loss;
  };
  std::vector<float> untrained = Evaluator(model_settings, 3).score(f), after_zero, after_one;
  EXPECT_EQ(epoch_loss(0.0f, &after_zero), 0.0);
  EXPECT_EQ(after_zero, untrained);
  const double one = epoch_loss(1.0f, &after_one);
  EXPECT_NE(after_one, untrained);
  EXPECT_NEAR(epoch_loss(2.0f, nullptr), 2.0 * one, 1e-4 * one);
}

// Dist sums a sample's future steps, so the label temperature of a 3 s sample in a run whose
// train.tau was chosen for 6 s is half of it: av2's tau 20 is av1's default 10.
TEST(EvaluatorTraining, TheLabelTemperatureScalesWithTheSamplesFutureSteps) {
  EXPECT_DOUBLE_EQ(label_temperature(20.0, 30, 60), 10.0);
  EXPECT_DOUBLE_EQ(label_temperature(20.0, 60, 60), 20.0);
  EXPECT_DOUBLE_EQ(label_temperature(10.0, 60, 30), 20.0);
  EXPECT_DOUBLE_EQ(label_temperature(10.0, 30, 0), 10.0);  // no reference: tau as it is

  // And the trainer uses it: a 3 s sample validated with tau 20 meant for 60 steps has
  // exactly the loss it has with tau 10 and no reference, and another one with tau 20 alone.
  const ModelSettings model_settings = testing::tiny_model();
  auto examples = testing::examples_for(model_settings);
  examples.resize(std::min<std::size_t>(examples.size(), 4));
  ASSERT_FALSE(examples.empty());
  ASSERT_EQ(examples.front().features.future_steps, 30u);
  Evaluator model(model_settings, 4);
  TrainSettings scaled, plain, unscaled;
  scaled.tau = 20.0;
  plain.tau = 10.0;
  unscaled.tau = 20.0;
  Trainer t_scaled(model, scaled), t_plain(model, plain), t_unscaled(model, unscaled);
  t_scaled.set_tau_reference_steps(60);
  const PredictSettings ps;
  const double loss_scaled = t_scaled.validate(examples, ps, 2.0).loss;
  EXPECT_DOUBLE_EQ(loss_scaled, t_plain.validate(examples, ps, 2.0).loss);
  EXPECT_NE(loss_scaled, t_unscaled.validate(examples, ps, 2.0).loss);
}

// A run mixing horizons (`prime train --setting av2 --mix-settings av1`): one tensor holds
// one sequence length, so every micro-batch must hold samples of one time grid even when a
// shuffled batch holds both. Here 1 s + 3 s beside 2 s + 3 s samples of the same scenes.
TEST(EvaluatorTraining, AnEpochOverTwoTimeGridsTrainsAndValidatesEverySample) {
  const ModelSettings model_settings = testing::tiny_model();
  ParamSet params = default_params();
  params.set("sample.history_s", 1.0);
  std::vector<TrainingExample> mixed = testing::examples_for(model_settings);
  const std::size_t first_grid = mixed.size();
  for (const auto& s : testing::load_sample_scenes(params))
    if (auto ex = make_training_example(s.scene, s.sample, s.set, model_settings)) mixed.push_back(std::move(*ex));
  ASSERT_GT(first_grid, 4u);
  ASSERT_GT(mixed.size(), first_grid + 4);
  ASSERT_NE(mixed.front().features.history_steps, mixed.back().features.history_steps);

  Evaluator model(model_settings, 6);
  TrainSettings ts;
  ts.batch = 8;
  ts.micro_batch = 8;  // a shuffled batch of 8 holds both grids
  ts.max_candidates = 16;
  Trainer trainer(model, ts);
  const EpochStats stats = trainer.train_epoch(mixed, 0);
  EXPECT_EQ(stats.samples, mixed.size());
  EXPECT_TRUE(std::isfinite(stats.loss));
  const ValidationResult v = trainer.validate(mixed, PredictSettings{}, 2.0);
  EXPECT_EQ(v.errors.size(), mixed.size());
  EXPECT_TRUE(std::isfinite(v.loss));
}

}  // namespace
}  // namespace prime
