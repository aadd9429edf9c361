#pragma once
// Training curves from `prime train` logs: the SVG that train writes beside its log after
// every epoch, and `prime experiment curves`, which overlays several runs (an ablation's).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace prime::cli {

struct TrainingCurve {
  std::string name;
  // One entry per logged epoch; NaN where the run did not measure it (validation every N).
  std::vector<int> epochs;
  std::vector<double> train_loss, val_loss, val_minFDE6, val_MR6;  // validation: real samples, else synthetic
  int model_epoch = 0;  // the epoch the model file holds (0: not said)
};

// The curve in a parsed log; `file` names it in errors, which say the field and what was
// expected (std::runtime_error).
TrainingCurve training_curve_from_log(const nlohmann::json& log, const std::string& name, const std::string& file);
// Reads and parses a log file.
TrainingCurve read_training_curve(const std::string& file, const std::string& name);

// Three panels (loss: training solid, validation as its own series; validation minFDE6;
// validation MR6), epochs on x, one colour per run.
std::string training_curves_svg(const std::vector<TrainingCurve>& curves);
// The same series as JSON (null where not measured).
nlohmann::json training_curves_json(const std::vector<TrainingCurve>& curves);

}  // namespace prime::cli
