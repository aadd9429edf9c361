#include "baselines/baselines.h"

#include "evaluator/prediction.h"

#include <algorithm>
#include <cmath>

namespace prime {

Forecast constant_velocity_forecast(const TargetState& state, std::size_t steps, double dt) {
  Polyline line;
  line.reserve(steps);
  for (std::size_t k = 1; k <= steps; ++k) line.push_back(state.position + state.velocity * (dt * static_cast<double>(k)));
  return {{line}, {1.0}};
}

RankedCandidates rank_by_lane_following(const CandidateSet& set, std::size_t k, double threshold_m, double tau) {
  RankedCandidates out;
  if (set.feasible.empty()) return out;
  // The path the target sits best on: smallest |d| at its current position.
  std::size_t best_path = set.feasible.front().path;
  double best_d = 1e300;
  for (std::size_t p = 0; p < set.paths.size(); ++p) {
    if (!set.paths[p].reachable()) continue;
    const double d = std::abs(set.references[p].reference.project(set.state.position).d);
    if (d < best_d) {
      best_d = d;
      best_path = p;
    }
  }
  double best_cost = 1e300;
  for (std::size_t i = 0; i < set.feasible.size(); ++i) {
    const Candidate& c = set.feasible[i];
    if (c.path != best_path) continue;
    const double cost = std::abs(c.end_offset) * 10.0 + std::abs(c.end_speed - set.state.speed);
    if (cost < best_cost) {
      best_cost = cost;
      out.reference = i;
    }
  }
  const Candidate& ref = set.feasible[out.reference];
  std::vector<double> scores(set.feasible.size());
  std::vector<Vec2> endpoints(set.feasible.size());
  double top = -1e300;
  for (std::size_t i = 0; i < set.feasible.size(); ++i) {
    const Candidate& c = set.feasible[i];
    double dist = 0.0;
    for (std::size_t s = 0; s < c.states.size() && s < ref.states.size(); ++s)
      dist += (c.states[s].position - ref.states[s].position).squaredNorm();
    scores[i] = -dist / tau;
    top = std::max(top, scores[i]);
    endpoints[i] = c.states.back().position;
  }
  out.chosen = greedy_nms(endpoints, scores, k, threshold_m);
  double total = 0.0;
  for (std::size_t i : out.chosen) total += std::exp(scores[i] - top);
  for (std::size_t i : out.chosen) out.probabilities.push_back(std::exp(scores[i] - top) / total);
  return out;
}

}  // namespace prime
