#include "evaluator/evaluator.h"
#include "evaluator/trainer.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <filesystem>

namespace prime {
namespace {

// The model saved as a file written before `tunable` existed: its header without it.
std::string save_without_tunable(const Evaluator& model, const std::filesystem::path& dir, const std::string& tunable) {
  model.save((dir / "new.pt").string());
  std::string bytes = testing::read_file(dir / "new.pt");
  const auto at = bytes.find("\"" + tunable + "\":");
  if (at == std::string::npos) {
    ADD_FAILURE() << tunable << " is not in the header";
    return {};
  }
  bytes.erase(at, bytes.find(',', at) + 1 - at);
  testing::write_file(dir / "old.pt", bytes);
  return (dir / "old.pt").string();
}

TEST(EvaluatorModelFile, SaveLoadReproducesScoresExactly) {
  const auto dir = testing::scratch_dir("evaluator_model_file");
  const Evaluator model(testing::tiny_model(), 21);
  model.save((dir / "m.pt").string(), R"({"note": "test"})");
  const Evaluator loaded = Evaluator::load((dir / "m.pt").string());
  EXPECT_EQ(loaded.parameter_count(), model.parameter_count());
  EXPECT_TRUE(architecture_differences(loaded.settings(), model.settings()).empty());
  EXPECT_NE(loaded.notes_json().find("test"), std::string::npos);
  for (const auto& s : testing::sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, model.settings());
    EXPECT_EQ(model.score(f), loaded.score(f)) << s.scene.id;
  }
}

// Files written before model.step_norm existed were trained with the per-step GroupNorm:
// read without the tunable, they load with it on (whatever the default) and score exactly
// as before.
TEST(EvaluatorModelFile, AFileWithoutStepNormLoadsWithItOn) {
  const auto dir = testing::scratch_dir("evaluator_model_file_step_norm");
  ModelSettings legacy = testing::tiny_model();
  legacy.step_norm = true;
  const Evaluator model(legacy, 21);
  const Evaluator old = Evaluator::load(save_without_tunable(model, dir, "model.step_norm"));
  EXPECT_TRUE(old.settings().step_norm);
  EXPECT_EQ(old.parameter_count(), model.parameter_count());
  const auto& s = testing::sample_scenes().front();
  const SampleFeatures f = build_features(s.scene, s.sample, s.set, legacy);
  EXPECT_EQ(old.score(f), model.score(f));
  // Without the per-step norm the network has fewer parameters (no norm affine terms).
  ModelSettings without = legacy;
  without.step_norm = false;
  EXPECT_LT(Evaluator(without, 21).parameter_count(), model.parameter_count());
}

// A model trained without the candidate summary is the start of one with it: the summary's
// projection starts at zero, so the extended model scores exactly as the file does until
// training moves it. Files written before the tunable existed load with it off.
TEST(EvaluatorModelFile, AModelWithoutTheSummaryExtendsToOneWithItScoringTheSame) {
  const auto dir = testing::scratch_dir("evaluator_model_file_summary");
  ModelSettings without = testing::tiny_model();
  without.candidate_summary = false;
  const Evaluator model(without, 21);
  ASSERT_FALSE(save_without_tunable(model, dir, "model.candidate_summary").empty());
  EXPECT_FALSE(Evaluator::load((dir / "old.pt").string()).settings().candidate_summary);

  ModelSettings with = without;
  with.candidate_summary = true;
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "old.pt").string(), with); }).find("model.candidate_summary"),
            std::string::npos);
  const Evaluator extended = Evaluator::load_extended((dir / "old.pt").string(), with);
  EXPECT_TRUE(extended.settings().candidate_summary);
  EXPECT_EQ(extended.parameter_count(), model.parameter_count() + (kSummaryChannels + 1) * with.mlp_hidden);
  for (const auto& s : testing::sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, with);
    const std::vector<float> a = model.score(f), b = extended.score(f);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-6f + 1e-5f * a[i]) << s.scene.id;
  }
  // Nothing else is extended: another size, or taking the summary away, is refused.
  ModelSettings wider = with;
  wider.hidden += 4;
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load_extended((dir / "old.pt").string(), wider); }).find("model.hidden"),
            std::string::npos);
  extended.save((dir / "with.pt").string());
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load_extended((dir / "with.pt").string(), without); })
                .find("model.candidate_summary"),
            std::string::npos);
}

TEST(EvaluatorModelFile, BadFilesGiveClearErrors) {
  const auto dir = testing::scratch_dir("evaluator_bad_model");
  const std::string good = (dir / "good.pt").string();
  Evaluator(testing::tiny_model(), 1).save(good);
  const std::string bytes = testing::read_file(good);

  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "absent.pt").string()); }).find("not found"), std::string::npos);

  testing::write_file(dir / "short.pt", bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "short.pt").string()); }).find("truncated"), std::string::npos);

  testing::write_file(dir / "header_only.pt", bytes.substr(0, bytes.find('\n') + 10));
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "header_only.pt").string()); }).find("model file"), std::string::npos);

  std::string flipped = bytes;
  flipped[flipped.size() - 50] ^= 0x55;
  testing::write_file(dir / "flipped.pt", flipped);
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "flipped.pt").string()); }).find("damaged"), std::string::npos);

  testing::write_file(dir / "other.pt", "PK\x03\x04 some zip archive");
  EXPECT_NE(testing::model_file_error_of([&] { Evaluator::load((dir / "other.pt").string()); }).find("is not a"), std::string::npos);

  ModelSettings other = testing::tiny_model();
  other.hidden = 24;
  other.use_f2f = false;
  const std::string mismatch = testing::model_file_error_of([&] { Evaluator::load(good, other); });
  EXPECT_NE(mismatch.find("model.hidden: file 16, expected 24"), std::string::npos) << mismatch;
  EXPECT_NE(mismatch.find("model.use_f2f"), std::string::npos) << mismatch;
  EXPECT_EQ(mismatch.find("model.mlp_hidden"), std::string::npos) << mismatch;

  // A header from another build: a tunable this build does not know.
  std::string renamed = bytes;
  const auto at = renamed.find("model.hidden");
  renamed.replace(at, 12, "model.hidder");
  testing::write_file(dir / "renamed.pt", renamed);
  const std::string incompatible = testing::model_file_error_of([&] { Evaluator::load((dir / "renamed.pt").string()); });
  EXPECT_NE(incompatible.find("unknown model.hidder"), std::string::npos) << incompatible;
  EXPECT_NE(incompatible.find("missing model.hidden"), std::string::npos) << incompatible;
}

TEST(EvaluatorModelFile, CheckpointRestoresWeightsAndRejectsOtherArchitectures) {
  const auto dir = testing::scratch_dir("evaluator_checkpoint");
  Evaluator model(testing::tiny_model(), 4);
  Trainer trainer(model, TrainSettings{});
  trainer.save_checkpoint((dir / "c.ckpt").string(), 3, R"({"epochs": []})");
  Evaluator fresh(testing::tiny_model(), 99);
  Trainer resumed(fresh, TrainSettings{});
  const auto r = resumed.load_checkpoint((dir / "c.ckpt").string());
  EXPECT_EQ(r.epochs_done, 3u);
  const auto& s = testing::sample_scenes().front();
  const SampleFeatures f = build_features(s.scene, s.sample, s.set, model.settings());
  EXPECT_EQ(model.score(f), fresh.score(f));

  ModelSettings other = testing::tiny_model();
  other.mlp_hidden = 64;
  Evaluator different(other, 1);
  Trainer t(different, TrainSettings{});
  const std::string why = testing::model_file_error_of([&] { t.load_checkpoint((dir / "c.ckpt").string()); });
  EXPECT_NE(why.find("model.mlp_hidden"), std::string::npos) << why;
}

}  // namespace
}  // namespace prime
