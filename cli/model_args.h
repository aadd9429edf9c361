#pragma once
// What the commands that run the learned models share: process start-up for libtorch,
// the default model file of the requested setting, and loading a model against the
// requested architecture and benchmark setting (the one hook every command calls).
#include "options.h"
#include "baselines/regressor.h"
#include "evaluator/evaluator.h"
#include "params/param_spec.h"

#include <optional>
#include <string>

namespace prime::cli {

// Once, first thing in a command that runs the net: keeps big tensor blocks mapped
// (glibc would unmap and fault them in again on every op) and sets torch's thread count
// from --threads (default 1).
void start_torch_program(const ParsedArgs& args);
// --threads N (1..256) with the command's own doc.
inline OptionSpec threads_option(std::string doc) { return count("threads", "N", std::move(doc), 1, 256); }

enum class ModelKind { Prime, Regressor };

// The shipped model file of a kind for a setting: prime.pt / regressor.pt for av1 (and
// settings without a preset name), prime_<setting>.pt / regressor_<setting>.pt otherwise.
std::string default_model_file(const ModelSetting& setting, ModelKind kind);

// A file the repository ships (samples/...): `relative` below the current folder, else below
// the source tree this executable was built from (<build>/bin/prime -> <source>); the
// relative path itself when neither has it (the reader then reports it missing).
std::string repository_file(const std::string& relative);

// --model (--regressor), else samples/model/<default_model_file> for the requested
// setting below the current folder, else the one of the source tree this executable was
// built from (<build>/bin/prime -> <source>).
std::string resolve_model_path(const std::optional<std::string>& model, const ParamSet& params,
                               ModelKind kind = ModelKind::Prime);

// Loads the model; model.* tunables set away from their defaults must match the file's
// (ModelFileError naming each difference), the others come from the file; and its
// trained setting must be the requested one (check_model_setting: ModelSettingError
// naming both and the flag to change; a note on stderr for a file without the record).
// "A.pt+B.pt" loads each so and scores them as one ensemble (Evaluator::ensemble).
Evaluator load_model_for(const std::string& path, const ParamSet& params);
// The same for the regressor baseline (--regressor).
Regressor load_regressor_for(const std::string& path, const ParamSet& params);

// For `prime --help`: every --setting with its lengths and the shipped model files that
// `--setting NAME` picks by default (and whether they are there).
std::string settings_help();

}  // namespace prime::cli
