#include "web/served_models.h"

#include "evaluator/evaluator.h"
#include "pipeline/run_settings.h"

namespace prime::web {

namespace {

using nlohmann::json;

json setting_json(const ModelSetting& s) {
  const std::string name = s.preset_name();
  return {{"name", name.empty() ? json(nullptr) : json(name)}, {"history_s", s.history_s}, {"future_s", s.future_s},
          {"step_s", s.step_s}, {"describe", s.describe()}};
}

}  // namespace

json served_models_json(const Evaluator* model, const std::string& model_path, const std::string& model_message,
                        const ParamSet& params) {
  json models = json::array();
  json prime{{"method", "prime"}, {"path", model_path}, {"loaded", model != nullptr}};
  if (model) {
    const ModelSetting& trained = model->trained_setting();
    prime["setting"] = setting_json(trained);
    prime["covers"] = trained.preset_name().empty() ? json(nullptr) : json(trained.preset_name());
    prime["recorded"] = trained.recorded;
  } else {
    prime["setting"] = nullptr;
    prime["covers"] = nullptr;
    prime["message"] = model_message.empty() ? "no model loaded: candidates only" : model_message;
  }
  models.push_back(std::move(prime));
  json settings = json::array();
  for (const std::string& name : pipeline::setting_names()) {
    ParamSet preset = params;
    pipeline::apply_setting(preset, name);
    const ModelSetting wanted = ModelSetting::requested(preset);
    json entry = setting_json(wanted);
    entry["name"] = name;
    entry["covered_by"] = json::array();
    if (model && same_setting(model->trained_setting(), wanted)) entry["covered_by"].push_back(model_path);
    settings.push_back(std::move(entry));
  }
  return {{"requested", setting_json(ModelSetting::requested(params))}, {"models", models}, {"settings", settings}};
}

}  // namespace prime::web
