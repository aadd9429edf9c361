#include "evaluator/prediction.h"

#include "evaluator/mode_calibration.h"

#include <algorithm>
#include <cmath>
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

ModeChoice greedy_mass_cover(const std::vector<Vec2>& endpoints, const std::vector<double>& scores, std::size_t k,
                             double radius_m, double blur_m) {
  if (endpoints.size() != scores.size())
    throw std::invalid_argument("greedy_mass_cover: endpoints and scores differ in length");
  if (!(blur_m >= 0.0)) throw std::invalid_argument("greedy_mass_cover: blur must be >= 0");
  constexpr std::size_t kMaxCentres = 512;
  const std::size_t n = scores.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  const std::size_t centres = std::min(n, kMaxCentres);
  // Each endpoint's share of mass sits at `spread` points around it (1 without blur),
  // point q of candidate j at index j * spread + q.
  const std::vector<Vec2> ring = blur_ring(blur_m);
  const std::size_t spread = ring.size();
  std::vector<double> left(n * spread);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t q = 0; q < spread; ++q) left[j * spread + q] = scores[j] / static_cast<double>(spread);
  // Each centre's neighbourhood, once: k passes then only sum what is left. A candidate
  // whose whole ring is inside (or outside) needs no per-point test. Squared distances
  // throughout: no root per pair, and without blur exactly the endpoint test.
  const double r2 = radius_m * radius_m;
  const double outer2 = (radius_m + blur_m) * (radius_m + blur_m);
  const double inner2 = blur_m <= radius_m ? (radius_m - blur_m) * (radius_m - blur_m) : -1.0;
  std::vector<std::vector<std::size_t>> near(centres);
  for (std::size_t c = 0; c < centres; ++c) {
    const Vec2& centre = endpoints[order[c]];
    for (std::size_t j = 0; j < n; ++j) {
      const double d2 = (endpoints[j] - centre).squaredNorm();
      if (d2 > outer2) continue;
      const bool all_inside = d2 <= inner2;
      for (std::size_t q = 0; q < spread; ++q)
        if (all_inside || (endpoints[j] + ring[q] - centre).squaredNorm() <= r2) near[c].push_back(j * spread + q);
    }
  }
  std::vector<bool> taken(n, false), blocked(centres, false);
  ModeChoice out;
  while (out.picked.size() < std::min(k, n)) {
    double best_mass = 0.0;
    std::size_t best = centres;
    for (std::size_t c = 0; c < centres; ++c) {
      if (taken[order[c]] || blocked[c]) continue;
      double mass = 0.0;
      for (std::size_t point : near[c]) mass += left[point];
      if (mass > best_mass) best_mass = mass, best = c;  // strict: ties keep the higher score
    }
    if (best == centres) break;
    out.picked.push_back(order[best]);
    out.mass.push_back(best_mass);
    taken[order[best]] = true;
    for (std::size_t point : near[best]) left[point] = 0.0;
    // As under NMS, no two picks closer than the radius: a pick beside an earlier one
    // would only take the rim of its neighbourhood.
    for (std::size_t c = 0; c < centres; ++c)
      blocked[c] = blocked[c] || (endpoints[order[c]] - endpoints[order[best]]).squaredNorm() < r2;
  }
  for (std::size_t i : order) {
    if (out.picked.size() >= k) break;
    if (taken[i]) continue;
    out.picked.push_back(i);
    out.mass.push_back(0.0);  // inside what earlier picks cover: nothing new
    taken[i] = true;
  }
  return out;
}

std::vector<Vec2> blur_ring(double blur_m) {
  if (blur_m <= 0.0) return {Vec2::Zero()};
  std::vector<Vec2> ring{Vec2::Zero()};
  for (int q = 0; q < 6; ++q) {
    const double angle = q * M_PI / 3.0;
    ring.emplace_back(blur_m * std::cos(angle), blur_m * std::sin(angle));
  }
  return ring;
}

ModeChoice select_modes(const std::vector<Vec2>& endpoints, const std::vector<double>& scores,
                        const PredictSettings& settings) {
  if (settings.cover_mass)
    return greedy_mass_cover(endpoints, scores, settings.k, settings.nms_threshold_m, settings.cover_blur_m);
  ModeChoice out;
  out.picked = greedy_nms(endpoints, scores, settings.k, settings.nms_threshold_m);
  for (std::size_t i : out.picked) out.mass.push_back(scores[i]);
  return out;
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
  const ModeChoice choice = select_modes(endpoints, score, settings);
  std::vector<double> spread(choice.picked.size());
  for (std::size_t i = 0; i < choice.picked.size(); ++i) spread[i] = mode_spread(endpoints, score, endpoints[choice.picked[i]]);
  const std::vector<double> probability =
      mode_probabilities(choice.mass, spread, settings.mass_power, settings.spread_power);
  std::vector<std::size_t> order(choice.picked.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return probability[a] > probability[b]; });
  for (std::size_t i : order) {
    const std::size_t n = choice.picked[i];
    PredictedTrajectory p;
    p.candidate_index = features.candidate_index[n];
    p.candidate = set.feasible[p.candidate_index];
    p.score = score[n];
    p.probability = probability[i];
    p.mass = choice.mass[i];
    p.spread_m = spread[i];
    out.trajectories.push_back(std::move(p));
  }
  return out;
}

}  // namespace prime
