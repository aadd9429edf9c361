#pragma once
// The evaluator's answer for one sample: K trajectories chosen from the scored candidates
// (select_modes), each with a probability. Plain values, no torch, so renderers, metrics
// and the web layer can use it directly.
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
  double probability = 0.0;         // this mode's share of the K (mode_probabilities)
  double mass = 0.0;                // the model's probability it covers (select_modes)
  double spread_m = 0.0;            // its expected endpoint distance to the scored candidates
};

struct Prediction {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;
  std::vector<PredictedTrajectory> trajectories;  // most probable first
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

// Greedy probability-mass cover, the greedy maximum of the model's own chance that the
// truth ends within radius_m of some pick (1 - MR at that threshold). The network spreads
// the probability of one future over many candidates near it (neighbouring speeds and
// offsets), so the single highest score is often not where the most mass is. Each pick is
// the candidate, at least radius_m from every earlier pick (as under NMS), whose endpoint
// neighbourhood (radius_m) holds the most probability no earlier pick covers; that mass is
// its probability. Centres are the 512 highest-scored candidates (mass is counted over
// all). When the centres' mass is all covered before k picks, the best remaining
// candidates by score fill up to k with mass 0. Returns indices into endpoints, largest
// mass first, and the masses.
//
// blur_m: the truth does not end on a candidate's endpoint but somewhere around it, so a
// candidate's score is counted as spread over blur_ring(blur_m), equal shares at the
// endpoint and on a circle of radius blur_m around it. Without it, mass just outside a
// pick's radius counts as uncovered in full, and picks along a lane end up 2 radii apart:
// discs that touch, with misses in the gaps beside the lane; with it, such mass is partly
// covered and the next pick closes in.
struct ModeChoice {
  std::vector<std::size_t> picked;
  std::vector<double> mass;
};
ModeChoice greedy_mass_cover(const std::vector<Vec2>& endpoints, const std::vector<double>& scores, std::size_t k,
                             double radius_m, double blur_m = 0.0);

// Offsets at which greedy_mass_cover counts a candidate's score, equal shares: (0, 0)
// alone for blur_m = 0; else (0, 0) and 6 points on the circle of radius blur_m, 60 degrees
// apart, starting on +x.
std::vector<Vec2> blur_ring(double blur_m);

// The K of a prediction under settings: greedy_mass_cover with predict.nms_threshold_m as
// radius and predict.cover_blur_m as blur, or greedy NMS (predict.cover_mass = 0, masses = the picks' own scores).
// Probabilities are the masses renormalised over the K.
ModeChoice select_modes(const std::vector<Vec2>& endpoints, const std::vector<double>& scores,
                        const PredictSettings& settings);

// scores: one per feature candidate (SampleFeatures order), summing to 1. The K of
// select_modes with their mass and spread, probabilities by mode_probabilities under
// predict.mass_power and predict.spread_power, most probable first (stable: the cover's
// order on ties).
Prediction make_prediction(const CandidateSet& set, const SampleFeatures& features, const std::vector<float>& scores,
                           const PredictSettings& settings);

}  // namespace prime
