#include "evaluator/model_setting.h"

#include "scene/resample.h"
#include "scene/samples.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace prime {

namespace {

// Setting names `--setting` may know; presets this build does not define are skipped.
const std::vector<std::string>& setting_names() {
  static const std::vector<std::string> names{"av1", "av2", "interaction"};
  return names;
}

bool close(double a, double b) { return std::abs(a - b) < 1e-6; }

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A tiny reader for the flat object to_json writes: the engine carries no JSON library.
double field(const std::string& text, const std::string& name) {
  const std::string key = "\"" + name + "\"";
  const auto at = text.find(key);
  if (at == std::string::npos) throw std::invalid_argument("model setting has no " + name);
  const auto colon = text.find(':', at + key.size());
  if (colon == std::string::npos) throw std::invalid_argument("model setting has no value for " + name);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text.substr(colon + 1), &used);
  } catch (const std::exception&) {
    throw std::invalid_argument("model setting field " + name + " is not a number");
  }
  if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument("model setting field " + name + " is not a positive number");
  return v;
}

}  // namespace

ModelSetting ModelSetting::requested(const ParamSet& params) {
  ModelSetting s;
  s.history_s = params.get("sample.history_s");
  s.future_s = params.get("sample.future_s");
  // The benchmark grid the samples and metrics live on, not the generator's internal
  // sampling.dt: the pipeline scores every method on that grid whatever sampling.dt is.
  s.step_s = kBenchmarkStep;
  return s;
}

ModelSetting ModelSetting::unrecorded() {
  ModelSetting s;
  s.recorded = false;
  return s;
}

std::string ModelSetting::preset_name() const {
  if (!close(step_s, 0.1)) return "";
  for (const auto& name : setting_names()) {
    try {
      const SampleSettings preset = SampleSettings::preset(name);
      if (close(preset.history_s, history_s) && close(preset.future_s, future_s)) return name;
    } catch (const ParamError&) {
      // Not a preset of this build.
    }
  }
  return "";
}

std::string ModelSetting::describe() const {
  const std::string values =
      number(history_s) + " s observed + " + number(future_s) + " s future, " + number(step_s) + " s steps";
  const std::string name = preset_name();
  return name.empty() ? values : name + " (" + values + ")";
}

std::string ModelSetting::to_json() const {
  std::string out = "{\"history_s\": " + number(history_s) + ", \"future_s\": " + number(future_s) +
                    ", \"step_s\": " + number(step_s);
  const std::string name = preset_name();
  if (!name.empty()) out += ", \"name\": \"" + name + "\"";
  return out + "}";
}

ModelSetting ModelSetting::from_json(const std::string& text) {
  ModelSetting s;
  s.history_s = field(text, "history_s");
  s.future_s = field(text, "future_s");
  s.step_s = field(text, "step_s");
  return s;
}

bool same_setting(const ModelSetting& a, const ModelSetting& b) {
  return close(a.history_s, b.history_s) && close(a.future_s, b.future_s) && close(a.step_s, b.step_s);
}

std::string check_model_setting(const ModelSetting& trained, const ModelSetting& requested, const std::string& path,
                                const std::string& what, const std::string& model_flag) {
  const std::string note =
      trained.recorded ? ""
                       : what + " " + path + " records no setting (written before model files did): taken as " +
                             trained.describe();
  if (same_setting(trained, requested)) return note;
  std::string how;
  const std::string name = trained.preset_name();
  if (!close(trained.history_s, requested.history_s) || !close(trained.future_s, requested.future_s))
    how = name.empty() ? "--param sample.history_s=" + number(trained.history_s) +
                             " --param sample.future_s=" + number(trained.future_s)
                       : "--setting " + name;
  // The benchmark grid's step is no flag of a run: a model trained on another grid can only
  // be replaced.
  const std::string use_it = how.empty() || !close(trained.step_s, requested.step_s) ? "" : "pass " + how + " to use it, or ";
  throw ModelSettingError(what + " " + path + " was trained for " + trained.describe() + ", but this run asks for " +
                          requested.describe() + ": " + use_it + model_flag + " with a model trained for " +
                          (requested.preset_name().empty() ? std::string("this setting") : requested.preset_name()) +
                          (note.empty() ? "" : " (" + note + ")"));
}

}  // namespace prime
