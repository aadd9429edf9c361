#pragma once
// The evaluator's answer for one sample: K trajectories chosen from the scored candidates
// by greedy non-maximum suppression, with probabilities renormalised over the K. Plain
// values, no torch, so renderers, metrics and the web layer can use it directly.
#include "evaluator/features.h"
#include "evaluator/settings.h"
#include "generator/candidates.h"

#include <string>
#include <vector>

namespace prime {

struct PredictedTrajectory {
  Candidate candidate;              // full state, copied from the candidate set
  std::size_t candidate_index = 0;  // into CandidateSet::feasible
  double score = 0.0;               // the network's probability over all candidates
  double probability = 0.0;         // renormalised over the K returned
};

struct Prediction {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;
  std::vector<PredictedTrajectory> trajectories;  // best first
  // Per CandidateSet::feasible: the network's probability (softmax over every scored
  // candidate of the sample). Candidates of paths beyond model.max_paths score 0.
  std::vector<double> scores;
  double nms_threshold_m = 0.0;
};

// Greedy NMS: candidates by decreasing score; one is kept unless its endpoint lies within
// threshold_m of an already kept one. When fewer than k survive, the best suppressed ones
// fill up to k (so k are returned whenever there are k candidates). Returns indices into
// endpoints, best first.
std::vector<std::size_t> greedy_nms(const std::vector<Vec2>& endpoints, const std::vector<double>& scores,
                                    std::size_t k, double threshold_m);

// scores: one per feature candidate (SampleFeatures order), summing to 1.
Prediction make_prediction(const CandidateSet& set, const SampleFeatures& features, const std::vector<float>& scores,
                           const PredictSettings& settings);

}  // namespace prime
