#pragma once
// The "learning-only" baseline of the paper's comparison: an unconstrained network of about
// PRIME's size that regresses K trajectories directly from the target's observed history
// and the reference paths the generator's path search found (in the spirit of Argoverse's
// LSTM + map baseline), trained with a winner-takes-all loss and a probability head. It
// uses the map's lanes but none of the generator's sampling or constraint checks, so what
// it predicts may be infeasible: that is the point of the comparison.
//
// This header is torch-free. Settings, features, training examples and the winner-takes-all
// helpers are plain code (regressor.cpp, library prime_engine); the network, its training
// and its model files live in torch_regressor.cpp (library prime_evaluator).
#include "evaluator/evaluator.h"  // ModelFileError
#include "evaluator/settings.h"
#include "evaluator/trainer.h"    // TrainProgress, EpochStats
#include "evaluator/training_example.h"  // ForecastErrors
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"
#include "params/param_spec.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace prime {

// Architecture and loss of the regressor ("regressor.*"). The inputs (path window, waypoint
// spacing, coordinate scale, paths kept) come from ModelSettings, so paths are sampled the
// same way PRIME's features sample them.
struct RegressorSettings {
  std::size_t modes = 6;              // K trajectories regressed per sample
  std::size_t hidden = 128;           // LSTM hidden size of both encoders and attention width
  std::size_t conv_channels = 64;     // temporal Conv1d output channels of both encoders
  std::size_t mlp_hidden = 620;       // width of the decoder MLP's two hidden layers (1.02M parameters in all, as PRIME)
  double classification_weight = 1.0;  // cross-entropy of the probability head next to the smooth-L1 term
  double smooth_l1_beta = 1.0;        // smooth-L1 switches from quadratic to linear at this error, m
  double grad_clip_norm = 5.0;        // a guard against gradient spikes: global norm per step at most this (0: off)
  // epsilon-relaxed WTA (Rupprecht et al. 2017): this share of the regression loss goes
  // evenly to the modes that lost, so a mode that never wins still follows the data
  // instead of drifting to nonsense trajectories (0: pure winner-takes-all).
  double relaxed_wta = 0.05;

  // Shapes fixed by the training data rather than tunables: the output layer has
  // modes * future_steps * 2 units, so a model predicts one horizon only. `prime train`
  // sets them from its samples (sample.history_s, sample.future_s at the scene rate).
  std::size_t history_steps = 20;     // T_P
  std::size_t future_steps = 30;      // T_F

  static std::vector<ParamSpec> param_specs();
  static RegressorSettings from(const ParamSet& params);
  // Every regressor.* tunable as (name, value), in declaration order: what a model file stores.
  std::vector<std::pair<std::string, double>> values() const;
};

// Channels of one history step.
constexpr std::size_t kRegressorHistoryChannels = 3;  // x, y, b (b = 1 where the point is padded)

struct RegressorFeatures {
  // The target frame: origin at the target's last observed position of the history window,
  // x along the generator's heading estimate. Every coordinate below is in metres in it.
  Vec2 origin = Vec2::Zero();
  double heading = 0.0;

  std::size_t history_steps = 0;  // T_P
  std::size_t path_points = 0;    // P
  std::size_t num_paths = 0;      // J: searched reference paths kept (0: history only)

  std::vector<float> history;            // [T_P, 3]
  std::vector<float> paths;              // [J, P, 2] waypoints every model.waypoint_spacing_m
  std::vector<std::size_t> path_index;   // [J] into CandidateSet::paths

  float& at(std::size_t t, std::size_t c) { return history[t * kRegressorHistoryChannels + c]; }
  float at(std::size_t t, std::size_t c) const { return history[t * kRegressorHistoryChannels + c]; }
  Vec2 to_world(const Vec2& local) const;
  Vec2 to_local(const Vec2& world) const;
};

// The regressor's inputs for one sample. Unlike build_features, paths do not depend on the
// candidates: the first inputs.max_paths searched paths are kept, reachable or not (the
// regressor knows nothing of the constraints), and a set without any path gives J = 0.
// Unobserved history steps take the nearest observed point with b = 1; a target never
// observed in the window sits at the generator's state estimate.
RegressorFeatures build_regressor_features(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                                           const ModelSettings& inputs);

// Imperfect-tracking augmentation: every observed history point except the last observed
// one is dropped with probability drop_rate and refilled from the nearest remaining
// observed point, b = 1 (as drop_track_points does for PRIME's features).
void drop_history_points(RegressorFeatures& features, double drop_rate, std::mt19937_64& rng);

struct RegressorExample {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;
  bool synthetic = false;  // made by `prime synth` (scene metadata "generator")
  RegressorFeatures features;
  std::vector<float> truth;               // [T_F, 2], features' frame
  std::vector<std::uint8_t> truth_valid;  // [T_F]
  float weight = 1.0f;  // share of the training loss, as TrainingExample::weight
  std::size_t future_steps() const { return truth_valid.size(); }
};

// Empty when the target is missing or its truth is unobserved at the final step.
std::optional<RegressorExample> make_regressor_example(const Scene& scene, const PredictionSample& sample,
                                                       const CandidateSet& set, const ModelSettings& inputs);

// Global scaling augmentation: history, paths and truth multiplied by factor.
void scale_example(RegressorExample& example, double factor);

// modes: [K, T_F, 2] in the truth's frame. The mean distance over valid truth steps of
// every mode, and the winner-takes-all winner: the mode with the smallest of them (the
// first on ties).
std::vector<double> mode_ade(const std::vector<float>& modes, std::size_t k, const std::vector<float>& truth,
                             const std::vector<std::uint8_t>& truth_valid);
std::size_t wta_winner(const std::vector<float>& modes, std::size_t k, const std::vector<float>& truth,
                       const std::vector<std::uint8_t>& truth_valid);

// minADE_K / minFDE_K / miss as PRIME's validation computes them: "best" is the mode with
// the smallest endpoint error (Argoverse), its ADE over the valid steps.
ForecastErrors mode_errors(const std::vector<float>& modes, std::size_t k, const std::vector<float>& truth,
                           const std::vector<std::uint8_t>& truth_valid, double miss_threshold_m);

// The network (torch_regressor.cpp, library prime_evaluator). History [T_P, 3] -> Conv1d
// + LSTM -> h; each path [P, 2] -> Conv1d + bidirectional LSTM -> (max over waypoints, the
// encoding at the target's station) -> linear -> one vector per path; h attends over the
// real paths (masked; no path gives a zero context and a flag) -> c; a two-layer MLP of
// [h, c, has_path] (GroupNorm, LeakyReLU) -> K * T_F * 2 positions in units of
// model.input_scale_m, and K logits.
// Thread safety as Evaluator's: const calls (forward, predict, save) may run on any number
// of threads at once; training and assignment need exclusive access.
class Regressor {
 public:
  // A freshly initialised network; the same seed gives the same weights. Throws ParamError
  // for sizes GroupNorm cannot take (not multiples of 4) or an empty shape.
  Regressor(const RegressorSettings& settings, const ModelSettings& inputs, std::uint64_t seed = 1);
  ~Regressor();
  Regressor(Regressor&&) noexcept;
  Regressor& operator=(Regressor&&) noexcept;

  // Model files: tag line "PRIME-REGRESSOR 1", a JSON header (every regressor.* tunable, the
  // inputs' model.* values, T_P, T_F, the parameter count, notes, payload size and
  // checksum), then the weights. Throws ModelFileError for a missing, truncated, damaged or
  // other-format file.
  static Regressor load(const std::string& path);
  void save(const std::string& path, const std::string& notes_json = "{}") const;
  const std::string& notes_json() const;

  const RegressorSettings& settings() const;
  const ModelSettings& inputs() const;
  std::size_t parameter_count() const;
  // The benchmark setting trained for, as Evaluator::trained_setting (a file without the
  // record loads as ModelSetting::unrecorded(), Argoverse 1).
  const ModelSetting& trained_setting() const;
  void set_trained_setting(const ModelSetting& setting);

  // modes [K, T_F, 2] (features' frame, metres) and their probabilities per sample, one
  // forward pass. Throws std::invalid_argument when a sample's T_P or P differs from the model's.
  struct Output {
    std::vector<float> modes;
    std::vector<double> probabilities;
  };
  std::vector<Output> forward(const std::vector<const RegressorFeatures*>& samples) const;

  // K trajectories in world coordinates at steps t0 + 1 .. t0 + T_F (one point per step),
  // most probable first, with the probability head's softmax (sums to 1). Works with or
  // without paths and candidates. Throws std::invalid_argument naming both lengths when
  // the sample's history or future steps differ from the ones the model was trained for.
  Forecast predict(const Scene& scene, const PredictionSample& sample, const CandidateSet& set) const;

  struct Impl;

 private:
  friend class RegressorTrainer;  // trains the network in place
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }
  explicit Regressor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Winner-takes-all training: the mode nearest the truth (smallest ADE over its valid steps)
// takes a smooth-L1 loss on its positions (1 - regressor.relaxed_wta of it; the other modes
// share the rest), the probability head a cross-entropy towards it. Adam, learning rate divided by 10 every train.lr_step_epochs, global scaling and
// imperfect-tracking drops from TrainSettings; batches of train.batch samples. Every
// random draw comes from generators seeded with train.seed (torch's global one is unused).
class RegressorTrainer {
 public:
  RegressorTrainer(Regressor& model, const TrainSettings& settings);
  ~RegressorTrainer();

  double learning_rate(std::size_t epoch) const;
  // One pass over train in a seeded random order (seed, epoch); EpochStats::loss is the
  // mean WTA loss per sample, candidates stays 0.
  EpochStats train_epoch(const std::vector<RegressorExample>& train, std::size_t epoch,
                         const std::function<void(const TrainProgress&)>& progress = {});
  // The same loss without augmentation, and minADE_K / minFDE_K / miss per example.
  struct Validation {
    double loss = 0.0;            // mean per sample: regression + classification_weight * classification
    double regression = 0.0;      // the winners' smooth-L1 part
    double classification = 0.0;  // the probability head's cross-entropy
    std::vector<ForecastErrors> errors;
  };
  Validation validate(const std::vector<RegressorExample>& val, double miss_threshold_m) const;

  // Checkpoints hold the weights, Adam's state, the epochs done and the log so far.
  void save_checkpoint(const std::string& path, std::size_t epochs_done, const std::string& log_json) const;
  struct Resumed {
    std::size_t epochs_done = 0;
    std::string log_json;
  };
  // Throws ModelFileError when the file is unreadable or its architecture or shape differs.
  Resumed load_checkpoint(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime
