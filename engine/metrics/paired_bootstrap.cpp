#include "metrics/paired_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace prime {

PairedDifference paired_bootstrap(const std::vector<double>& a, const std::vector<double>& b,
                                  const std::vector<std::size_t>& cluster, std::size_t resamples, double level,
                                  std::uint64_t seed) {
  if (a.size() != b.size() || a.size() != cluster.size())
    throw std::invalid_argument("paired_bootstrap: " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                " values for " + std::to_string(cluster.size()) + " cluster ids");
  if (a.empty()) throw std::invalid_argument("paired_bootstrap: no sample");
  if (resamples == 0) throw std::invalid_argument("paired_bootstrap: resamples must be at least 1");
  if (!(level > 0.0 && level < 1.0)) throw std::invalid_argument("paired_bootstrap: level must be in (0, 1)");
  // Per cluster: the sum of its differences and its size.
  std::map<std::size_t, std::pair<double, double>> by_id;
  double total = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    auto& [sum, count] = by_id[cluster[i]];
    sum += d;
    count += 1.0;
    total += d;
  }
  std::vector<std::pair<double, double>> clusters;
  clusters.reserve(by_id.size());
  for (const auto& [id, sc] : by_id) clusters.push_back(sc);
  PairedDifference out;
  out.samples = a.size();
  out.clusters = clusters.size();
  out.mean = total / static_cast<double>(a.size());
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, clusters.size() - 1);
  std::vector<double> means(resamples);
  for (double& m : means) {
    double sum = 0.0, count = 0.0;
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      const auto& [s, n] = clusters[pick(rng)];
      sum += s;
      count += n;
    }
    m = sum / count;
  }
  std::sort(means.begin(), means.end());
  const double tail = (1.0 - level) / 2.0;
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(resamples - 1);
    return means[static_cast<std::size_t>(std::lround(pos))];
  };
  out.low = at(tail);
  out.high = at(1.0 - tail);
  return out;
}

}  // namespace prime
