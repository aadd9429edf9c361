// PRIME's generator (steps 3 and 4) against a textbook reconstruction of every candidate, on
// the recorded scenes of ../shared/data. The generator shares reference lookups, lateral
// bases and spline solves between candidates and checks in squared forms; none of that may
// change what it proposes. Here each candidate is rebuilt from its sampling parameters alone
// (the quartic s(t) to its end speed or to rest, the quintic d(t) or d(s) to its end offset,
// converted by frenet_to_cartesian on ReferencePath::at) and judged by the checks as written
// (the states against the limits in order, the path of a d(s) profile, the benchmark's
// cubic-spline audit): the grid, the states and the verdicts (reason and step) must agree.
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "generator/feasibility.h"
#include "generator/frenet.h"
#include "generator/polynomial.h"
#include "io/dataset.h"
#include "io/read_error.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/param_catalog.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace prime {
namespace {

// The largest |g''| on [0, 1] of the quintic from slope 1 to rest, g(x) = x - 6 x^3 + 8 x^4
// - 3 x^5: the turn-in distance of a d(s) profile is this times |d0'| / (share * limit).
// The generator states it as 3.9403 (rounded up from 3.94023) and the reconstruction uses
// that; the search here only confirms the constant.
constexpr double kTurnInBend = 3.9403;
double turn_in_bend() {
  double best = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double x = i / 200000.0;
    best = std::max(best, std::abs(-36.0 * x + 96.0 * x * x - 60.0 * x * x * x));
  }
  return best;
}

struct Rebuilt {
  std::vector<TrajectoryState> states;
  std::vector<char> singular;
  std::vector<double> s_d;
  RejectReason reason = RejectReason::None;
  int step = -1;
  bool near_limit = false;  // a checked value within rounding of its limit: the verdict may go either way
};

struct Limits {
  const ConstraintSettings& cs;
  bool over(double value, double limit, bool& near) const {
    if (std::abs(value - limit) <= 1e-7 * std::max(1.0, limit)) near = true;
    return value > limit;
  }
};

// Candidate c of `set` rebuilt and judged from its sampling parameters.
Rebuilt rebuild(const CandidateSet& set, const Candidate& c, const Scene& scene, const PredictionSample& sample,
                const GeneratorSettings& g, const std::vector<ObstacleBox>& obstacles, double bend) {
  const SamplingSettings& sp = g.sampling;
  const ConstraintSettings& cs = g.constraints;
  const ReferencePath& path = set.references[c.path].reference;
  const double T = g.horizon_s;
  const std::size_t steps = static_cast<std::size_t>(std::llround(T / sp.dt));
  const PathProjection foot = path.project(set.state.position);
  FrenetState f0;
  const bool ok = cartesian_to_frenet(foot.reference, {set.state.position, set.state.heading, set.state.speed, 0.0, 0.0}, f0);
  EXPECT_TRUE(ok);
  f0.s = foot.s;
  const double v0 = f0.s_d;
  const bool stops = c.stop_time > 0.0;
  const double t_end = stops ? c.stop_time : T;
  const QuarticPolynomial q = quartic_from_boundary(f0.s, v0, 0.0, stops ? 0.0 : c.end_speed, 0.0, t_end);
  auto s_at = [&](double t) { return q.value(std::min(t, t_end)); };
  const bool arc = set.paths[c.path].arc_length_lateral || stops;
  const double travel = std::max(s_at(T) - f0.s, 1e-3);
  const double d0_s = (1.0 - foot.reference.kappa * f0.d) * std::tan(wrap_angle(set.state.heading - foot.reference.heading));
  const double turn_in = bend * std::abs(d0_s) / std::max(sp.turn_in_share * cs.max_curvature, 1e-9);
  const QuinticPolynomial lateral_s = quintic_from_boundary(f0.d, d0_s, 0.0, c.end_offset, 0.0, 0.0, std::max(travel, turn_in));
  const QuinticPolynomial lateral_t = quintic_from_boundary(f0.d, f0.d_d, 0.0, c.end_offset, 0.0, 0.0, T);

  Rebuilt out;
  const Limits lim{cs};
  auto reject = [&](RejectReason r, std::size_t k) {
    if (out.reason == RejectReason::None) out.reason = r, out.step = static_cast<int>(k);
  };
  double backed = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = sp.dt * static_cast<double>(k + 1);
    const bool rest = stops && t >= t_end;
    const double s = s_at(t), s_d = rest ? 0.0 : q.d1(t), s_dd = rest ? 0.0 : q.d2(t);
    const ReferencePoint r = path.at(s);
    CartesianState cart;
    TrajectoryState st;
    st.t = t;
    st.s = s;
    bool good;
    if (arc) {
      const double u = std::clamp(s - f0.s, 0.0, travel);
      st.d = lateral_s.value(u);
      good = frenet_to_cartesian_arc(r, s_d, s_dd, st.d, lateral_s.d1(u), lateral_s.d2(u), cart);
    } else {
      FrenetState f{s, s_d, s_dd, lateral_t.value(t), lateral_t.d1(t), lateral_t.d2(t)};
      st.d = f.d;
      good = frenet_to_cartesian(r, f, cart);
    }
    st.position = good ? cart.position : r.position;
    if (good) st.heading = cart.heading, st.speed = cart.speed, st.accel = cart.accel, st.kappa = cart.kappa;
    out.states.push_back(st);
    out.singular.push_back(!good);
    out.s_d.push_back(s_d);
    // The checks at step k, in RejectReason's order.
    if (out.reason != RejectReason::None) continue;
    if (cs.environment) {
      if (set.road_surface_checked && off_mapped_road(*scene.map, st.position)) { reject(RejectReason::OffRoad, k); continue; }
      if (std::any_of(obstacles.begin(), obstacles.end(), [&](const ObstacleBox& b) { return b.contains(st.position); })) {
        reject(RejectReason::Obstacle, k);
        continue;
      }
    }
    if (!good) { reject(RejectReason::Singular, k); continue; }
    if (s_d < -kReverseSpeed) {
      backed += -s_d * sp.dt;
      if (backed > cs.reverse_distance) { reject(RejectReason::Reverse, k); continue; }
    }
    if (lim.over(st.speed, cs.max_speed, out.near_limit)) reject(RejectReason::Speed, k);
    else if (lim.over(std::abs(st.accel), cs.max_accel, out.near_limit)) reject(RejectReason::Acceleration, k);
    else if (lim.over(std::abs(st.kappa), cs.max_curvature, out.near_limit)) reject(RejectReason::Curvature, k);
  }
  if (out.reason != RejectReason::None) return out;
  // A d(s) profile's path between the steps, where the steps sample its distance coarsely
  // (the first step a tenth of the way already, or fewer than ten steps moving): `steps`
  // points spread evenly over the distance driven, each reported at the step that got there.
  std::size_t moving = 0;
  for (const auto& st : out.states) moving += st.s - f0.s < travel - 1e-9;
  if (arc && (out.states[0].s - f0.s > 0.1 * travel || moving < 10)) {
    for (std::size_t m = 0; m < steps && out.reason == RejectReason::None; ++m) {
      const double u = travel * (static_cast<double>(m) + 0.5) / static_cast<double>(steps);
      std::size_t k = 0;
      while (k + 1 < steps && out.states[k].s - f0.s < u) ++k;
      CartesianState cart;
      if (!frenet_to_cartesian_arc(path.at(f0.s + u), 1.0, 0.0, lateral_s.value(u), lateral_s.d1(u), lateral_s.d2(u), cart))
        reject(RejectReason::Singular, k);
      else if (lim.over(std::abs(cart.kappa), cs.max_curvature, out.near_limit))
        reject(RejectReason::Curvature, k);
    }
    if (out.reason != RejectReason::None) return out;
  }
  // The benchmark's audit: the cubic spline through the positions at the scene's steps.
  const std::size_t audit_steps = static_cast<std::size_t>(std::llround(T / scene.dt));
  if (audit_steps < 3) return out;
  Polyline at_steps;
  for (std::size_t m = 1; m <= audit_steps; ++m) {
    const double t = scene.dt * static_cast<double>(m);
    if (t <= out.states.front().t) { at_steps.push_back(out.states.front().position); continue; }
    if (t >= out.states.back().t) { at_steps.push_back(out.states.back().position); continue; }
    const std::size_t i = std::min(steps - 2, static_cast<std::size_t>((t - out.states.front().t) / sp.dt));
    const double w = (t - out.states[i].t) / (out.states[i + 1].t - out.states[i].t);
    at_steps.push_back(out.states[i].position + w * (out.states[i + 1].position - out.states[i].position));
  }
  std::vector<double> kappa(audit_steps);
  SplineScratch scratch;
  spline_curvature(at_steps.data(), audit_steps, kappa.data(), scratch);
  for (std::size_t m = 0; m < audit_steps; ++m) {
    if (!lim.over(kappa[m], cs.max_curvature, out.near_limit)) continue;
    const double t = scene.dt * static_cast<double>(m + 1);
    std::size_t k = 0;
    while (k + 1 < steps && out.states[k].t < t - 1e-9) ++k;
    reject(RejectReason::Curvature, k);
    break;
  }
  // ... which is the metric's own, knot for knot.
  EXPECT_EQ(out.reason == RejectReason::Curvature, max_spline_curvature(at_steps) > cs.max_curvature || out.near_limit);
  return out;
}

bool close(double a, double b, double tol) { return std::abs(a - b) <= tol * std::max(1.0, std::abs(b)); }

// Two samples per scene (the first and one from the middle), every source, both horizons:
// about 240 candidate sets, 250,000 candidates.
TEST(GeneratorReference, EveryCandidateIsTheTextbookConstructionOfItsParameters) {
  PRIME_REQUIRE_SHARED_DATA(data);
  EXPECT_NEAR(turn_in_bend(), kTurnInBend, 1e-4);
  const double bend = kTurnInBend;
  std::size_t sets = 0, candidates = 0, near_limit = 0, arc_profiles = 0, stop_profiles = 0, spline_or_path = 0;
  std::array<std::size_t, kRejectReasons.size() + 1> by_reason{};
  double checksum = 0.0;
  for (const bool av2 : {false, true}) {
    ParamSet params = default_params();
    if (av2) params.set("sample.history_s", 5.0), params.set("sample.future_s", 6.0);
    const GeneratorSettings g = GeneratorSettings::from(params);
    const SampleSettings sample_settings = SampleSettings::from(params);
    for (const auto& entry : io::index_dataset(data.string()).scenes) {
      Scene scene;
      try {
        scene = io::load_scene(entry);
      } catch (const io::ReadError&) {
        continue;  // the data README's bad file; generator_real_test counts it
      }
      const auto samples = select_samples(scene, sample_settings).samples;
      std::vector<std::size_t> picks;
      if (!samples.empty()) picks.push_back(0);
      if (samples.size() > 1) picks.push_back(samples.size() / 2);
      for (std::size_t pick : picks) {
        const PredictionSample& sample = samples[pick];
        const CandidateSet set = generate_candidates(scene, sample, g);
        ++sets;
        const std::vector<ObstacleBox> obstacles = g.constraints.environment ? static_obstacles(scene, sample, g.constraints)
                                                                             : std::vector<ObstacleBox>{};
        // The grid: speeds x offsets on every path that could be sampled.
        std::vector<std::size_t> per_path(set.paths.size(), 0);
        for (const auto* group : {&set.feasible, &set.rejected})
          for (const Candidate& c : *group) ++per_path[c.path];
        for (std::size_t p = 0; p < set.paths.size(); ++p) {
          EXPECT_TRUE(per_path[p] == 0 || per_path[p] == g.sampling.speed_count * g.sampling.offset_count) << set.scene_id;
          EXPECT_EQ(per_path[p], set.paths[p].feasible + set.paths[p].rejected);
        }
        for (const auto* group : {&set.feasible, &set.rejected})
          for (const Candidate& c : *group) {
            ++candidates;
            ++by_reason[static_cast<std::size_t>(c.reason)];
            arc_profiles += set.paths[c.path].arc_length_lateral;
            stop_profiles += c.stop_time > 0.0;
            const Rebuilt r = rebuild(set, c, scene, sample, g, obstacles, bend);
            ASSERT_EQ(c.states.size(), r.states.size());
            for (std::size_t k = 0; k < r.states.size(); ++k) {
              const TrajectoryState& a = c.states[k];
              const TrajectoryState& b = r.states[k];
              checksum += a.position.x() + a.position.y() + a.speed;
              ASSERT_TRUE((a.position - b.position).norm() < 1e-6 && close(a.s, b.s, 1e-9) && close(a.d, b.d, 1e-6) &&
                          std::abs(a.t - b.t) < 1e-12)
                  << set.scene_id << " target " << set.target_id << " t0 " << set.t0 << " path " << c.path << " (i, j) ("
                  << c.speed_index << ", " << c.offset_index << ") step " << k << ": position (" << a.position.transpose()
                  << ") vs (" << b.position.transpose() << ")";
              if (r.singular[k]) continue;
              ASSERT_TRUE(close(a.speed, b.speed, 1e-6) && close(a.accel, b.accel, 1e-5) && close(a.kappa, b.kappa, 1e-5) &&
                          std::abs(wrap_angle(a.heading - b.heading)) < 1e-5)
                  << set.scene_id << " target " << set.target_id << " path " << c.path << " (i, j) (" << c.speed_index
                  << ", " << c.offset_index << ") step " << k << ": v " << a.speed << " vs " << b.speed << ", a " << a.accel
                  << " vs " << b.accel << ", kappa " << a.kappa << " vs " << b.kappa;
            }
            if (r.near_limit) {
              ++near_limit;
              continue;
            }
            ASSERT_EQ(to_string(c.reason), std::string(to_string(r.reason)))
                << set.scene_id << " target " << set.target_id << " t0 " << set.t0 << " path " << c.path << " (i, j) ("
                << c.speed_index << ", " << c.offset_index << ")";
            ASSERT_EQ(c.reject_step, r.step) << set.scene_id << " " << to_string(c.reason);
            spline_or_path += c.reason == RejectReason::Curvature &&
                              std::all_of(r.states.begin(), r.states.end(),
                                          [&](const TrajectoryState& st) { return std::abs(st.kappa) <= g.constraints.max_curvature; });
          }
      }
    }
  }
  std::printf("[ info ] %zu sets, %zu candidates (%zu d(s), %zu stopping), %zu within rounding of a limit, checksum %.9e\n",
              sets, candidates, arc_profiles, stop_profiles, near_limit, checksum);
  std::printf("[ info ] rejected:");
  for (RejectReason r : kRejectReasons) std::printf(" %s %zu", to_string(r), by_reason[static_cast<std::size_t>(r)]);
  std::printf(" (curvature between the steps or by the spline alone: %zu)\n", spline_or_path);
  ASSERT_GT(sets, 100u);
  EXPECT_GT(arc_profiles, 1000u) << "the low-speed profiles should be exercised";
  EXPECT_GT(stop_profiles, 1000u) << "the stopping profiles should be exercised";
  EXPECT_GT(spline_or_path, 100u) << "the checks beyond the steps should be exercised";
  EXPECT_LT(static_cast<double>(near_limit), 1e-3 * static_cast<double>(candidates));
}

}  // namespace
}  // namespace prime
