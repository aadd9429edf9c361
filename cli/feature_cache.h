#pragma once
// The training run's cache of each sample's candidate set and features. In memory, every
// epoch reuses them (only subsampling and augmentation are redrawn), within a stated
// budget (--cache-mb). On disk (--feature-cache DIR), one file per key: the data (every
// scene file's path, size and modification time), every tunable that shapes a sample's
// candidates or features, and the code (this executable's size and modification time), so
// a resumed run, a rerun with other training tunables, or the other ranks of a
// data-parallel run skip the generator; any change to data, tunables or code misses.
#include "evaluator/training_example.h"
#include "io/dataset.h"
#include "params/param_spec.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace prime::cli {

// Bytes an example holds in memory (its arrays and strings), for the cache budget.
std::size_t example_bytes(const TrainingExample& example);

// What a feature pass gives, as the cache stores it.
struct CachedPass {
  std::vector<TrainingExample> examples;
  std::map<std::string, std::size_t> counts;  // "real.scenes", "synthetic.samples", ... as the run counts them
};

// The key of a feature pass over these scenes with these tunables (names not starting with
// one of ignored_prefixes count), as hex text.
std::string feature_cache_key(const std::vector<io::SceneEntry>& scenes, const ParamSet& params,
                              const std::vector<std::string>& ignored_prefixes);

// DIR/features-<key>.bin; nothing when it is absent, of another key, or damaged (the
// reason goes to `why`, and the caller recomputes).
std::optional<CachedPass> read_feature_cache(const std::string& dir, const std::string& key, std::string& why);
// Written beside and renamed, so an interrupted write never leaves a half file. Throws
// std::runtime_error when it cannot be written.
void write_feature_cache(const std::string& dir, const std::string& key, const CachedPass& pass);
std::string feature_cache_path(const std::string& dir, const std::string& key);

}  // namespace prime::cli
