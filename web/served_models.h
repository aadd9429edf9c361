#pragma once
// Which benchmark settings the models a server loaded were trained for (issue: models that
// know their horizon): GET /api/models, so a user sees before scoring that an av1 model will
// not serve av2 samples. Torch-free: it reads the setting an Evaluator recorded.
#include "params/param_spec.h"

#include <nlohmann/json.hpp>

#include <string>

namespace prime {
class Evaluator;
}

namespace prime::web {

// {"requested": SETTING, "models": [{"method", "path", "loaded", "setting", "covers",
// "message"?}], "settings": [{"name", "history_s", "future_s", "step_s", "describe",
// "covered_by": [path...]}]} where SETTING is {name, history_s, future_s, step_s,
// describe}: the setting `params` ask for, each loaded model's, and every --setting preset
// with the models trained for it. model may be null (message says why).
nlohmann::json served_models_json(const Evaluator* model, const std::string& model_path, const std::string& model_message,
                                  const ParamSet& params);

}  // namespace prime::web
