#include "pipeline/run_settings.h"

#include "pipeline/input_error.h"

namespace prime::pipeline {

RunSettings RunSettings::from(const ParamSet& params) {
  return {SampleSettings::from(params), GeneratorSettings::from(params), PredictSettings::from(params),
          MetricSettings::from(params)};
}

const std::vector<std::string>& setting_names() {
  static const std::vector<std::string> names = {"av1", "av2", "interaction"};
  return names;
}

void apply_setting(ParamSet& params, const std::string& name) {
  SampleSettings preset;
  try {
    preset = SampleSettings::preset(name);
  } catch (const std::exception& e) {
    std::string known;
    for (const auto& n : setting_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("setting", "unknown setting '" + name + "' (known: " + known + ")");
  }
  params.set("sample.history_s", preset.history_s);
  params.set("sample.future_s", preset.future_s);
}

}  // namespace prime::pipeline
