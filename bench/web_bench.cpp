// The web API on a warm in-process server over loopback: POST /api/predict (computed, and
// answered from the result cache) and GET /api/scenes, as p50/p95 over a bounded loop.
// Targets (issue 8): predict p50 <= 40 ms for a typical sample, scenes <= 5 ms.
#include "evaluator/evaluator.h"  // engine headers before httplib (its <resolv.h> breaks Eigen)
#include "generator/candidates.h"
#include "io/dataset.h"
#include "params/param_spec.h"
#include "pipeline/param_catalog.h"
#include "pipeline/sample_selection.h"
#include "scene/samples.h"

#include "web/compression.h"
#include "web/server.h"

#include <brotli/encode.h>
#include <benchmark/benchmark.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

using nlohmann::json;

struct WarmServer {
  std::unique_ptr<prime::web::Server> server;
  std::thread thread;
  int port = 0;
  std::string scene;

  WarmServer() {
    prime::web::ServerOptions options;
    options.port = 0;
    options.log_requests = false;
    options.workbench.data_root = std::string(PRIME_SOURCE_DIR) + "/samples";
    options.workbench.caches.result_entries = 4096;
    options.workbench.caches.predictions_mb = options.workbench.caches.figures_mb = 4096.0;
    server = std::make_unique<prime::web::Server>(options);
    port = server->bind();
    thread = std::thread([this] { server->run(); });
    httplib::Client client("127.0.0.1", port);
    scene = json::parse(client.Get("/api/scenes?limit=1")->body)["scenes"][0]["id"];
    client.Get("/api/scenes?limit=100");  // every summary computed once: the warm state
  }
  ~WarmServer() {
    server->stop();
    thread.join();
  }
};

WarmServer& warm_server() {
  static WarmServer instance;
  return instance;
}

void report_percentiles(benchmark::State& state, std::vector<double>& ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p95_ms"] = ms[std::min(ms.size() - 1, ms.size() * 95 / 100)];
}

template <typename Fn>
double timed_ms(Fn&& fn) {
  const auto start = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Each iteration moves the speed limit by a micro-step: a new cache key, the same work.
void BM_PredictComputed(benchmark::State& state) {
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  client.set_tcp_nodelay(true);
  std::vector<double> ms;
  std::size_t i = 0, bytes = 0, feasible = 0;
  for (auto _ : state) {
    const json body{{"scene", warm.scene}, {"params", {{"constraints.max_speed", 33.0 - 1e-6 * static_cast<double>(++i)}}}};
    ms.push_back(timed_ms([&] {
      const auto res = client.Post("/api/predict", body.dump(), "application/json");
      if (!res || res->status != 200) state.SkipWithError("predict failed");
      else bytes = res->body.size();
    }));
    if (i == 1) feasible = json::parse(client.Post("/api/predict", body.dump(), "application/json")->body)["counts"]["feasible"];
  }
  report_percentiles(state, ms);
  state.counters["response_kB"] = static_cast<double>(bytes) / 1e3;
  state.counters["feasible"] = static_cast<double>(feasible);
}
BENCHMARK(BM_PredictComputed)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PredictComputedNoStates(benchmark::State& state) {
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  client.set_tcp_nodelay(true);
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    const json body{{"scene", warm.scene}, {"states", "none"},
                    {"params", {{"constraints.max_speed", 32.0 - 1e-6 * static_cast<double>(++i)}}}};
    ms.push_back(timed_ms([&] {
      const auto res = client.Post("/api/predict", body.dump(), "application/json");
      if (!res || res->status != 200) state.SkipWithError("predict failed");
    }));
  }
  report_percentiles(state, ms);
}
BENCHMARK(BM_PredictComputedNoStates)->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PredictCached(benchmark::State& state) {
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  client.set_tcp_nodelay(true);
  const std::string body = json{{"scene", warm.scene}}.dump();
  client.Post("/api/predict", body, "application/json");
  std::vector<double> ms;
  for (auto _ : state) ms.push_back(timed_ms([&] { client.Post("/api/predict", body, "application/json"); }));
  report_percentiles(state, ms);
}
BENCHMARK(BM_PredictCached)->Iterations(200)->Unit(benchmark::kMillisecond)->UseRealTime();

// A cached predict as each kind of client receives it: bytes on the wire and time to the last
// byte, with the encoding the server chose (issue 16: Chromium always offers br).
void BM_PredictCachedEncoded(benchmark::State& state) {
  static const char* const accepts[] = {"identity", "gzip", "gzip, deflate, br, zstd"};
  const char* accept = accepts[state.range(0)];
  state.SetLabel(accept);
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  client.set_tcp_nodelay(true);
  client.set_decompress(false);
  const std::string body = json{{"scene", warm.scene}}.dump();
  const httplib::Headers headers{{"Accept-Encoding", accept}};
  client.Post("/api/predict", headers, body, "application/json");
  std::vector<double> ms;
  std::size_t bytes = 0;
  for (auto _ : state) ms.push_back(timed_ms([&] {
    const auto res = client.Post("/api/predict", headers, body, "application/json");
    if (!res || res->status != 200) state.SkipWithError("predict failed");
    else bytes = res->body.size();
  }));
  report_percentiles(state, ms);
  state.counters["wire_kB"] = static_cast<double>(bytes) / 1e3;
}
BENCHMARK(BM_PredictCachedEncoded)->DenseRange(0, 2)->Iterations(40)->Unit(benchmark::kMillisecond)->UseRealTime();

// The policy of web/compression.h against the baseline it replaced, on the same default
// predict reply in the same run: httplib's own Brotli at quality 11.
void BM_CompressPredictReply(benchmark::State& state) {
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  const std::string reply = client.Post("/api/predict", json{{"scene", warm.scene}}.dump(), "application/json")->body;
  const bool baseline = state.range(0) == 0;
  state.SetLabel(baseline ? "brotli q11 (httplib default, before)" : "web/compression.h policy (after)");
  std::size_t bytes = 0;
  std::vector<double> ms;
  for (auto _ : state) ms.push_back(timed_ms([&] {
    if (baseline) {
      std::string out(BrotliEncoderMaxCompressedSize(reply.size()), '\0');
      std::size_t size = out.size();
      BrotliEncoderCompress(11, BROTLI_DEFAULT_WINDOW, BROTLI_MODE_TEXT, reply.size(),
                            reinterpret_cast<const std::uint8_t*>(reply.data()), &size,
                            reinterpret_cast<std::uint8_t*>(out.data()));
      bytes = size;
    } else {
      bytes = prime::web::compress(reply, prime::web::ContentEncoding::Brotli).size();
    }
  }));
  report_percentiles(state, ms);
  state.counters["reply_kB"] = static_cast<double>(reply.size()) / 1e3;
  state.counters["wire_kB"] = static_cast<double>(bytes) / 1e3;
}
BENCHMARK(BM_CompressPredictReply)->DenseRange(0, 1)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Scenes(benchmark::State& state) {
  auto& warm = warm_server();
  httplib::Client client("127.0.0.1", warm.port);
  client.set_tcp_nodelay(true);
  std::vector<double> ms;
  for (auto _ : state) ms.push_back(timed_ms([&] {
    const auto res = client.Get("/api/scenes?offset=0&limit=20");
    if (!res || res->status != 200) state.SkipWithError("scenes failed");
  }));
  report_percentiles(state, ms);
}
BENCHMARK(BM_Scenes)->Iterations(500)->Unit(benchmark::kMillisecond)->UseRealTime();

// Playback's evaluator cost: the features and scores of kPlaybackSteps consecutive t0 of one
// target (what the page fetches ahead while playing), scored one forward pass per step
// (arg 0, what a predict request does) or all in one padded pass (arg 1). CPU time per
// step is the figure that holds on a loaded machine.
constexpr std::size_t kPlaybackSteps = 6;
void BM_PlaybackScoring(benchmark::State& state) {
  static const prime::Evaluator model = prime::Evaluator::load(std::string(PRIME_SOURCE_DIR) + "/samples/model/prime.pt");
  const auto index = prime::io::index_dataset(std::string(PRIME_SOURCE_DIR) + "/samples");
  const prime::Scene scene = prime::pipeline::load_sample_scene(index.scenes.front());
  const prime::ParamSet params = prime::default_params();
  const auto selection = prime::select_samples(scene, prime::SampleSettings::from(params));
  std::vector<prime::PredictionSample> samples;
  const prime::PredictionSample& first = selection.samples.front();
  for (std::size_t k = 0; k < kPlaybackSteps; ++k)
    samples.push_back(prime::pipeline::resolve_sample(scene, prime::SampleSettings::from(params), first.target_id, first.t0 + k));
  std::vector<prime::CandidateSet> sets;
  std::vector<prime::SampleFeatures> features;
  for (const auto& s : samples) {
    sets.push_back(prime::generate_candidates(scene, s, prime::GeneratorSettings::from(params)));
    features.push_back(prime::build_features(scene, s, sets.back(), model.settings()));
  }
  std::vector<const prime::SampleFeatures*> batch;
  for (const auto& f : features) batch.push_back(&f);
  const bool batched = state.range(0) == 1;
  state.SetLabel(batched ? "one forward for all steps" : "one forward per step");
  for (auto _ : state) {
    if (batched) benchmark::DoNotOptimize(model.score_batch(batch));
    else
      for (const auto* f : batch) benchmark::DoNotOptimize(model.score(*f));
  }
  state.counters["steps"] = static_cast<double>(batch.size());
  state.counters["candidates_per_step"] = static_cast<double>(features.front().num_candidates);
}
BENCHMARK(BM_PlaybackScoring)->DenseRange(0, 1)->Iterations(10)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
