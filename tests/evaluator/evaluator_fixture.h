#pragma once
// Training examples from the repository's 24 synthetic sample scenes (samples/scenes),
// built once per test program, and small model configurations that run in seconds.
#include "evaluator/evaluator.h"
#include "evaluator/training_example.h"
#include "generator/candidates.h"
#include "io/dataset.h"
#include "pipeline/param_catalog.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace prime::testing {

struct SampleScene {
  Scene scene;
  PredictionSample sample;
  CandidateSet set;
};

inline std::vector<SampleScene> load_sample_scenes(const ParamSet& params) {
    std::vector<SampleScene> out;
    const io::DatasetIndex index = io::index_dataset(std::string(PRIME_SOURCE_DIR) + "/samples/scenes");
    for (const auto& entry : index.scenes) {
      const Scene scene = io::load_scene(entry);
      for (const auto& sample : select_samples(scene, SampleSettings::from(params)).samples) {
        CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
        if (!set.feasible.empty()) out.push_back({scene, sample, std::move(set)});
      }
    }
    return out;
}

// Every selected sample of samples/scenes (focal and scored targets) with at least one
// feasible candidate.
inline const std::vector<SampleScene>& sample_scenes() {
  static const std::vector<SampleScene> all = load_sample_scenes(default_params());
  return all;
}

// More samples from the same scenes for training tests: every moving vehicle, windows
// every 2 s.
inline const std::vector<SampleScene>& window_scenes() {
  static const std::vector<SampleScene> all = [] {
    ParamSet params = default_params();
    params.set("sample.official_targets", 0.0);
    params.set("sample.stride_s", 2.0);
    return load_sample_scenes(params);
  }();
  return all;
}

// A configuration small enough that a few hundred training steps take seconds.
inline ModelSettings tiny_model() {
  ModelSettings m;
  m.hidden = 16;
  m.conv_channels = 8;
  m.mlp_hidden = 32;
  m.max_agents = 6;
  m.path_ahead_m = 80.0;
  return m;
}

inline std::vector<TrainingExample> examples_for(const ModelSettings& model, bool windows = false) {
  std::vector<TrainingExample> out;
  for (const auto& s : windows ? window_scenes() : sample_scenes())
    if (auto ex = make_training_example(s.scene, s.sample, s.set, model)) out.push_back(std::move(*ex));
  return out;
}

// The message of the ModelFileError that f throws, or "(no ModelFileError)": what the
// model-file tests compare against the words a user should read.
inline std::string model_file_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelFileError& e) {
    return e.what();
  }
  return "(no ModelFileError)";
}

}  // namespace prime::testing
