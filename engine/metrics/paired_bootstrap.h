#pragma once
// Whether two models differ on the same samples by more than the samples can tell: the mean
// of the per-sample differences with a percentile interval from a cluster bootstrap. Samples
// cut from one target's overlapping windows are not independent, so whole clusters (a target
// in its scene) are resampled, never single windows; resampling windows would give intervals
// as narrow as if every window were a new car.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace prime {

struct PairedDifference {
  double mean = 0.0;  // mean of a_i - b_i over every sample
  double low = 0.0, high = 0.0;  // the central `level` interval of the resampled means
  std::size_t samples = 0, clusters = 0;
};

// a, b: one metric per sample for two models (a miss as 0 or 1, a distance in metres);
// cluster: each sample's cluster id (any numbering). A resample draws as many clusters as
// there are, with replacement, and takes the mean difference over all their samples.
// Deterministic for a seed. Throws std::invalid_argument when the sizes differ, there is no
// sample, resamples is 0 or level is not in (0, 1).
PairedDifference paired_bootstrap(const std::vector<double>& a, const std::vector<double>& b,
                                  const std::vector<std::size_t>& cluster, std::size_t resamples = 2000,
                                  double level = 0.95, std::uint64_t seed = 1);

}  // namespace prime
