#pragma once
// How well a candidate set covers the truth: its oracle is the feasible candidate whose
// endpoint lies closest to the ground truth's, as "best" is chosen in Argoverse metrics.
#include "generator/candidates.h"

#include <optional>

namespace prime {

// Candidate position at time t (seconds after t0), linear between states; t in (0, T].
Vec2 position_at(const Candidate& c, double t);

// Positions at t = dt, 2 dt, ..., steps * dt: a candidate read at the ground truth's times
// (its own time step may differ from the scene's).
Polyline positions_at_steps(const Candidate& c, std::size_t steps, double dt);

struct OracleResult {
  std::size_t index = 0;  // into CandidateSet::feasible
  double ade = 0.0;
  double fde = 0.0;
  bool miss = false;      // fde > miss_threshold
};

// Ground truth: the target's positions at steps t0 + 1 .. t0 + future_steps; ADE averages
// over the valid ones, FDE needs the last. Empty when there is no feasible candidate or
// no final ground truth.
std::optional<OracleResult> oracle(const CandidateSet& set, const Scene& scene, const PredictionSample& sample,
                                   double miss_threshold = 2.0);

}  // namespace prime
