#pragma once
// Baselines evaluated beside PRIME on the same samples:
//  - constant velocity (Argoverse's CV baseline), from the same state estimate PRIME uses;
//  - the generator with a hand-written ranker instead of the learned evaluator, to show
//    what learning adds: candidates close to the constant-speed lane-following candidate
//    rank first.
#include "estimation/state_estimate.h"
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"

#include <vector>

namespace prime {

// One trajectory, probability 1: position + velocity * t at t = dt, 2 dt, ..., steps * dt.
Forecast constant_velocity_forecast(const TargetState& state, std::size_t steps, double dt);

struct RankedCandidates {
  std::vector<std::size_t> chosen;  // into CandidateSet::feasible, best first
  std::vector<double> probabilities;
  std::size_t reference = 0;        // the lane-following candidate the ranking is about
};

// Reference: on the path where the target sits best (smallest |d0|), the feasible
// candidate with end offset nearest 0 and end speed nearest the current speed. Every
// feasible candidate scores -Dist / tau (Dist: accumulated squared distance to the
// reference); greedy NMS on endpoints (threshold_m) picks k; probabilities are the
// scores' softmax renormalised over those k. Empty when nothing is feasible.
RankedCandidates rank_by_lane_following(const CandidateSet& set, std::size_t k, double threshold_m, double tau = 10.0);

}  // namespace prime
