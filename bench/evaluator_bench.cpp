// Speed of the learned evaluator: inference per scene (about 500 candidates) on 1 and 2
// threads, training samples per second, and the achieved fraction of this machine's sgemm
// rate (torch::mm measured in the same program), from the network's counted FLOPs.
#include "evaluator/evaluator.h"
#include "evaluator/torch_network.h"
#include "evaluator/trainer.h"
#include "evaluator/training_example.h"
#include "generator/candidates.h"
#include "io/dataset.h"
#include "pipeline/param_catalog.h"

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <time.h>

namespace {

using namespace prime;

struct BenchData {
  std::vector<TrainingExample> examples;
  std::size_t scene_example = 0;  // the one whose candidate count is nearest 500
  // What rebuilding an example takes (the uncached epoch): its scene and sample.
  std::vector<Scene> scenes;
  std::vector<std::pair<std::size_t, PredictionSample>> sources;  // [example] -> (scene, sample)
};

const BenchData& bench_data() {
  static const BenchData data = [] {
    BenchData d;
    const ParamSet params = default_params();
    const io::DatasetIndex index = io::index_dataset(std::string(PRIME_SOURCE_DIR) + "/samples/scenes");
    for (const auto& entry : index.scenes) {
      d.scenes.push_back(io::load_scene(entry));
      const Scene& scene = d.scenes.back();
      for (const auto& sample : select_samples(scene, SampleSettings::from(params)).samples) {
        const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
        if (auto ex = make_training_example(scene, sample, set, ModelSettings{})) {
          d.examples.push_back(std::move(*ex));
          d.sources.emplace_back(d.scenes.size() - 1, sample);
        }
      }
    }
    for (std::size_t i = 0; i < d.examples.size(); ++i) {
      const auto gap = [](std::size_t n) { return std::abs(static_cast<long>(n) - 500); };
      if (gap(d.examples[i].features.num_candidates) < gap(d.examples[d.scene_example].features.num_candidates))
        d.scene_example = i;
    }
    return d;
  }();
  return data;
}

// This process's CPU time (every thread): on a shared machine, rates per CPU second are
// what can be compared between runs; wall-clock rates follow the load.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct SgemmRate {
  double per_s = 0.0, per_cpu_s = 0.0;  // FLOP per wall-clock second, per CPU second
};

// sgemm rate of torch::mm on 1024 x 1024 matrices at the current thread count.
SgemmRate sgemm_rates() {
  const auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  torch::mm(a, b);
  const int reps = 20;
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = process_cpu_seconds();
  for (int i = 0; i < reps; ++i) torch::mm(a, b);
  const double cpu = process_cpu_seconds() - cpu_start;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double flops = 2.0 * 1024.0 * 1024.0 * 1024.0 * reps;
  return {flops / s, flops / cpu};
}
double sgemm_rate() { return sgemm_rates().per_s; }

void BM_Sgemm(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  for (auto _ : state) benchmark::DoNotOptimize(torch::mm(a, b));
  state.counters["GFLOPS"] = benchmark::Counter(2.0 * 1024 * 1024 * 1024 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Sgemm)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EvaluatorInference(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const BenchData& d = bench_data();
  const SampleFeatures& f = d.examples[d.scene_example].features;
  const Evaluator model(ModelSettings{}, 1);
  model.score(f);
  for (auto _ : state) benchmark::DoNotOptimize(model.score(f));
  const double flops = net::forward_flops(model.settings(), f.num_paths, f.num_agents, f.num_candidates, f.history_steps,
                                          f.future_steps);
  state.counters["candidates"] = static_cast<double>(f.num_candidates);
  state.counters["paths"] = static_cast<double>(f.num_paths);
  state.counters["agents"] = static_cast<double>(f.num_agents);
  state.counters["GFLOP_per_scene"] = flops * 1e-9;
  state.counters["GFLOPS"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  const double rate = sgemm_rate();
  state.counters["sgemm_GFLOPS"] = rate * 1e-9;
  // Filled in after the timing loop: achieved FLOP/s over the sgemm rate.
  state.counters["fraction_of_sgemm"] = benchmark::Counter(flops / rate, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EvaluatorInference)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

// Useful FLOPs of one training step over these samples: forward and backward (about twice
// the forward) of each sample alone at its subsampled candidate count, padding not counted.
double training_flops(const std::vector<TrainingExample>& samples, const TrainSettings& t) {
  double flops = 0.0;
  for (const auto& ex : samples) {
    const SampleFeatures& f = ex.features;
    const std::size_t n = t.max_candidates == 0 ? f.num_candidates : std::min(f.num_candidates, t.max_candidates);
    flops += 3.0 * net::forward_flops(ModelSettings{}, f.num_paths, f.num_agents, n, f.history_steps, f.future_steps);
  }
  return flops;
}

// The network's training step alone: one epoch over 64 samples with the default training
// settings (batch 64 by gradient accumulation over micro-batches of 8, at most 128
// candidates per sample, augmentation on), features cached. fraction_of_sgemm: its useful
// FLOP/s over torch::mm's rate at the same thread count, measured in the same run.
void BM_EvaluatorTraining(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const BenchData& d = bench_data();
  std::vector<TrainingExample> batch;
  for (std::size_t i = 0; batch.size() < 64; ++i) batch.push_back(d.examples[i % d.examples.size()]);
  Evaluator model(ModelSettings{}, 1);
  Trainer trainer(model, TrainSettings{});
  std::size_t epoch = 0;
  double real_share = 0.0, cpu_seconds = 0.0;
  for (auto _ : state) {
    const EpochStats stats = trainer.train_epoch(batch, epoch++);
    cpu_seconds += stats.cpu_seconds;
    real_share = static_cast<double>(stats.tracks_real) / static_cast<double>(std::max<std::size_t>(1, stats.tracks_encoded));
  }
  const double flops = training_flops(batch, TrainSettings{});
  const SgemmRate rate = sgemm_rates();
  const double iterations = static_cast<double>(state.iterations());
  state.counters["samples_per_s"] = benchmark::Counter(64.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GFLOPS"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["sgemm_GFLOPS"] = rate.per_s * 1e-9;
  state.counters["fraction_of_sgemm"] = benchmark::Counter(flops / rate.per_s, benchmark::Counter::kIsIterationInvariantRate);
  // The same per CPU second (the step's and sgemm's), which a loaded machine leaves comparable.
  state.counters["samples_per_cpu_s"] = cpu_seconds > 0 ? 64.0 * iterations / cpu_seconds : 0.0;
  state.counters["fraction_of_sgemm_per_cpu_s"] = cpu_seconds > 0 ? flops * iterations / cpu_seconds / rate.per_cpu_s : 0.0;
  state.counters["tracks_real_share"] = real_share;
}
BENCHMARK(BM_EvaluatorTraining)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// The training run's whole epoch (what `prime train` does per epoch once the features are
// cached): the network's training step over 64 samples as above, then validation of 16
// held-out samples scoring every candidate, then the checkpoint file. samples_per_s is the
// end-to-end figure of the training log (end_to_end_samples_per_s), to set beside
// BM_EvaluatorTraining's network-only one; network_share is the fraction of the epoch the
// training step takes. Each iteration also rebuilds the 80 samples' candidate sets and
// features (generator + features, what an epoch without the cache would add), timed apart:
// uncached_samples_per_s and cached_speedup are that same-run comparison.
void BM_TrainingRunEpoch(benchmark::State& state) {
  torch::set_num_threads(static_cast<int>(state.range(0)));
  const BenchData& d = bench_data();
  std::vector<TrainingExample> train, val;
  for (std::size_t i = 0; train.size() < 64; ++i) train.push_back(d.examples[i % d.examples.size()]);
  for (std::size_t i = 0; val.size() < 16; ++i) val.push_back(d.examples[(d.examples.size() - 1 - i) % d.examples.size()]);
  Evaluator model(ModelSettings{}, 1);
  Trainer trainer(model, TrainSettings{});
  const std::string checkpoint = (std::filesystem::temp_directory_path() / "evaluator_bench.checkpoint").string();
  std::size_t epoch = 0;
  double network_seconds = 0.0, total_seconds = 0.0, rebuild_seconds = 0.0, total_cpu_seconds = 0.0;
  const ParamSet params = default_params();
  const GeneratorSettings generator = GeneratorSettings::from(params);
  for (auto _ : state) {
    const auto rebuild_start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < train.size() + val.size(); ++i) {
      const auto& [scene, sample] = d.sources[i % d.sources.size()];
      const CandidateSet set = generate_candidates(d.scenes[scene], sample, generator);
      benchmark::DoNotOptimize(make_training_example(d.scenes[scene], sample, set, ModelSettings{}));
    }
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    const EpochStats stats = trainer.train_epoch(train, epoch);
    benchmark::DoNotOptimize(trainer.validate(val, PredictSettings{}, 2.0));
    trainer.save_checkpoint(checkpoint, ++epoch, "{}");
    const auto end = std::chrono::steady_clock::now();
    total_cpu_seconds += process_cpu_seconds() - cpu_start;
    network_seconds += stats.seconds;
    total_seconds += std::chrono::duration<double>(end - start).count();
    rebuild_seconds += std::chrono::duration<double>(start - rebuild_start).count();
    state.SetIterationTime(std::chrono::duration<double>(end - start).count());
  }
  std::filesystem::remove(checkpoint);
  const double iterations = static_cast<double>(state.iterations());
  state.counters["samples_per_s"] = benchmark::Counter(64.0, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["samples_per_cpu_s"] = total_cpu_seconds > 0 ? 64.0 * iterations / total_cpu_seconds : 0.0;
  state.counters["network_share"] = total_seconds > 0 ? network_seconds / total_seconds : 0.0;
  state.counters["uncached_samples_per_s"] = 64.0 * iterations / (total_seconds + rebuild_seconds);
  state.counters["cached_speedup"] = (total_seconds + rebuild_seconds) / total_seconds;
}
BENCHMARK(BM_TrainingRunEpoch)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kSecond)->UseManualTime()->Iterations(2);

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
