#pragma once
// Training of the evaluator (torch-free interface; the work is in torch_trainer.cpp):
// soft labels psi = softmax(-Dist / tau), cross-entropy against the network's softmax,
// Adam with the learning rate divided by 10 every train.lr_step_epochs, global scaling
// and imperfect-tracking augmentation, training-time candidate subsampling.
#include "evaluator/evaluator.h"
#include "evaluator/training_example.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace prime {

struct TrainProgress {
  std::size_t epoch = 0;        // 0-based
  std::size_t done = 0, total = 0;  // samples of this epoch (all ranks: done counts this rank's times the ranks)
  double loss = 0.0;            // running mean
  double samples_per_s = 0.0;
  double eta_s = 0.0;           // rest of this epoch
};

struct EpochStats {
  double loss = 0.0;            // mean cross-entropy per sample (over every rank's samples)
  std::size_t samples = 0;      // every rank's
  std::size_t candidates = 0;   // scored during the epoch, after subsampling
  double seconds = 0.0;
  double samples_per_s = 0.0;
  double cpu_seconds = 0.0;     // this process's CPU time in the epoch (all its threads)
  double learning_rate = 0.0;
  // Padding: the (path, agent) tracks and the candidates the forward passes encoded, and
  // how many of them were real (the rest pad a micro-batch to its largest sample).
  std::size_t tracks_encoded = 0, tracks_real = 0, candidates_encoded = 0;
  std::size_t steps = 0;        // optimizer steps
};

// The ranks of a data-parallel run, as the trainer needs them: an all-reduce (sum, in
// place, every rank calling with buffers of the same size in the same order) and the rank.
// Implemented over torch.distributed's Gloo process group outside the engine (the engine
// opens no sockets); a run without one is a world of one.
class RankGroup {
 public:
  virtual ~RankGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual void sum(float* values, std::size_t count) = 0;
  virtual void sum(double* values, std::size_t count) = 0;
};

struct ValidationResult {
  double loss = 0.0;                   // mean cross-entropy over every candidate, no augmentation
  std::vector<ForecastErrors> errors;  // per example, after NMS to predict.k
};

// train.tau for a sample of future_steps future steps when tau was chosen for samples of
// reference_steps (0: tau as it is). Dist sums the sample's steps, so a horizon twice as
// long needs a temperature twice as high for the same label sharpness per step: a run
// that mixes horizons (an av2 model trained beside av1 windows) gives each sample its own.
double label_temperature(double tau, std::size_t future_steps, std::size_t reference_steps);

class Trainer {
 public:
  Trainer(Evaluator& model, const TrainSettings& settings);
  ~Trainer();

  double learning_rate(std::size_t epoch) const;
  // Data parallel: from now on every optimizer step sums the ranks' gradients, each rank
  // trains on its share of every batch and validates its share of the samples, and the
  // weights start from rank 0's. group must outlive the trainer (nullptr: one rank).
  void set_rank_group(RankGroup* group);
  // train.tau is meant for samples of this many future steps (label_temperature); 0, the
  // default, gives every sample tau as it is.
  void set_tau_reference_steps(std::size_t future_steps);
  // One pass over train in a seeded random order (seed, epoch): the same seed and epoch
  // give the same batches, and each sample's candidate draw and augmentation are seeded by
  // (seed, epoch, its position in train), so a resumed run repeats an uninterrupted one and
  // R ranks repeat one rank's run with the same global batch (up to float summation order).
  // Each batch is cut into micro-batches of samples of one time grid (history and future
  // steps: one tensor holds one length) and similar size (paths x agents, then candidates),
  // so little padding is encoded; the gradient is the batch's mean either way.
  EpochStats train_epoch(const std::vector<TrainingExample>& train, std::size_t epoch,
                         const std::function<void(const TrainProgress&)>& progress = {});
  // miss_threshold_m: metrics.miss_threshold_m, the one MR threshold of every report. With
  // a rank group each rank scores its share and every rank returns everyone's results.
  ValidationResult validate(const std::vector<TrainingExample>& val, const PredictSettings& predict,
                            double miss_threshold_m) const;

  // Checkpoints hold the weights, Adam's state, the epochs done and the log so far.
  void save_checkpoint(const std::string& path, std::size_t epochs_done, const std::string& log_json) const;
  struct Resumed {
    std::size_t epochs_done = 0;
    std::string log_json;
  };
  // Throws ModelFileError when the file is unreadable or its architecture differs.
  Resumed load_checkpoint(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime
