#include "evaluator/training_example.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

namespace prime {

namespace {

// Track position at a fractional step, linear between two valid neighbours.
std::optional<Vec2> track_position_at(const Track& track, double step) {
  if (step < 0.0) return std::nullopt;
  const auto lo = static_cast<std::size_t>(std::floor(step + 1e-9));
  const double u = step - static_cast<double>(lo);
  if (lo >= track.steps() || !track.valid[lo]) return std::nullopt;
  if (u < 1e-6) return track.position[lo];
  if (lo + 1 >= track.steps() || !track.valid[lo + 1]) return std::nullopt;
  return (1.0 - u) * track.position[lo] + u * track.position[lo + 1];
}

}  // namespace

std::optional<TrainingExample> make_training_example(const Scene& scene, const PredictionSample& sample,
                                                     const CandidateSet& set, const ModelSettings& settings) {
  const Track* target = scene.find_track(sample.target_id);
  if (!target) return std::nullopt;
  TrainingExample ex;
  ex.scene_id = scene.id;
  ex.target_id = sample.target_id;
  ex.t0 = sample.t0;
  ex.synthetic = scene.metadata.count("generator") > 0;
  ex.features = build_features(scene, sample, set, settings);
  const SampleFeatures& f = ex.features;
  if (f.num_candidates == 0) return std::nullopt;
  const Candidate& first = set.feasible[f.candidate_index[0]];
  const double c = std::cos(f.heading), s = std::sin(f.heading);
  ex.truth.assign(f.future_steps * 2, 0.0f);
  ex.truth_valid.assign(f.future_steps, 0);
  for (std::size_t t = 0; t < f.future_steps; ++t) {
    const double step = static_cast<double>(sample.t0) + first.states[t].t / scene.dt;
    const auto p = track_position_at(*target, step);
    if (!p) continue;
    const Vec2 q = *p - f.origin;
    ex.truth[2 * t] = static_cast<float>(c * q.x() + s * q.y());
    ex.truth[2 * t + 1] = static_cast<float>(-s * q.x() + c * q.y());
    ex.truth_valid[t] = 1;
  }
  if (!ex.truth_valid.back()) return std::nullopt;
  ex.distance.assign(f.num_candidates, 0.0f);
  for (std::size_t n = 0; n < f.num_candidates; ++n) {
    double dist = 0.0;
    for (std::size_t t = 0; t < f.future_steps; ++t) {
      if (!ex.truth_valid[t]) continue;
      const double dx = f.future(n, t, 0) - ex.truth[2 * t], dy = f.future(n, t, 1) - ex.truth[2 * t + 1];
      dist += dx * dx + dy * dy;
    }
    ex.distance[n] = static_cast<float>(dist);
  }
  return ex;
}

std::vector<float> balancing_weights(const std::vector<std::size_t>& group, double power) {
  if (!(power >= 0.0)) throw std::invalid_argument("balancing_weights: power must be at least 0");
  std::map<std::size_t, std::size_t> size;
  for (std::size_t g : group) ++size[g];
  std::vector<double> raw(group.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < group.size(); ++i) sum += raw[i] = std::pow(static_cast<double>(size[group[i]]), -power);
  std::vector<float> out(group.size());
  for (std::size_t i = 0; i < group.size(); ++i) out[i] = static_cast<float>(raw[i] * static_cast<double>(group.size()) / sum);
  return out;
}

std::vector<float> soft_labels(const std::vector<float>& distance, double tau) {
  std::vector<float> psi(distance.size(), 0.0f);
  if (distance.empty()) return psi;
  const float lo = *std::min_element(distance.begin(), distance.end());
  double total = 0.0;
  for (std::size_t i = 0; i < distance.size(); ++i) {
    const double e = std::exp(-(static_cast<double>(distance[i]) - lo) / tau);
    psi[i] = static_cast<float>(e);
    total += e;
  }
  for (float& p : psi) p = static_cast<float>(p / total);
  return psi;
}

std::vector<std::size_t> training_candidates(const std::vector<float>& distance, std::size_t max_candidates,
                                             std::size_t keep_nearest, std::mt19937_64& rng) {
  std::vector<std::size_t> all(distance.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (max_candidates == 0 || distance.size() <= max_candidates) return all;
  std::vector<std::size_t> by_distance = all;
  std::stable_sort(by_distance.begin(), by_distance.end(),
                   [&](std::size_t a, std::size_t b) { return distance[a] < distance[b]; });
  const std::size_t nearest = std::min(keep_nearest, max_candidates);
  std::vector<std::size_t> keep(by_distance.begin(), by_distance.begin() + static_cast<long>(nearest));
  std::vector<std::size_t> rest(by_distance.begin() + static_cast<long>(nearest), by_distance.end());
  // Partial Fisher-Yates: the first (max - nearest) of rest become a uniform draw.
  for (std::size_t i = 0; i + nearest < max_candidates && i < rest.size(); ++i) {
    std::uniform_int_distribution<std::size_t> pick(i, rest.size() - 1);
    std::swap(rest[i], rest[pick(rng)]);
    keep.push_back(rest[i]);
  }
  std::sort(keep.begin(), keep.end());
  return keep;
}

ForecastErrors forecast_errors(const TrainingExample& ex, const std::vector<std::size_t>& chosen, double miss_threshold_m) {
  const SampleFeatures& f = ex.features;
  const std::size_t last = f.future_steps - 1;
  ForecastErrors best{0.0, std::numeric_limits<double>::infinity(), true};
  for (std::size_t n : chosen) {
    double ade = 0.0;
    std::size_t valid = 0;
    for (std::size_t t = 0; t < f.future_steps; ++t) {
      if (!ex.truth_valid[t]) continue;
      ade += std::hypot(f.future(n, t, 0) - ex.truth[2 * t], f.future(n, t, 1) - ex.truth[2 * t + 1]);
      ++valid;
    }
    const double fde = std::hypot(f.future(n, last, 0) - ex.truth[2 * last], f.future(n, last, 1) - ex.truth[2 * last + 1]);
    if (fde < best.fde) best = {valid ? ade / static_cast<double>(valid) : 0.0, fde, fde > miss_threshold_m};
  }
  return best;
}

}  // namespace prime
