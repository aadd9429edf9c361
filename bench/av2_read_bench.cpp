// Reading one real Argoverse 2 scenario (2434 rows): the original parquet file against its
// CSV twin, in the same run, so the ratio is what to compare across machines:
//   build/bench/av2_read_bench
#include "io/av2.h"
#include "io/av2_parquet.h"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

const std::string kId = "0a1e6f0a-1817-4a98-b02e-db8c9327d151";

std::string scenario_file(const std::string& extension) {
  return (std::filesystem::path(PRIME_SOURCE_DIR) / ".." / "shared" / "data" / "av2" / "forecasting" / kId /
          ("scenario_" + kId + extension))
      .string();
}

template <typename Read>
void read_rows(benchmark::State& state, const std::string& path, Read read) {
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("missing " + path + " (../shared/data)").c_str());
    return;
  }
  for (auto _ : state) {
    const prime::io::Av2ScenarioRows rows = read(path);
    benchmark::DoNotOptimize(rows);
  }
}

void BM_Av2ScenarioParquet(benchmark::State& state) {
  read_rows(state, scenario_file(".parquet"), [](const std::string& p) { return prime::io::read_av2_scenario_parquet(p); });
}
void BM_Av2ScenarioCsv(benchmark::State& state) {
  read_rows(state, scenario_file(".csv"), [](const std::string& p) { return prime::io::read_av2_scenario_csv(p); });
}
BENCHMARK(BM_Av2ScenarioParquet)->Unit(benchmark::kMillisecond)->Repetitions(15)->ReportAggregatesOnly(true);
BENCHMARK(BM_Av2ScenarioCsv)->Unit(benchmark::kMillisecond)->Repetitions(15)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
