#pragma once
// The benchmark setting a learned model was trained for (observed history, prediction
// horizon, time step), recorded in its model file, and the one check that every command
// loading a model runs against the setting it was asked for: a network trained on 3 s
// futures scores 6 s candidate sets out of its domain, silently and badly. Plain values,
// no torch, no files.
#include "params/param_spec.h"

#include <stdexcept>
#include <string>

namespace prime {

struct ModelSetting {
  double history_s = 2.0;  // sample.history_s of the training samples
  double future_s = 3.0;   // sample.future_s
  double step_s = 0.1;     // the benchmark grid's step (kBenchmarkStep) the samples are scored on
  // False for a model file written before files recorded their setting; such files were
  // all trained at Argoverse 1's setting, which the other fields then hold.
  bool recorded = true;

  // What a command asks for: sample.history_s and sample.future_s of params, on the benchmark grid.
  static ModelSetting requested(const ParamSet& params);
  // The setting of an old model file without a record (Argoverse 1, 2 s + 3 s at 0.1 s).
  static ModelSetting unrecorded();

  // The preset (`--setting NAME`) with these lengths at 0.1 s steps, or "" for none.
  std::string preset_name() const;
  // "av2 (5 s observed + 6 s future, 0.1 s steps)"; without a preset name the values only.
  std::string describe() const;
  // {"history_s": 5, "future_s": 6, "step_s": 0.1, "name": "av2"}; and back (throws
  // std::invalid_argument naming the field when one is missing or not a positive number).
  std::string to_json() const;
  static ModelSetting from_json(const std::string& json_object_text);
};

bool same_setting(const ModelSetting& a, const ModelSetting& b);

// Raised by check_model_setting (the file is fine; it is the wrong one for the run).
class ModelSettingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ModelSettingError when the model (file path, `what` = "PRIME model" or
// "regressor model", loaded through model_flag = "--model" or "--regressor") was trained
// for another setting than the requested one; the message names both settings and the
// flags that change either. Returns a note for the user (empty
// when there is nothing to say): a file without a record is taken as Argoverse 1.
std::string check_model_setting(const ModelSetting& trained, const ModelSetting& requested, const std::string& path,
                                const std::string& what, const std::string& model_flag);

}  // namespace prime
