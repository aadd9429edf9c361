// The NN+map baseline: its own sample comes back, other straight roads predict a straight
// road, shapes and probabilities, the documented fallback, horizons kept apart, gaps.
#include "baselines/nearest_neighbour.h"
#include "engine/generator/test_scenes.h"
#include "pipeline/param_catalog.h"
#include "synth/road_network.h"
#include "synth/traffic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

namespace prime {
namespace {

// A synthetic straight road (synth::build_road: three lanes one way, two the other, random
// width, length and placement) with one vehicle per entry lane driving its lane chain at a
// constant speed: each starts at its desired speed and has nobody ahead, so the IDM keeps it.
// No tracker noise: the truth is what is reported.
Scene straight_road_scene(std::uint64_t seed) {
  synth::Rng rng(synth::scene_stream_seed(seed, 0, 99));
  const synth::RoadNetwork net = synth::build_road(synth::RoadType::Straight, rng);
  std::vector<synth::AgentPlan> plans;
  for (const synth::SynthLane& lane : net.lanes) {
    if (!lane.segment.predecessors.empty() || lane.segment.type != LaneType::Vehicle) continue;
    std::vector<LaneId> route{lane.segment.id};
    while (!net.find(route.back())->segment.successors.empty() && route.size() < 32)
      route.push_back(net.find(route.back())->segment.successors.front());
    synth::AgentPlan p;
    p.route = route;
    p.path = synth::build_route_path(net, route, std::nullopt);
    p.desired_speed = rng.uniform(8.0, 16.0);
    p.start_speed = p.desired_speed;
    p.start_s = rng.uniform(0.0, 20.0);
    plans.push_back(std::move(p));
  }
  const std::vector<synth::AgentMotion> motions = synth::simulate(plans, 110, 0.1);
  Scene scene;
  scene.id = "straight-" + std::to_string(seed);
  scene.map = net.lane_map();
  scene.dt = 0.1;
  scene.num_steps = 110;
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const synth::AgentMotion& m = motions[i];
    Track t;
    t.id = "v" + std::to_string(i);
    t.type = AgentType::Vehicle;
    t.position = m.position;
    t.heading = m.heading;
    t.valid = m.present;
    t.has_heading = true;
    for (std::size_t k = 0; k < m.speed.size(); ++k)
      t.velocity.push_back(m.speed[k] * Vec2(std::cos(m.heading[k]), std::sin(m.heading[k])));
    t.has_velocity = true;
    scene.tracks.push_back(std::move(t));
  }
  return scene;
}

std::vector<PredictionSample> windows(const Scene& scene) {
  SampleSettings s;  // 2 s + 3 s windows every second
  s.official_targets = false;
  return select_samples(scene, s).samples;
}

CandidateSet candidates(const Scene& scene, const PredictionSample& sample) {
  return generate_candidates(scene, sample, GeneratorSettings{});
}

double probability_sum(const Forecast& f) { return std::accumulate(f.probabilities.begin(), f.probabilities.end(), 0.0); }

TEST(NearestNeighbourSettings, DeclaredInTheCatalogWithTheirDefaults) {
  const auto specs = NearestNeighbourSettings::param_specs();
  ASSERT_FALSE(specs.empty());
  const auto all = all_param_specs();
  for (const ParamSpec& s : specs) {
    EXPECT_EQ(s.name.rfind("nn.", 0), 0u) << s.name;
    EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const ParamSpec& a) { return a.name == s.name; })) << s.name;
  }
  const NearestNeighbourSettings d = NearestNeighbourSettings::from(default_params());
  const NearestNeighbourSettings fresh{};
  EXPECT_EQ(d.neighbours, fresh.neighbours);
  EXPECT_EQ(d.max_paths, fresh.max_paths);
  EXPECT_EQ(d.nms_m, fresh.nms_m);
  EXPECT_EQ(d.temperature_m, fresh.temperature_m);
  EXPECT_EQ(d.lateral_weight, fresh.lateral_weight);

  ParamSet p = default_params();
  p.set("nn.neighbours", 5);
  p.set("nn.max_paths", 2);
  EXPECT_EQ(NearestNeighbourSettings::from(p).neighbours, 5u);
  EXPECT_EQ(NearestNeighbourSettings::from(p).max_paths, 2u);
  EXPECT_THROW(p.set("nn.neighbours", 0), ParamError);
}

TEST(NearestNeighbour, OwnSampleComesBackAsTheBestTrajectory) {
  const Scene scene = straight_road_scene(3);
  const auto samples = windows(scene);
  ASSERT_GE(samples.size(), 10u);
  for (std::size_t i : {std::size_t{0}, samples.size() / 2, samples.size() - 1}) {
    const PredictionSample& s = samples[i];
    const CandidateSet set = candidates(scene, s);
    ASSERT_FALSE(set.references.empty()) << s.target_id << " at " << s.t0;
    NearestNeighbourLibrary lib(NearestNeighbourSettings{});
    ASSERT_TRUE(lib.add(scene, s, set));
    EXPECT_EQ(lib.size(), 1u);
    const Forecast f = lib.predict(scene, s, set, 6);
    ASSERT_FALSE(f.trajectories.empty());
    const SampleMetrics m = forecast_metrics(f, *ground_truth(scene, s), 6);
    EXPECT_LT(m.min_fde, 0.03) << s.target_id << " at " << s.t0;
    EXPECT_LT(m.min_ade, 0.03);
    EXPECT_EQ(m.best, 0u) << "the exact match is the most likely mode";
  }
}

TEST(NearestNeighbour, OwnSampleOnACurveComesBack) {
  // A quarter circle of radius 60 m: the (s, d) round trip must hold on curved paths too.
  const Polyline line = testing::arc(60.0, -1.5, 1.5);
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{testing::lane_along(1, line)},
                                             std::vector<DrivableArea>{});
  const Scene scene = testing::scene_on_path(map, line, 10.0, 40.0);
  const PredictionSample s = testing::sample_at_19();
  const CandidateSet set = candidates(scene, s);
  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  ASSERT_TRUE(lib.add(scene, s, set));
  const SampleMetrics m = forecast_metrics(lib.predict(scene, s, set, 6), *ground_truth(scene, s), 6);
  EXPECT_LT(m.min_fde, 0.03);
}

TEST(NearestNeighbour, OtherStraightRoadsPredictAStraightRoad) {
  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scene scene = straight_road_scene(seed);
    for (const PredictionSample& s : windows(scene)) lib.add(scene, s, candidates(scene, s));
  }
  ASSERT_GE(lib.size(), 60u);
  const Scene query = straight_road_scene(100);
  MetricTotals totals;
  for (const PredictionSample& s : windows(query)) {
    const CandidateSet set = candidates(query, s);
    const Forecast f = lib.predict(query, s, set, 6);
    ASSERT_EQ(f.trajectories.size(), 6u);
    totals.add(forecast_metrics(f, *ground_truth(query, s), 6));
  }
  ASSERT_GE(totals.samples, 10u);
  const MetricTotals m = totals.mean();
  EXPECT_LT(m.min_fde, 1.0);
  EXPECT_LT(m.min_ade, 0.5);
  EXPECT_EQ(m.miss_rate, 0.0);
}

TEST(NearestNeighbour, ShapesAndProbabilities) {
  const Scene scene = straight_road_scene(5);
  const auto samples = windows(scene);
  ASSERT_GE(samples.size(), 4u);
  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  for (std::size_t i = 1; i < 4; ++i) ASSERT_TRUE(lib.add(scene, samples[i], candidates(scene, samples[i])));
  const PredictionSample& q = samples[0];
  const CandidateSet set = candidates(scene, q);
  const std::size_t paths = std::min(set.references.size(), NearestNeighbourSettings{}.max_paths);
  ASSERT_GE(paths, 1u);
  for (std::size_t k : {std::size_t{1}, std::size_t{2}, std::size_t{6}, std::size_t{1000}}) {
    const Forecast f = lib.predict(scene, q, set, k);
    // Every (path, example) pair is a candidate: K = min(k, paths * examples).
    EXPECT_EQ(f.trajectories.size(), std::min(k, paths * lib.size())) << "k " << k;
    ASSERT_EQ(f.probabilities.size(), f.trajectories.size());
    EXPECT_NEAR(probability_sum(f), 1.0, 1e-12);
    for (std::size_t i = 0; i < f.trajectories.size(); ++i) {
      EXPECT_EQ(f.trajectories[i].size(), q.future_steps);
      EXPECT_GE(f.probabilities[i], 0.0);
      if (i > 0) {
        EXPECT_LE(f.probabilities[i], f.probabilities[i - 1] + 1e-15);
      }
    }
    EXPECT_NO_THROW(forecast_metrics(f, *ground_truth(scene, q), 6));
  }
  EXPECT_TRUE(lib.predict(scene, q, set, 0).trajectories.empty());

  // The same examples in a second library give the same forecast.
  NearestNeighbourLibrary again(NearestNeighbourSettings{});
  for (std::size_t i = 1; i < 4; ++i) again.add(scene, samples[i], candidates(scene, samples[i]));
  const Forecast a = lib.predict(scene, q, set, 6), b = again.predict(scene, q, set, 6);
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
  for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
    EXPECT_EQ(a.probabilities[i], b.probabilities[i]);
    EXPECT_EQ(a.trajectories[i], b.trajectories[i]);
  }
}

TEST(NearestNeighbour, EmptyLibraryOrNoPathFallsBackToTheLastDisplacement) {
  const Polyline line = testing::straight_line({0, 0}, {400, 0});
  auto map = std::make_shared<const LaneMap>(std::vector<LaneSegment>{testing::lane_along(1, line)},
                                             std::vector<DrivableArea>{});
  Scene scene = testing::scene_on_path(map, line, 12.0, 60.0);
  const PredictionSample s = testing::sample_at_19();
  const CandidateSet set = candidates(scene, s);
  const Vec2 p0 = scene.tracks[0].position[19], step = p0 - scene.tracks[0].position[18];

  NearestNeighbourLibrary empty(NearestNeighbourSettings{});
  EXPECT_EQ(empty.size(), 0u);
  const Forecast f = empty.predict(scene, s, set, 6);
  ASSERT_EQ(f.trajectories.size(), 1u);
  ASSERT_EQ(f.probabilities, std::vector<double>{1.0});
  ASSERT_EQ(f.trajectories[0].size(), 30u);
  for (std::size_t i = 0; i < 30; ++i)
    EXPECT_LT((f.trajectories[0][i] - (p0 + static_cast<double>(i + 1) * step)).norm(), 1e-9) << i;
  EXPECT_LT(forecast_metrics(f, *ground_truth(scene, s), 6).min_fde, 1e-6);

  // A library that cannot be used without a path: no reference, no prediction from it.
  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  ASSERT_TRUE(lib.add(scene, s, set));
  EXPECT_FALSE(lib.add(scene, s, CandidateSet{}));
  EXPECT_EQ(lib.size(), 1u);
  const Forecast g = lib.predict(scene, s, CandidateSet{}, 6);
  ASSERT_EQ(g.trajectories.size(), 1u);
  EXPECT_EQ(g.trajectories[0], f.trajectories[0]);

  // The last two observed steps give the displacement, across a gap.
  scene.tracks[0].valid[18] = 0;
  scene.tracks[0].valid[17] = 0;
  const Forecast h = empty.predict(scene, s, set, 6);
  for (std::size_t i = 0; i < 30; ++i)
    EXPECT_LT((h.trajectories[0][i] - (p0 + static_cast<double>(i + 1) * step)).norm(), 1e-9) << i;
  // With t0 unobserved it continues from the last observed step.
  scene.tracks[0].valid[19] = 0;
  const Forecast late = empty.predict(scene, s, set, 6);
  for (std::size_t i = 0; i < 30; ++i)
    EXPECT_LT((late.trajectories[0][i] - (p0 + static_cast<double>(i + 1) * step)).norm(), 1e-9) << i;
  // An unknown target stands at the generator's estimate.
  PredictionSample ghost = s;
  ghost.target_id = "nobody";
  const Forecast still = empty.predict(scene, ghost, set, 6);
  ASSERT_EQ(still.trajectories.size(), 1u);
  EXPECT_EQ(still.trajectories[0].size(), 30u);
}

TEST(NearestNeighbour, ExamplesOfAnotherHorizonAreIgnored) {
  const Scene scene = straight_road_scene(7);
  const auto samples = windows(scene);
  ASSERT_FALSE(samples.empty());
  const PredictionSample& full = samples[0];
  PredictionSample shorter = full;  // 1 s + 2 s, same target and t0
  shorter.history_steps = 10;
  shorter.future_steps = 20;
  const CandidateSet set = candidates(scene, full);

  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  ASSERT_TRUE(lib.add(scene, full, set));
  // Only a 2 s + 3 s example: the 1 s + 2 s query falls back to one trajectory.
  const Forecast f = lib.predict(scene, shorter, set, 6);
  ASSERT_EQ(f.trajectories.size(), 1u);
  EXPECT_EQ(f.trajectories[0].size(), 20u);
  PredictionSample other_history = full;
  other_history.history_steps = 10;
  EXPECT_EQ(lib.predict(scene, other_history, set, 6).trajectories.size(), 1u);

  // With the short example added, the short query finds it and only it.
  ASSERT_TRUE(lib.add(scene, shorter, set));
  const Forecast g = lib.predict(scene, shorter, set, 6);
  const std::size_t paths = std::min(set.references.size(), NearestNeighbourSettings{}.max_paths);
  EXPECT_EQ(g.trajectories.size(), std::min<std::size_t>(6, paths));
  for (const Polyline& t : g.trajectories) EXPECT_EQ(t.size(), 20u);
  EXPECT_LT(forecast_metrics(g, *ground_truth(scene, shorter), 6).min_fde, 0.03);
  // And the full query still finds the full example exactly.
  EXPECT_LT(forecast_metrics(lib.predict(scene, full, set, 6), *ground_truth(scene, full), 6).min_fde, 0.03);
}

TEST(NearestNeighbour, GapsInTheHistoryAreSkipped) {
  const Scene scene = straight_road_scene(9);
  const auto samples = windows(scene);
  ASSERT_FALSE(samples.empty());
  const PredictionSample& s = samples[0];
  const CandidateSet set = candidates(scene, s);
  NearestNeighbourLibrary lib(NearestNeighbourSettings{});
  ASSERT_TRUE(lib.add(scene, s, set));

  // The same history with dropped steps (their positions zeroed, as readers leave them)
  // still matches its complete self exactly on the steps that remain.
  Scene gappy = scene;
  Track& t = *std::find_if(gappy.tracks.begin(), gappy.tracks.end(), [&](const Track& x) { return x.id == s.target_id; });
  for (std::size_t k : {s.first_step(), s.first_step() + 3, s.first_step() + 4, s.t0 - 2}) {
    t.valid[k] = 0;
    t.position[k] = Vec2::Zero();
  }
  const CandidateSet gappy_set = candidates(gappy, s);
  const SampleMetrics m = forecast_metrics(lib.predict(gappy, s, gappy_set, 6), *ground_truth(gappy, s), 6);
  EXPECT_LT(m.min_fde, 0.03);

  // An example with gaps is stored and found too.
  NearestNeighbourLibrary from_gappy(NearestNeighbourSettings{});
  ASSERT_TRUE(from_gappy.add(gappy, s, gappy_set));
  EXPECT_LT(forecast_metrics(from_gappy.predict(scene, s, set, 6), *ground_truth(scene, s), 6).min_fde, 0.03);

  // Unusable samples add nothing: t0 unobserved, truth incomplete.
  Scene no_t0 = scene;
  std::find_if(no_t0.tracks.begin(), no_t0.tracks.end(), [&](const Track& x) { return x.id == s.target_id; })->valid[s.t0] = 0;
  EXPECT_FALSE(from_gappy.add(no_t0, s, set));
  Scene no_truth = scene;
  std::find_if(no_truth.tracks.begin(), no_truth.tracks.end(), [&](const Track& x) { return x.id == s.target_id; })
      ->valid[s.t0 + 5] = 0;
  EXPECT_FALSE(from_gappy.add(no_truth, s, set));
  EXPECT_EQ(from_gappy.size(), 1u);
}

}  // namespace
}  // namespace prime
