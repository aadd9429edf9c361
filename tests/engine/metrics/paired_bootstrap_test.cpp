#include "metrics/paired_bootstrap.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace prime {
namespace {

TEST(PairedBootstrap, TwoEqualModelsDifferByExactlyNothing) {
  const std::vector<double> a{1, 0, 0, 1, 0};
  const PairedDifference d = paired_bootstrap(a, a, {0, 0, 1, 2, 2});
  EXPECT_EQ(d.mean, 0.0);
  EXPECT_EQ(d.low, 0.0);
  EXPECT_EQ(d.high, 0.0);
  EXPECT_EQ(d.samples, 5u);
  EXPECT_EQ(d.clusters, 3u);
}

// Two clusters of one sample: a misses where b does not in one of them. The mean difference
// is 1/2; a resample holds that cluster twice (1), once (1/2) or not at all (0), each of the
// outer two with probability 1/4, so the 95 % interval is [0, 1].
TEST(PairedBootstrap, TheHandComputedCaseOfTwoClusters) {
  const PairedDifference d = paired_bootstrap({1, 0}, {0, 0}, {7, 3}, 4000, 0.95, 5);
  EXPECT_DOUBLE_EQ(d.mean, 0.5);
  EXPECT_DOUBLE_EQ(d.low, 0.0);
  EXPECT_DOUBLE_EQ(d.high, 1.0);
}

// Ten targets of ten windows each, the windows of a target all alike (as overlapping windows
// of one car are): the interval is that of ten samples (about +-0.3 around 0.5), not of a
// hundred (about +-0.1).
TEST(PairedBootstrap, CorrelatedWindowsWidenTheIntervalToTheirTargetsCount) {
  std::vector<double> a, b;
  std::vector<std::size_t> target;
  for (std::size_t t = 0; t < 10; ++t)
    for (int w = 0; w < 10; ++w) {
      a.push_back(t % 2 == 0 ? 1.0 : 0.0);
      b.push_back(0.0);
      target.push_back(t);
    }
  const PairedDifference by_target = paired_bootstrap(a, b, target);
  std::vector<std::size_t> by_window(a.size());
  for (std::size_t i = 0; i < by_window.size(); ++i) by_window[i] = i;
  const PairedDifference independent = paired_bootstrap(a, b, by_window);
  EXPECT_DOUBLE_EQ(by_target.mean, 0.5);
  EXPECT_DOUBLE_EQ(independent.mean, 0.5);
  EXPECT_GT(by_target.high - by_target.low, 0.45);
  EXPECT_LT(independent.high - independent.low, 0.25);
  EXPECT_LE(by_target.low, 0.5);
  EXPECT_GE(by_target.high, 0.5);
}

TEST(PairedBootstrap, IsDeterministicForASeed) {
  const std::vector<double> a{0.3, 1.2, 2.0, 0.1}, b{0.5, 1.0, 1.0, 0.2};
  const std::vector<std::size_t> c{0, 1, 2, 3};
  const PairedDifference x = paired_bootstrap(a, b, c, 500, 0.9, 11), y = paired_bootstrap(a, b, c, 500, 0.9, 11);
  EXPECT_EQ(x.low, y.low);
  EXPECT_EQ(x.high, y.high);
}

TEST(PairedBootstrap, MismatchedOrEmptyInputsAreRejected) {
  EXPECT_THROW(paired_bootstrap({1, 2}, {1}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(paired_bootstrap({}, {}, {}), std::invalid_argument);
  EXPECT_THROW(paired_bootstrap({1}, {1}, {0}, 0), std::invalid_argument);
  EXPECT_THROW(paired_bootstrap({1}, {1}, {0}, 10, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace prime
