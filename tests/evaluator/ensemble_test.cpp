// Evaluator::ensemble: several models scored as one, by the normalised geometric mean of
// their probabilities; members that cannot be averaged are refused by name.
#include "evaluator/evaluator.h"
#include "evaluator/trainer.h"
#include "evaluator_fixture.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace prime {
namespace {

std::vector<Evaluator> two(std::uint64_t a, std::uint64_t b, const ModelSettings& settings = testing::tiny_model()) {
  std::vector<Evaluator> out;
  out.emplace_back(settings, a);
  out.emplace_back(settings, b);
  return out;
}

TEST(EvaluatorEnsemble, ItsScoresAreTheNormalisedGeometricMeanOfItsMembers) {
  const Evaluator a(testing::tiny_model(), 21), b(testing::tiny_model(), 22);
  const Evaluator both = Evaluator::ensemble(two(21, 22), {"a", "b"});
  EXPECT_EQ(both.members(), 2u);
  EXPECT_EQ(both.parameter_count(), a.parameter_count() + b.parameter_count());
  std::size_t checked = 0;
  for (const auto& s : testing::sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, a.settings());
    const std::vector<float> pa = a.score(f), pb = b.score(f), pe = both.score(f);
    ASSERT_EQ(pe.size(), pa.size());
    double norm = 0.0;
    for (std::size_t n = 0; n < pa.size(); ++n) norm += std::sqrt(double(pa[n]) * pb[n]);
    double sum = 0.0, largest_gap = 0.0;
    for (std::size_t n = 0; n < pa.size(); ++n) {
      const double expected = std::sqrt(double(pa[n]) * pb[n]) / norm;
      EXPECT_NEAR(pe[n], expected, 1e-5 * expected + 1e-9) << s.scene.id << " candidate " << n;
      largest_gap = std::max(largest_gap, std::abs(double(pa[n]) - pb[n]));
      sum += pe[n];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_GT(largest_gap, 0.0) << "two seeds scored alike: the check above would not tell a mean from a member";
    ++checked;
  }
  EXPECT_GT(checked, 5u);
}

TEST(EvaluatorEnsemble, OneModelTwiceScoresAsThatModel) {
  const Evaluator a(testing::tiny_model(), 21);
  const Evaluator twice = Evaluator::ensemble(two(21, 21), {"a", "a again"});
  for (const auto& s : testing::sample_scenes()) {
    const SampleFeatures f = build_features(s.scene, s.sample, s.set, a.settings());
    const std::vector<float> p = a.score(f), q = twice.score(f);
    ASSERT_EQ(p.size(), q.size());
    for (std::size_t n = 0; n < p.size(); ++n) EXPECT_NEAR(q[n], p[n], 1e-6 * p[n] + 1e-9) << s.scene.id;
  }
}

TEST(EvaluatorEnsemble, MembersOfAnotherArchitectureOrSettingAreRefusedByName) {
  ModelSettings wider = testing::tiny_model();
  wider.hidden = 32;
  std::vector<Evaluator> mixed;
  mixed.emplace_back(testing::tiny_model(), 1);
  mixed.emplace_back(wider, 2);
  const std::string arch = testing::model_file_error_of([&] { Evaluator::ensemble(std::move(mixed), {"small.pt", "wide.pt"}); });
  EXPECT_NE(arch.find("wide.pt has another architecture than small.pt"), std::string::npos) << arch;
  EXPECT_NE(arch.find("model.hidden: file 32, expected 16"), std::string::npos) << arch;

  std::vector<Evaluator> horizons = two(1, 2);
  ModelSetting av2;
  av2.history_s = 5.0;
  av2.future_s = 6.0;
  horizons[1].set_trained_setting(av2);
  const std::string setting = testing::model_file_error_of([&] { Evaluator::ensemble(std::move(horizons), {"av1.pt", "av2.pt"}); });
  EXPECT_NE(setting.find("av2.pt was trained for"), std::string::npos) << setting;
  EXPECT_NE(setting.find("every member must share one setting"), std::string::npos) << setting;

  EXPECT_NE(testing::model_file_error_of([] { Evaluator::ensemble({}, {}); }).find("at least one model"), std::string::npos);
}

TEST(EvaluatorEnsemble, AnEnsembleIsNeitherTrainedNorSaved) {
  Evaluator both = Evaluator::ensemble(two(1, 2), {"a", "b"});
  const std::string trained = testing::model_file_error_of([&] { Trainer trainer(both, TrainSettings{}); });
  EXPECT_NE(trained.find("cannot be trained"), std::string::npos) << trained;
  const auto dir = testing::scratch_dir("evaluator_ensemble");
  const std::string saved = testing::model_file_error_of([&] { both.save((dir / "e.pt").string()); });
  EXPECT_NE(saved.find("cannot save an ensemble of 2 models"), std::string::npos) << saved;
  EXPECT_FALSE(std::filesystem::exists(dir / "e.pt"));
}

}  // namespace
}  // namespace prime
