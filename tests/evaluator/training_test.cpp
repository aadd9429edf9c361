#include "evaluator/trainer.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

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

}  // namespace
}  // namespace prime
