// Only this file of the command line touches torch directly (thread count).
#include "model_args.h"

#include "pipeline/param_catalog.h"
#include "scene/samples.h"

#include <torch/torch.h>

#include <malloc.h>

#include <filesystem>
#include <iostream>

namespace prime::cli {

void start_torch_program(const ParsedArgs& args) {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // One thread unless asked: OpenMP's spinning barriers make two threads 15-30 times
  // slower than one when another process holds a core (measured on the 2-core machine).
  torch::set_num_threads(static_cast<int>(args.get_count("threads", 1)));
}

namespace {
void check_setting(const ModelSetting& trained, const ParamSet& params, const std::string& path, ModelKind kind) {
  const std::string note =
      check_model_setting(trained, ModelSetting::requested(params), path,
                          kind == ModelKind::Prime ? "PRIME model" : "regressor model",
                          kind == ModelKind::Prime ? "--model" : "--regressor");
  if (!note.empty()) std::cerr << "note: " << note << "\n";
}
}  // namespace

std::string default_model_file(const ModelSetting& setting, ModelKind kind) {
  const std::string stem = kind == ModelKind::Prime ? "prime" : "regressor";
  const std::string name = setting.preset_name();
  return name.empty() || name == "av1" ? stem + ".pt" : stem + "_" + name + ".pt";
}

std::string resolve_model_path(const std::optional<std::string>& model, const ParamSet& params, ModelKind kind) {
  if (model) return *model;
  return repository_file((std::filesystem::path("samples") / "model" /
                          default_model_file(ModelSetting::requested(params), kind)).string());
}

std::string repository_file(const std::string& relative) {
  if (std::filesystem::exists(relative)) return relative;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path().parent_path().parent_path() / relative;
    if (std::filesystem::exists(beside)) return beside.string();
  }
  return relative;
}

namespace {
Evaluator load_one_model(const std::string& path, const ParamSet& params) {
  const ModelSettings requested = ModelSettings::from(params);
  bool any_set = false;
  for (const auto& [name, value] : requested.values()) any_set = any_set || !params.is_default(name);
  Evaluator model = Evaluator::load(path);
  check_setting(model.trained_setting(), params, path, ModelKind::Prime);
  if (!any_set) return model;
  // Only the tunables the user set are compared; the rest are the file's.
  ModelSettings expected = model.settings();
  ParamSet merged(ModelSettings::param_specs());
  for (const auto& [name, value] : expected.values()) merged.set(name, params.is_default(name) ? value : params.get(name));
  expected = ModelSettings::from(merged);
  const std::string why = architecture_difference_text(model.settings(), expected);
  if (!why.empty()) throw ModelFileError("model file " + path + " has another architecture: " + why);
  return model;
}
}  // namespace

Evaluator load_model_for(const std::string& path, const ParamSet& params) {
  // "A+B+...": an ensemble of those files (Evaluator::ensemble), unless a file has that name.
  if (path.find('+') == std::string::npos || std::filesystem::exists(path)) return load_one_model(path, params);
  std::vector<std::string> names;
  for (std::size_t start = 0;;) {
    const std::size_t plus = path.find('+', start);
    names.push_back(path.substr(start, plus == std::string::npos ? std::string::npos : plus - start));
    if (names.back().empty()) throw ModelFileError("--model " + path + ": an empty member name in the ensemble (A+B)");
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  std::vector<Evaluator> members;
  for (const auto& name : names) members.push_back(load_one_model(name, params));
  return Evaluator::ensemble(std::move(members), names);
}

std::string settings_help() {
  std::string out = "settings (--setting NAME, default av1; a model refuses another setting than its own):\n";
  for (const std::string name : {"av1", "av2", "interaction"}) {
    SampleSettings preset;
    try {
      preset = SampleSettings::preset(name);
    } catch (const ParamError&) {
      continue;  // not a preset of this build
    }
    ModelSetting setting;
    setting.history_s = preset.history_s;
    setting.future_s = preset.future_s;
    ParamSet params = default_params();
    params.set("sample.history_s", preset.history_s);
    params.set("sample.future_s", preset.future_s);
    std::string models;
    for (const ModelKind kind : {ModelKind::Prime, ModelKind::Regressor}) {
      const std::string path = resolve_model_path(std::nullopt, params, kind);
      models += std::string(models.empty() ? "" : ", ") + std::filesystem::path(path).filename().string() +
                (std::filesystem::exists(path) ? "" : " (not shipped)");
    }
    out += "  " + name + std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') + setting.describe().substr(name.size() + 2);
    out.pop_back();  // the describe() parenthesis
    out += "; models " + models + "\n";
  }
  return out;
}

Regressor load_regressor_for(const std::string& path, const ParamSet& params) {
  Regressor model = Regressor::load(path);
  check_setting(model.trained_setting(), params, path, ModelKind::Regressor);
  return model;
}

}  // namespace prime::cli
