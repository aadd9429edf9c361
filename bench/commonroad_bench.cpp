// CommonRoad read time on the real scenarios of ../shared/data (NGSIM and German recordings):
// the whole reader (XML through pugixml, lanelet network, obstacles), against pugixml's
// parse alone as the baseline in the same run, so the ratio shows what the reader adds.
//   build/bench/commonroad_bench [--benchmark_filter=...]
#include "io/commonroad.h"

#include <benchmark/benchmark.h>
#include <pugixml.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct ScenarioText {
  std::string path;
  std::string text;
};

// Every CommonRoad file of the shared data set, read into memory once.
const std::vector<ScenarioText>& scenarios() {
  static const std::vector<ScenarioText> files = [] {
    std::vector<ScenarioText> out;
    const fs::path root = fs::path(PRIME_SOURCE_DIR) / ".." / "shared" / "data" / "commonroad";
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (it->path().extension() != ".xml") continue;
      std::ifstream in(it->path(), std::ios::binary);
      std::ostringstream buffer;
      buffer << in.rdbuf();
      out.push_back({it->path().string(), buffer.str()});
    }
    return out;
  }();
  return files;
}

std::size_t total_bytes() {
  std::size_t bytes = 0;
  for (const auto& s : scenarios()) bytes += s.text.size();
  return bytes;
}

// One pass over every file; files the reader rejects (DEU_A9-3_1_T-1) count as read.
void BM_CommonRoadRead(benchmark::State& state) {
  if (scenarios().empty()) {
    state.SkipWithError("../shared/data/commonroad not found");
    return;
  }
  for (auto _ : state) {
    std::size_t tracks = 0;
    for (const auto& s : scenarios()) {
      try {
        tracks += prime::io::parse_commonroad(s.path, s.text).tracks.size();
      } catch (const prime::io::ReadError&) {
      }
    }
    benchmark::DoNotOptimize(tracks);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * total_bytes()));
  state.counters["files"] = static_cast<double>(scenarios().size());
}
BENCHMARK(BM_CommonRoadRead)->Unit(benchmark::kMillisecond);

// Baseline: pugixml's parse of the same files, no scenario built.
void BM_PugixmlParseOnly(benchmark::State& state) {
  if (scenarios().empty()) {
    state.SkipWithError("../shared/data/commonroad not found");
    return;
  }
  for (auto _ : state) {
    std::size_t ok = 0;
    for (const auto& s : scenarios()) {
      pugi::xml_document document;
      ok += static_cast<bool>(document.load_buffer(s.text.data(), s.text.size()));
    }
    benchmark::DoNotOptimize(ok);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * total_bytes()));
}
BENCHMARK(BM_PugixmlParseOnly)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
