#include "evaluator/prediction.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace prime {

std::vector<std::size_t> greedy_nms(const std::vector<Vec2>& endpoints, const std::vector<double>& scores,
                                    std::size_t k, double threshold_m) {
  if (endpoints.size() != scores.size()) throw std::invalid_argument("greedy_nms: endpoints and scores differ in length");
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  std::vector<std::size_t> kept;
  std::vector<bool> taken(scores.size(), false);
  const double threshold2 = threshold_m * threshold_m;
  for (std::size_t i : order) {
    if (kept.size() >= k) break;
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](std::size_t j) {
      return (endpoints[i] - endpoints[j]).squaredNorm() < threshold2;
    });
    if (suppressed) continue;
    kept.push_back(i);
    taken[i] = true;
  }
  for (std::size_t i : order) {
    if (kept.size() >= k) break;
    if (!taken[i]) kept.push_back(i);
  }
  return kept;
}

Prediction make_prediction(const CandidateSet& set, const SampleFeatures& features, const std::vector<float>& scores,
                           const PredictSettings& settings) {
  if (scores.size() != features.num_candidates)
    throw std::invalid_argument("make_prediction: " + std::to_string(scores.size()) + " scores for " +
                                std::to_string(features.num_candidates) + " candidates");
  Prediction out;
  out.scene_id = set.scene_id;
  out.target_id = set.target_id;
  out.t0 = set.t0;
  out.nms_threshold_m = settings.nms_threshold_m;
  out.scores.assign(set.feasible.size(), 0.0);
  std::vector<Vec2> endpoints(features.num_candidates);
  std::vector<double> score(features.num_candidates);
  for (std::size_t n = 0; n < features.num_candidates; ++n) {
    endpoints[n] = features.endpoint(n);
    score[n] = scores[n];
    out.scores[features.candidate_index[n]] = scores[n];
  }
  // NMS distances in the features' frame are metres: the frame is a rigid motion.
  const std::vector<std::size_t> picked = greedy_nms(endpoints, score, settings.k, settings.nms_threshold_m);
  double total = 0.0;
  for (std::size_t n : picked) total += score[n];
  for (std::size_t n : picked) {
    PredictedTrajectory p;
    p.candidate_index = features.candidate_index[n];
    p.candidate = set.feasible[p.candidate_index];
    p.score = score[n];
    p.probability = total > 0.0 ? score[n] / total : 1.0 / static_cast<double>(picked.size());
    out.trajectories.push_back(std::move(p));
  }
  return out;
}

}  // namespace prime
