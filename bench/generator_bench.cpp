// Candidates per millisecond of PRIME's generator on one thread, every check included, on
// the real samples of ../shared/data (Argoverse 1 setting), against the implementation of
// commit 9f89100 (bench/legacy_generator.cpp) on the same samples in the same run; prints
// the medians and their ratios at the end:
//   build/bench/generator_bench
#include "generator/candidates.h"
#include "io/dataset.h"
#include "legacy_generator.h"
#include "pipeline/param_catalog.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>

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
      try {
        out.scenes.push_back(io::load_scene(entry));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "generator_bench: skipping %s\n", e.what());
        continue;
      }
      const auto selection = select_samples(out.scenes.back(), settings);
      // A spread of samples from every scene, at most 20 each.
      for (std::size_t i = 0; i < selection.samples.size() && i < 20; ++i)
        out.samples.emplace_back(out.scenes.size() - 1, selection.samples[i]);
    }
    return out;
  }();
  return w;
}

template <typename Generate>
void run(benchmark::State& state, Generate generate) {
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
    const CandidateSet set = generate(w.scenes[scene], sample, settings);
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

void BM_GenerateCandidates(benchmark::State& state) { run(state, generate_candidates); }
void BM_LegacyGenerator(benchmark::State& state) { run(state, legacy::legacy_generate_candidates); }
// The same, then one state of every candidate read: the states are made per path on first
// read (candidates.h), so this is what a caller pays that reads them all, as the evaluator's
// features and the JSON views do.
void BM_GenerateAndReadStates(benchmark::State& state) {
  run(state, [](const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
    CandidateSet set = generate_candidates(scene, sample, settings);
    double sum = 0.0;
    for (const auto* group : {&set.feasible, &set.rejected})
      for (const Candidate& c : *group) sum += c.states.back().position.x();
    benchmark::DoNotOptimize(sum);
    return set;
  });
}
// Interleaved repetitions, so both see the same machine load; medians reported.
BENCHMARK(BM_LegacyGenerator)->Unit(benchmark::kMillisecond)->MinTime(1.0)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_GenerateCandidates)->Unit(benchmark::kMillisecond)->MinTime(1.0)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_GenerateAndReadStates)->Unit(benchmark::kMillisecond)->MinTime(1.0)->Repetitions(5)->ReportAggregatesOnly(true);

// Console output as usual, plus the medians' ratio at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.aggregate_name == "median" && r.counters.count("candidates_per_ms"))
        medians_[r.run_name.function_name] = r.counters.at("candidates_per_ms");
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratio() const {
    const auto now = medians_.find("BM_GenerateCandidates"), old = medians_.find("BM_LegacyGenerator");
    if (now == medians_.end() || old == medians_.end() || old->second <= 0) return;
    std::printf("candidates per ms (median of 5): now %.0f, 9f89100 %.0f, ratio %.2f\n", now->second, old->second,
                now->second / old->second);
    if (const auto read = medians_.find("BM_GenerateAndReadStates"); read != medians_.end())
      std::printf("with every candidate's states read: %.0f, ratio %.2f\n", read->second, read->second / old->second);
  }

 private:
  std::map<std::string, double> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratio();
  benchmark::Shutdown();
  return 0;
}
