#pragma once
// PRIME's learned evaluator E behind a torch-free interface: the network lives in
// torch_*.cpp files (library prime_evaluator), so code that scores or trains includes only
// engine types here.
#include "evaluator/features.h"
#include "evaluator/model_setting.h"
#include "evaluator/prediction.h"
#include "evaluator/settings.h"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace prime {

// A model file that is missing, truncated, corrupt, of another format version, or built
// with other architecture tunables than asked for. The message says which.
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "model.hidden: file 128, expected 64" for every architecture tunable that differs.
std::vector<std::string> architecture_differences(const ModelSettings& file, const ModelSettings& expected);
// The same joined by "; " for a message; empty where the architectures are the same.
std::string architecture_difference_text(const ModelSettings& file, const ModelSettings& expected);

// Thread safety: a const Evaluator may be shared by any number of threads; score,
// score_batch and predict run the network in inference mode and change nothing (the web
// server's workers share one this way). save and notes_json only read. Moving, assigning
// or loading into an Evaluator, and training it (Trainer takes it by reference and changes
// its weights), need the caller's exclusive access.
class Evaluator {
 public:
  // A freshly initialised network; the same seed gives the same weights.
  explicit Evaluator(const ModelSettings& settings, std::uint64_t seed = 1);
  ~Evaluator();
  Evaluator(Evaluator&&) noexcept;
  Evaluator& operator=(Evaluator&&) noexcept;

  // Model files: a one-line format tag, a one-line JSON header (every model.* tunable, the
  // setting trained for, the parameter count, the payload size and checksum, free-form
  // notes), then the weights. Throws ModelFileError. A file without a setting record loads
  // with ModelSetting::unrecorded() (Argoverse 1).
  static Evaluator load(const std::string& path);
  // As load, but also throws ModelFileError naming each tunable that differs from expected.
  static Evaluator load(const std::string& path, const ModelSettings& expected);
  // A start for fine-tuning towards the architecture `expected`: the file's weights where
  // it has the same architecture; where it differs only by parts that start at zero and so
  // leave its scores unchanged (model.candidate_summary off in the file, on in expected),
  // those parts are added at zero and every other weight is the file's. Any other
  // difference throws as load(path, expected) does.
  static Evaluator load_extended(const std::string& path, const ModelSettings& expected);
  // A deep ensemble of loaded models, scored as one: each candidate's probability is the
  // normalised geometric mean of the members' (the softmax of their mean log-probability),
  // so a candidate every member finds likely stays likely and one only a member likes is
  // damped. Independently trained runs of one recipe disagree most on scenes unlike their
  // training data; averaging them lowers that seed-to-seed variance. The members must share
  // the architecture and the trained setting (ModelFileError naming the member that
  // differs, and how; `names` label them, e.g. their files). The ensemble's notes are the
  // first member's, its parameter count the members' sum. It cannot be trained (Trainer
  // throws) or saved (save throws): it is its member files.
  static Evaluator ensemble(std::vector<Evaluator> members, const std::vector<std::string>& names);
  std::size_t members() const;  // 1 for a single model

  // notes_json: a JSON object stored in the header (training command, data counts...).
  void save(const std::string& path, const std::string& notes_json = "{}") const;
  // The header's notes of a loaded model ("{}" for a fresh one).
  const std::string& notes_json() const;

  const ModelSettings& settings() const;
  std::size_t parameter_count() const;
  // The benchmark setting the weights were trained for (saved with the model; a fresh
  // network starts at the default, Argoverse 1). check_model_setting compares it.
  const ModelSetting& trained_setting() const;
  void set_trained_setting(const ModelSetting& setting);

  // Probabilities over the sample's candidates (SampleFeatures order), summing to 1. Empty
  // when the features have no candidate.
  std::vector<float> score(const SampleFeatures& features) const;
  // The same for several samples in one padded forward pass.
  std::vector<std::vector<float>> score_batch(const std::vector<const SampleFeatures*>& samples) const;

  // Features, scores, NMS: the whole of E for one sample.
  Prediction predict(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                     const PredictSettings& settings) const;

  struct Impl;  // torch_evaluator_impl.h

 private:
  friend class Trainer;  // trains the network in place
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }
  explicit Evaluator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime
