// A model records the benchmark setting it was trained for, and a model of another
// setting is refused with a message naming both settings and the flag to change.
#include "baselines/regressor.h"
#include "evaluator/evaluator.h"
#include "evaluator/model_setting.h"
#include "evaluator_fixture.h"
#include "pipeline/param_catalog.h"
#include "support/test_support.h"

#include <functional>

namespace prime {
namespace {

ModelSetting av(double history_s, double future_s) {
  ModelSetting s;
  s.history_s = history_s;
  s.future_s = future_s;
  return s;
}

std::string refusal_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelSettingError& e) {
    return e.what();
  }
  return "(no ModelSettingError)";
}

TEST(ModelSetting, TheRequestedSettingIsTheSampleWindowOnTheBenchmarkGrid) {
  ParamSet params = default_params();
  params.set("sample.history_s", 5.0);
  params.set("sample.future_s", 6.0);
  const ModelSetting s = ModelSetting::requested(params);
  EXPECT_EQ(s.history_s, 5.0);
  EXPECT_EQ(s.future_s, 6.0);
  EXPECT_EQ(s.step_s, 0.1);
  // The generator's own step is not the setting: every method is scored on the 10 Hz grid.
  params.set("sampling.dt", 0.2);
  EXPECT_TRUE(same_setting(ModelSetting::requested(params), s));
  EXPECT_EQ(s.preset_name(), "av2");
  EXPECT_EQ(ModelSetting::requested(default_params()).preset_name(), "av1");
  EXPECT_EQ(av(3.0, 4.0).preset_name(), "");
  const ModelSetting back = ModelSetting::from_json(s.to_json());
  EXPECT_TRUE(same_setting(back, s)) << s.to_json();
  EXPECT_THROW(ModelSetting::from_json(R"({"history_s": 5, "future_s": 6})"), std::invalid_argument);
}

TEST(ModelSetting, AMismatchedModelIsRefusedNamingBothSettingsAndTheFlag) {
  const std::string why =
      refusal_of([] { check_model_setting(av(2.0, 3.0), av(5.0, 6.0), "samples/model/prime.pt", "PRIME model", "--model"); });
  EXPECT_NE(why.find("samples/model/prime.pt"), std::string::npos) << why;
  EXPECT_NE(why.find("av1 (2 s observed + 3 s future, 0.1 s steps)"), std::string::npos) << why;
  EXPECT_NE(why.find("av2 (5 s observed + 6 s future, 0.1 s steps)"), std::string::npos) << why;
  EXPECT_NE(why.find("--setting av1"), std::string::npos) << why;
  EXPECT_NE(why.find("--model"), std::string::npos) << why;

  ModelSetting coarse = av(2.0, 3.0);
  coarse.step_s = 0.2;
  const std::string step = refusal_of([&] { check_model_setting(coarse, av(2.0, 3.0), "m.pt", "regressor model", "--regressor"); });
  EXPECT_EQ(step.find("sampling.dt"), std::string::npos) << step;  // no flag changes the grid
  EXPECT_NE(step.find("--regressor"), std::string::npos) << step;
  EXPECT_EQ(step.find("--setting"), std::string::npos) << step;

  // A setting without a preset name is named by its values, and so is the flag.
  const std::string custom = refusal_of([] { check_model_setting(av(3.0, 4.0), av(2.0, 3.0), "m.pt", "PRIME model", "--model"); });
  EXPECT_NE(custom.find("--param sample.history_s=3 --param sample.future_s=4"), std::string::npos) << custom;

  EXPECT_EQ(check_model_setting(av(5.0, 6.0), av(5.0, 6.0), "m.pt", "PRIME model", "--model"), "");
}

TEST(ModelSetting, AFileWithoutTheRecordIsTakenAsArgoverse1WithANote) {
  const std::string note = check_model_setting(ModelSetting::unrecorded(), av(2.0, 3.0), "old.pt", "PRIME model", "--model");
  EXPECT_NE(note.find("old.pt records no setting"), std::string::npos) << note;
  EXPECT_NE(note.find("av1"), std::string::npos) << note;
  const std::string why =
      refusal_of([] { check_model_setting(ModelSetting::unrecorded(), av(5.0, 6.0), "old.pt", "PRIME model", "--model"); });
  EXPECT_NE(why.find("records no setting"), std::string::npos) << why;
}

TEST(ModelSetting, ModelFilesKeepTheSettingTheyWereTrainedFor) {
  const auto dir = testing::scratch_dir("model_setting_files");
  Evaluator model(testing::tiny_model(), 3);
  model.set_trained_setting(av(5.0, 6.0));
  model.save((dir / "av2.pt").string());
  const Evaluator loaded = Evaluator::load((dir / "av2.pt").string());
  EXPECT_TRUE(loaded.trained_setting().recorded);
  EXPECT_TRUE(same_setting(loaded.trained_setting(), av(5.0, 6.0)));
  EXPECT_THROW(check_model_setting(loaded.trained_setting(), av(2.0, 3.0), "av2.pt", "PRIME model", "--model"),
               ModelSettingError);

  // An old file: the same container without "setting" in its header (the payload's
  // checksum does not cover the header).
  std::string bytes = testing::read_file(dir / "av2.pt");
  const auto at = bytes.find(",\"setting\":{");
  ASSERT_NE(at, std::string::npos);
  bytes.erase(at, bytes.find('}', at) + 1 - at);
  testing::write_file(dir / "old.pt", bytes);
  const Evaluator old = Evaluator::load((dir / "old.pt").string());
  EXPECT_FALSE(old.trained_setting().recorded);
  EXPECT_EQ(old.trained_setting().preset_name(), "av1");

  // A damaged record is a model file error, not a silent default.
  std::string damaged = testing::read_file(dir / "av2.pt");
  damaged.replace(damaged.find("\"step_s\":"), 9, "\"step_x\":");
  testing::write_file(dir / "damaged.pt", damaged);
  EXPECT_THROW(Evaluator::load((dir / "damaged.pt").string()), ModelFileError);
}

TEST(ModelSetting, RegressorFilesKeepTheirSettingToo) {
  const auto dir = testing::scratch_dir("model_setting_regressor");
  RegressorSettings rs;
  rs.hidden = 16;
  rs.conv_channels = 8;
  rs.mlp_hidden = 64;
  Regressor model(rs, testing::tiny_model(), 1);
  model.set_trained_setting(av(5.0, 6.0));
  model.save((dir / "r.pt").string());
  const Regressor loaded = Regressor::load((dir / "r.pt").string());
  EXPECT_TRUE(same_setting(loaded.trained_setting(), av(5.0, 6.0)));
  const std::string why = refusal_of([&] {
    check_model_setting(loaded.trained_setting(), av(2.0, 3.0), "r.pt", "regressor model", "--regressor");
  });
  EXPECT_NE(why.find("--setting av2"), std::string::npos) << why;
}

}  // namespace
}  // namespace prime
