// Spatial-index queries on the real maps (when ../shared/data is present) and on a large
// synthetic grid, against a brute-force scan of every lane as the baseline in the same run.
//   build/bench/map_index_bench [--benchmark_filter=...]
#include "io/av2.h"
#include "io/dataset.h"
#include "map/lane_map.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <numbers>
#include <random>

namespace {

using namespace prime;

std::shared_ptr<const LaneMap> grid_map(int n) {
  std::vector<LaneSegment> lanes;
  LaneId id = 1;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      // 30 m blocks, one eastbound and one northbound lane per block, 7 points each.
      LaneSegment east, north;
      east.id = id++;
      north.id = id++;
      for (int k = 0; k <= 6; ++k) {
        east.centerline.emplace_back(i * 30.0 + k * 5.0, j * 30.0);
        north.centerline.emplace_back(i * 30.0, j * 30.0 + k * 5.0);
      }
      lanes.push_back(east);
      lanes.push_back(north);
    }
  }
  return std::make_shared<const LaneMap>(std::move(lanes), std::vector<DrivableArea>{});
}

std::shared_ptr<const LaneMap> shared_map(const char* relative) {
  const auto root = std::filesystem::path(PRIME_SOURCE_DIR) / ".." / "shared" / "data";
  const auto index = io::index_dataset((root / relative).string());
  if (index.scenes.empty()) return nullptr;
  return io::load_scene(index.scenes.front()).map;
}

std::vector<Vec2> query_points(const LaneMap& map, std::size_t n) {
  std::mt19937 rng(1);
  const Bounds b = map.bounds();
  std::uniform_real_distribution<double> ux(b.min.x(), b.max.x()), uy(b.min.y(), b.max.y());
  std::vector<Vec2> pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(ux(rng), uy(rng));
  return pts;
}

void run_within(benchmark::State& state, const std::shared_ptr<const LaneMap>& map) {
  if (!map) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const auto pts = query_points(*map, 1024);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += map->lanes_within(pts[i++ % pts.size()], 5.0).size();
    benchmark::DoNotOptimize(hits);
  }
  state.counters["lanes"] = static_cast<double>(map->lanes().size());
}

void run_nearest(benchmark::State& state, const std::shared_ptr<const LaneMap>& map) {
  if (!map) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const auto pts = query_points(*map, 1024);
  std::size_t i = 0;
  for (auto _ : state) {
    auto hit = map->nearest_lane(pts[i++ % pts.size()], 0.3, std::numbers::pi / 4, 10.0);
    benchmark::DoNotOptimize(hit);
  }
}

void run_brute_force(benchmark::State& state, const std::shared_ptr<const LaneMap>& map) {
  if (!map) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const auto pts = query_points(*map, 1024);
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    const Vec2 p = pts[i++ % pts.size()];
    for (const auto& lane : map->lanes()) hits += project_onto(lane.centerline, p).distance <= 5.0;
    benchmark::DoNotOptimize(hits);
  }
}

const auto kSensorMap = shared_map("av2/sensor/adcf7d18-0510-35b0-a2fa-b4cea13a6d76");
const auto kCommonRoadMap = shared_map("commonroad/ngsim/USA_Peach-2_1_T-1.xml");
const auto kGridMap = grid_map(60);  // 7200 lanes over 1.8 km x 1.8 km

BENCHMARK_CAPTURE(run_within, av2_sensor_adcf7d18, kSensorMap);
BENCHMARK_CAPTURE(run_brute_force, av2_sensor_adcf7d18, kSensorMap);
BENCHMARK_CAPTURE(run_nearest, av2_sensor_adcf7d18, kSensorMap);
BENCHMARK_CAPTURE(run_within, commonroad_peach2, kCommonRoadMap);
BENCHMARK_CAPTURE(run_nearest, commonroad_peach2, kCommonRoadMap);
BENCHMARK_CAPTURE(run_within, grid_7200_lanes, kGridMap);
BENCHMARK_CAPTURE(run_brute_force, grid_7200_lanes, kGridMap);

}  // namespace

BENCHMARK_MAIN();
