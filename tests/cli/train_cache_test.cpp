// The training run's feature cache: `prime train --feature-cache DIR` stores each sample's
// candidate set and features keyed by data, tunables and executable; a rerun with the same
// key reads them instead of running the generator and trains to the same weights; a tunable
// that shapes the candidates misses; a damaged file is recomputed, not trusted; and the
// in-memory budget --cache-mb stops a run that would pass it, saying so. Tiny network on the
// committed synthetic scenes: seconds.
#include "cli_runner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

const std::string kSamples = std::string(PRIME_SOURCE_DIR) + "/samples/scenes";

std::string train_command(const fs::path& out, const fs::path& cache, const std::string& extra = "") {
  return "train --data " + kSamples + " --out " + out.string() + " --feature-cache " + cache.string() +
         " --epochs 1 --threads 1 --quiet --param sample.official_targets=0 --param sample.stride_s=8"
         " --param model.hidden=16 --param model.conv_channels=8 --param model.mlp_hidden=32"
         " --param train.max_candidates=16 --param train.keep_nearest=4 --param train.batch=4 " + extra;
}

std::string header_field(const fs::path& file, const std::string& name) {
  const std::string bytes = prime::testing::read_file(file);
  const auto first = bytes.find('\n');
  const std::string header = bytes.substr(first + 1, bytes.find('\n', first + 1) - first - 1);
  const auto at = header.find("\"" + name + "\":");
  if (at == std::string::npos) return "";
  const auto from = at + name.size() + 3;
  return header.substr(from, header.find_first_of(",}", from) - from);
}

std::vector<fs::path> cache_files(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

TEST(PrimeTrainCache, ARerunReadsTheCachedFeaturesAndTrainsToTheSameWeights) {
  const fs::path dir = scratch_dir("train_cache_rerun");
  const fs::path cache = dir / "cache";
  const auto first = run_prime(train_command(dir / "a.pt", cache));
  ASSERT_EQ(first.status, 0) << first.err;
  EXPECT_EQ(first.err.find("from " + cache.string()), std::string::npos) << first.err;
  ASSERT_EQ(cache_files(cache).size(), 1u);

  const auto second = run_prime(train_command(dir / "b.pt", cache));
  ASSERT_EQ(second.status, 0) << second.err;
  EXPECT_NE(second.err.find("samples from " + cache.string()), std::string::npos) << second.err;
  const std::string weights = header_field(dir / "a.pt", "payload_fnv1a");
  ASSERT_FALSE(weights.empty());
  EXPECT_EQ(header_field(dir / "b.pt", "payload_fnv1a"), weights);
  // The log states what the cache held, in MB, and that it was read.
  const std::string log = prime::testing::read_file(dir / "training_log.json");
  EXPECT_NE(log.find("\"hit\": true"), std::string::npos) << log;
  EXPECT_NE(log.find("\"mb\":"), std::string::npos) << log;
  // Every epoch's rates per CPU second of a rank, the training step's and end to end's.
  EXPECT_NE(log.find("\"train_samples_per_cpu_s\":"), std::string::npos) << log;
  EXPECT_NE(log.find("\"end_to_end_samples_per_cpu_s\":"), std::string::npos) << log;

  // A generator tunable is part of the key: another file, computed afresh.
  const auto other = run_prime(train_command(dir / "c.pt", cache, "--param sampling.dt=0.2"));
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_EQ(other.err.find("samples from " + cache.string()), std::string::npos) << other.err;
  EXPECT_EQ(cache_files(cache).size(), 2u);
}

TEST(PrimeTrainCache, ADamagedCacheFileIsComputedAgainNotTrusted) {
  const fs::path dir = scratch_dir("train_cache_damaged");
  const fs::path cache = dir / "cache";
  ASSERT_EQ(run_prime(train_command(dir / "a.pt", cache)).status, 0);
  const auto files = cache_files(cache);
  ASSERT_EQ(files.size(), 1u);
  const std::string bytes = prime::testing::read_file(files[0]);
  prime::testing::write_file(files[0], bytes.substr(0, bytes.size() / 3));
  const auto rerun = run_prime(train_command(dir / "b.pt", cache));
  ASSERT_EQ(rerun.status, 0) << rerun.err;
  EXPECT_NE(rerun.err.find("truncated"), std::string::npos) << rerun.err;
  EXPECT_NE(rerun.err.find("computing the features again"), std::string::npos) << rerun.err;
  EXPECT_EQ(header_field(dir / "b.pt", "payload_fnv1a"), header_field(dir / "a.pt", "payload_fnv1a"));
}

TEST(PrimeTrainCache, ARunThatWouldPassItsMemoryBudgetStopsSayingSo) {
  const fs::path dir = scratch_dir("train_cache_budget");
  const auto run = run_prime(train_command(dir / "a.pt", dir / "cache", "--cache-mb 1"));
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.err.find("--cache-mb 1"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "a.pt"));
}

}  // namespace
