// Figure rendering cost on a typical sample: a synthetic scene's map, its candidate set
// (about 500 feasible plus the rejected ones), its reference paths and K = 6 selections,
// at 1024x1024, on a warm PngRenderer (context and shaders made once, as a worker keeps
// them). Counters give the median per figure:
//   build-render/bench/render_bench
// The cold cost (context creation plus the first frame's shader JIT) is printed first, for
// the process's very first renderer, then measured again for fresh renderers.
#include "generator/candidates.h"
#include "pipeline/param_catalog.h"
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "synth/scene_generator.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace {

using namespace prime;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Workload {
  render::Figure figure;
  std::size_t feasible = 0, rejected = 0;
};

const Workload& workload() {
  static const Workload w = [] {
    Workload out;
    const ParamSet params = default_params();
    // The first synthetic scene whose focal sample has at least 400 feasible candidates.
    for (std::uint64_t index = 0; index < 40; ++index) {
      const synth::SynthScene s = synth::generate_scene(7, index);
      const auto selection = select_samples(s.scene, SampleSettings::from(params));
      if (selection.samples.empty()) continue;
      const PredictionSample& sample = selection.samples.front();
      const CandidateSet set = generate_candidates(s.scene, sample, GeneratorSettings::from(params));
      if (set.feasible.size() < 400) continue;
      std::vector<figures::SelectedTrajectory> selected;
      for (std::size_t k = 0; k < 6; ++k) {
        figures::SelectedTrajectory t;
        for (const auto& st : set.feasible[k * set.feasible.size() / 6].states) t.positions.push_back(st.position);
        t.probability = 0.4 / static_cast<double>(k + 1);
        selected.push_back(std::move(t));
      }
      figures::FigureOptions options;
      options.layers = figures::layer_names();
      options.title = s.scene.id;
      out.figure = figures::build_figure(s.scene, sample, &set, selected, options);
      out.feasible = set.feasible.size();
      out.rejected = set.rejected.size();
      return out;
    }
    return out;
  }();
  return w;
}

render::PngRenderer& warm_renderer() {
  static render::PngRenderer r;
  return r;
}

void set_common_counters(benchmark::State& state, const std::vector<double>& times) {
  state.counters["median_ms"] = median(times);
  state.counters["primitives"] = static_cast<double>(workload().figure.primitive_count());
  state.counters["feasible"] = static_cast<double>(workload().feasible);
}

void BM_PngWarm(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  render::PngRenderer& r = warm_renderer();
  r.render_png(workload().figure, level);
  std::vector<double> times;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    const auto png = r.render_png(workload().figure, level);
    times.push_back(ms_since(start));
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  set_common_counters(state, times);
  state.counters["png_kib"] = static_cast<double>(bytes) / 1024.0;
  state.counters["triangles"] = static_cast<double>(r.last_triangle_count());
}
BENCHMARK(BM_PngWarm)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_RgbaWarm(benchmark::State& state) {
  render::PngRenderer& r = warm_renderer();
  r.render_rgba(workload().figure);
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = Clock::now();
    const auto img = r.render_rgba(workload().figure);
    times.push_back(ms_since(start));
    benchmark::DoNotOptimize(img.pixels.data());
  }
  set_common_counters(state, times);
}
BENCHMARK(BM_RgbaWarm)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same figure with 40 more labels (probabilities, captions, legend-like rows): what
// text costs in the PNG back end.
const render::Figure& text_heavy_figure() {
  static const render::Figure f = [] {
    render::Figure out = workload().figure;
    render::Layer& labels = out.layer("labels");
    for (int i = 0; i < 40; ++i) {
      render::TextLabel t;
      t.at = out.view.to_world({20.0 + 23.0 * (i % 4) * 10.0, 60.0 + 22.0 * (i / 4)});
      t.text = "p=0." + std::to_string(10 + 2 * i) + "  minFDE6 " + std::to_string(i) + ".37 m";
      t.size_px = 10.0 + (i % 3) * 2.0;
      labels.primitives.push_back(t);
    }
    return out;
  }();
  return f;
}

void BM_PngWarmText(benchmark::State& state) {
  render::PngRenderer& r = warm_renderer();
  r.render_png(text_heavy_figure());
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = Clock::now();
    const auto png = r.render_png(text_heavy_figure());
    times.push_back(ms_since(start));
    benchmark::DoNotOptimize(png.data());
  }
  set_common_counters(state, times);
  state.counters["labels"] = 40;
}
BENCHMARK(BM_PngWarmText)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_EncodeOnly(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const render::RgbaImage img = warm_renderer().render_rgba(workload().figure);
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = Clock::now();
    const auto png = render::encode_png(img, level);
    times.push_back(ms_since(start));
    benchmark::DoNotOptimize(png.data());
  }
  set_common_counters(state, times);
}
BENCHMARK(BM_EncodeOnly)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond)->MinTime(1.0);

void BM_Svg(benchmark::State& state) {
  std::vector<double> times;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    const std::string svg = render::render_svg(workload().figure);
    times.push_back(ms_since(start));
    bytes = svg.size();
    benchmark::DoNotOptimize(svg.data());
  }
  set_common_counters(state, times);
  state.counters["svg_kib"] = static_cast<double>(bytes) / 1024.0;
}
BENCHMARK(BM_Svg)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// A fresh renderer per iteration: context creation plus the first frame.
void BM_ColdFirstFrame(benchmark::State& state) {
  std::vector<double> times;
  for (auto _ : state) {
    const auto start = Clock::now();
    render::PngRenderer r;
    const auto png = r.render_png(workload().figure);
    times.push_back(ms_since(start));
    benchmark::DoNotOptimize(png.data());
  }
  set_common_counters(state, times);
}
BENCHMARK(BM_ColdFirstFrame)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

int main(int argc, char** argv) {
  const Workload& w = workload();
  if (w.figure.primitive_count() == 0) {
    std::fprintf(stderr, "no synthetic sample with enough candidates\n");
    return 1;
  }
  // The process's very first renderer pays for loading llvmpipe as well.
  const auto start = Clock::now();
  double context_ms = 0.0;
  {
    render::PngRenderer first;
    context_ms = ms_since(start);
    first.render_png(w.figure);
    std::printf("cold: first context %.1f ms, context + first PNG %.1f ms (%s)\n", context_ms, ms_since(start),
                first.description().c_str());
  }
  std::printf("figure: %zu primitives, %zu feasible and %zu rejected candidates\n", w.figure.primitive_count(),
              w.feasible, w.rejected);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
