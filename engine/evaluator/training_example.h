#pragma once
// What training and validation need per sample, computed once per run: the features, each
// candidate's distance to the ground truth, and the truth itself in the features' frame.
#include "evaluator/features.h"
#include "evaluator/prediction.h"

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace prime {

struct TrainingExample {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;
  bool synthetic = false;  // made by `prime synth` (scene metadata "generator")
  SampleFeatures features;
  // Per feature candidate: Dist, the squared distance to the truth summed over the valid
  // steps of T_F, in m^2.
  std::vector<float> distance;
  std::vector<float> truth;               // [T_F, 2], features' frame
  std::vector<std::uint8_t> truth_valid;  // [T_F]
  // The sample's share of the training loss (mean 1 over a training set): 1 unless the run
  // evens out kinds of motion (train.speed_balance, balancing_weights). Not cached: the
  // feature cache keeps what the generator made, the weights are the run's choice.
  float weight = 1.0f;
};

// Loss weights that even out groups of unequal size: a sample in a group of n samples weighs
// n^-power, scaled so the weights average 1 over all samples. power 0 weighs every sample
// alike; power 1 gives every group the same total weight. Few samples of a kind of motion
// (cars pulling away, among thousands of freeway windows) then still shape the gradient.
// group[i] is sample i's group, any labels; throws std::invalid_argument on a negative power.
std::vector<float> balancing_weights(const std::vector<std::size_t>& group, double power);

// Empty when the set has no scored candidate or the truth is missing at the final step.
std::optional<TrainingExample> make_training_example(const Scene& scene, const PredictionSample& sample,
                                                     const CandidateSet& set, const ModelSettings& settings);

// psi = softmax(-Dist / tau) over the given distances.
std::vector<float> soft_labels(const std::vector<float>& distance, double tau);

// Training-time candidate subsampling: all of them when max_candidates is 0 or not
// exceeded; otherwise the keep_nearest ones nearest the truth plus a random draw of the
// rest, in ascending position order.
std::vector<std::size_t> training_candidates(const std::vector<float>& distance, std::size_t max_candidates,
                                             std::size_t keep_nearest, std::mt19937_64& rng);

struct ForecastErrors {
  double ade = 0.0;   // of the trajectory with the smallest endpoint error (Argoverse "best")
  double fde = 0.0;
  bool miss = false;  // fde > miss threshold
};

// minADE_K / minFDE_K / miss of the chosen feature candidates (positions into the
// example's candidate arrays) against the example's truth.
ForecastErrors forecast_errors(const TrainingExample& example, const std::vector<std::size_t>& chosen,
                               double miss_threshold_m);

}  // namespace prime
