// Candidates per millisecond of PRIME's generator on one thread, every check included, on
// the real samples of ../shared/data (Argoverse 1 setting). Reports the phases apart:
//   build/bench/generator_bench
#include "generator/candidates.h"
#include "io/dataset.h"
#include "params/catalog.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

using namespace prime;

struct Workload {
  std::vector<Scene> scenes;
  std::vector<std::pair<std::size_t, PredictionSample>> samples;  // (scene index, sample)
};

const Workload& workload() {
  static const Workload w = [] {
    Workload out;
    const auto root = std::filesystem::path(PRIME_SOURCE_DIR) / ".." / "shared" / "data";
    if (!std::filesystem::is_directory(root)) return out;
    const SampleSettings settings = SampleSettings::from(default_params());
    for (const auto& entry : io::index_dataset(root.string()).scenes) {
      out.scenes.push_back(io::load_scene(entry));
      const auto selection = select_samples(out.scenes.back(), settings);
      // A spread of samples from every scene, at most 20 each.
      for (std::size_t i = 0; i < selection.samples.size() && i < 20; ++i)
        out.samples.emplace_back(out.scenes.size() - 1, selection.samples[i]);
    }
    return out;
  }();
  return w;
}

void BM_GenerateCandidates(benchmark::State& state) {
  const Workload& w = workload();
  if (w.samples.empty()) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const GeneratorSettings settings = GeneratorSettings::from(default_params());
  std::size_t i = 0, candidates = 0;
  double paths_ms = 0, sampling_ms = 0;
  for (auto _ : state) {
    const auto& [scene, sample] = w.samples[i++ % w.samples.size()];
    const CandidateSet set = generate_candidates(w.scenes[scene], sample, settings);
    candidates += set.total_candidates();
    paths_ms += set.timing.paths_ms;
    sampling_ms += set.timing.sampling_ms;
    benchmark::DoNotOptimize(set.feasible.data());
  }
  state.counters["candidates_per_ms"] =
      benchmark::Counter(static_cast<double>(candidates) / 1000.0, benchmark::Counter::kIsRate);
  state.counters["paths_share"] = paths_ms / (paths_ms + sampling_ms);
  state.counters["samples"] = static_cast<double>(w.samples.size());
}
BENCHMARK(BM_GenerateCandidates)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
