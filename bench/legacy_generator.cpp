// The generator as it was at commit 9f89100 (before issue 14): sampling and checks copied
// unchanged, so bench/generator_bench measures the old and the new implementation in the
// same run, on the same samples and machine load. Bench only: nothing else calls it.
#include "legacy_generator.h"

#include "generator/feasibility.h"
#include "generator/polynomial.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace prime::legacy {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The old path search had centerline roots only.
PathSearchSettings legacy_paths(PathSearchSettings s) {
  s.polygon_roots = false;
  return s;
}

inline bool legacy_frenet_to_cartesian(const ReferencePoint& ref, const FrenetState& st, CartesianState& out) {
  const double one_minus = 1.0 - ref.kappa * st.d;
  if (!(one_minus > 1e-6)) return false;
  const double cos_r = ref.cos_heading, sin_r = ref.sin_heading;
  // d' from time derivatives; a (nearly) stopped vehicle has no defined lateral slope, and
  // by continuity of the sampled profiles it moves along the path.
  const double s_d = st.s_d;
  double dp = 0.0, dpp = 0.0;
  if (std::abs(s_d) > 1e-6) {
    dp = st.d_d / s_d;
    dpp = (st.d_dd - dp * st.s_dd) / (s_d * s_d);
  }
  // delta = atan2(d', 1 - kappa_r d) with one_minus > 0, so cos and tan follow without trig.
  const double hyp = std::sqrt(one_minus * one_minus + dp * dp);
  const double cos_delta = one_minus / hyp;
  const double tan_delta = dp / one_minus;
  const double delta = fast_atan(tan_delta);
  const double kappa_r_d_prime = ref.dkappa * st.d + ref.kappa * dp;

  out.position = ref.position + st.d * Vec2(-sin_r, cos_r);
  out.heading = wrap_angle(ref.heading + delta);
  out.kappa = (((dpp + kappa_r_d_prime * tan_delta) * cos_delta * cos_delta) / one_minus + ref.kappa) *
              cos_delta / one_minus;
  out.speed = std::sqrt(one_minus * one_minus * s_d * s_d + st.d_d * st.d_d);
  const double delta_prime = one_minus / cos_delta * out.kappa - ref.kappa;
  out.accel = st.s_dd * one_minus / cos_delta + s_d * s_d / cos_delta * (dp * delta_prime - kappa_r_d_prime);
  return true;
}

std::vector<double> linspace(double lo, double hi, std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  return v;
}

// One longitudinal profile with the reference point under it at every step, shared by
// all lateral profiles it is combined with.
struct LongitudinalProfile {
  double end_speed = 0.0;
  std::vector<double> s, s_d, s_dd;
  std::vector<ReferencePoint> ref;
};

struct LateralProfile {
  double end_offset = 0.0;
  std::vector<double> d, d_d, d_dd;
};

// The states of one batch (one longitudinal profile, every lateral one), computed eagerly as
// the old generator did; candidates point into it. (The old generator allocated one vector
// per candidate; one per batch here, so the baseline is if anything a little faster.)
class EagerStates final : public StateBlock {
 public:
  EagerStates(std::size_t candidates, std::size_t steps) : StateBlock(steps), states(candidates * steps) {}
  std::vector<TrajectoryState> states;

 protected:
  void fill(std::vector<TrajectoryState>& out) const override { out = states; }
};

// Every lateral profile on one longitudinal profile. Step-major, so each reference point
// is loaded once for all the lateral profiles that use it. A state the conversion refuses
// keeps the reference position and marks the candidate with reject_step (reason Singular
// is set by check_constraints).
std::vector<Candidate> combine(const LongitudinalProfile& lon, const std::vector<LateralProfile>& lateral,
                               const std::vector<double>& times, std::size_t path, std::size_t speed_index,
                               EagerStates& block) {
  const std::size_t steps = times.size();
  std::vector<Candidate> batch(lateral.size());
  for (std::size_t j = 0; j < lateral.size(); ++j) {
    Candidate& c = batch[j];
    c.path = path;
    c.speed_index = speed_index;
    c.offset_index = j;
    c.end_speed = lon.end_speed;
    c.end_offset = lateral[j].end_offset;
  }
  for (std::size_t k = 0; k < steps; ++k) {
    const ReferencePoint& ref = lon.ref[k];
    for (std::size_t j = 0; j < lateral.size(); ++j) {
      const LateralProfile& lat = lateral[j];
      const FrenetState fs{lon.s[k], lon.s_d[k], lon.s_dd[k], lat.d[k], lat.d_d[k], lat.d_dd[k]};
      CartesianState cart;
      TrajectoryState& st = block.states[j * steps + k];
      st.t = times[k];
      st.s = fs.s;
      st.d = fs.d;
      if (!legacy_frenet_to_cartesian(ref, fs, cart)) {
        if (batch[j].reject_step < 0) batch[j].reject_step = static_cast<int>(k);
        st.position = ref.position;
        continue;
      }
      st.position = cart.position;
      st.heading = cart.heading;
      st.speed = cart.speed;
      st.accel = cart.accel;
      st.kappa = cart.kappa;
    }
  }
  return batch;
}

// Environmental checks over the whole horizon first, then kinematic ones step by step;
// the first failure is the candidate's reason.
void check_constraints(Candidate& c, const TrajectoryState* states, std::size_t steps, const LongitudinalProfile& lon,
                       const LaneMap& map, const std::vector<ObstacleBox>& obstacles, const ConstraintSettings& cs) {
  const int singular_at = c.reject_step;
  c.reject_step = -1;
  auto reject = [&](RejectReason r, std::size_t k) {
    c.reason = r;
    c.reject_step = static_cast<int>(k);
  };
  if (cs.environment) {
    for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
      if (!map.on_road_surface(states[k].position)) reject(RejectReason::OffRoad, k);
      for (const ObstacleBox& box : obstacles)
        if (c.feasible() && box.contains(states[k].position)) reject(RejectReason::Obstacle, k);
    }
  }
  for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
    const TrajectoryState& st = states[k];
    if (static_cast<int>(k) == singular_at) reject(RejectReason::Singular, k);
    else if (lon.s_d[k] < -0.05) reject(RejectReason::Reverse, k);
    else if (st.speed > cs.max_speed) reject(RejectReason::Speed, k);
    else if (std::abs(st.accel) > cs.max_accel) reject(RejectReason::Acceleration, k);
    else if (std::abs(st.kappa) > cs.max_curvature) reject(RejectReason::Curvature, k);
  }
}

}  // namespace

CandidateSet legacy_generate_candidates(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
  const auto start = Clock::now();
  CandidateSet out;
  out.scene_id = scene.id;
  out.target_id = sample.target_id;
  out.t0 = sample.t0;
  const Track* target = scene.find_track(sample.target_id);
  if (!target) {
    out.failure = "no track " + sample.target_id + " in scene " + scene.id;
    return out;
  }
  if (!scene.map) {
    out.failure = "scene has no map";
    return out;
  }
  try {
    out.state = estimate_state(*target, sample.first_step(), sample.t0, scene.dt, settings.kalman);
  } catch (const std::invalid_argument& e) {
    out.failure = e.what();
    return out;
  }
  out.timing.estimate_ms = ms_since(start);

  const auto paths_start = Clock::now();
  std::vector<Vec2> history;
  for (std::size_t k = sample.first_step(); k <= sample.t0; ++k)
    if (target->valid[k]) history.push_back(target->position[k]);
  PathSearchResult search = search_paths(*scene.map, out.state.position, out.state.heading, history, legacy_paths(settings.paths));
  out.timing.paths_ms = ms_since(paths_start);
  if (search.paths.empty()) {
    out.failure = search.failure;
    out.timing.total_ms = ms_since(start);
    return out;
  }

  const auto sampling_start = Clock::now();
  const SamplingSettings& sp = settings.sampling;
  const ConstraintSettings& cs = settings.constraints;
  const double T = settings.horizon_s;
  const std::size_t steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(T / sp.dt)));
  std::vector<double> times(steps);
  for (std::size_t k = 0; k < steps; ++k) times[k] = sp.dt * static_cast<double>(k + 1);
  const std::vector<ObstacleBox> obstacles = cs.environment ? static_obstacles(scene, sample, cs) : std::vector<ObstacleBox>{};
  const LaneMap& map = *scene.map;

  const std::size_t per_path = sp.speed_count * sp.offset_count;
  out.feasible.reserve(per_path * search.paths.size());
  out.rejected.reserve(per_path * search.paths.size());
  for (std::size_t pi = 0; pi < search.paths.size(); ++pi) {
    LanePath& path = search.paths[pi];
    const ReferencePath& ref = path.reference;
    const PathProjection foot = ref.project(out.state.position);
    FrenetState f0;
    const CartesianState c0{out.state.position, out.state.heading, out.state.speed, 0.0, 0.0};
    PathSummary summary{path.lanes, path.root, PathOrigin::Lanes, false, foot.s, 0, 0};
    if (!cartesian_to_frenet(foot.reference, c0, f0)) {
      // Target across the path or at its centre of curvature: nothing can be sampled.
      out.paths.push_back(summary);
      out.references.push_back(std::move(path));
      continue;
    }
    f0.s = foot.s;

    // Lateral profiles: quintic from [d0, d0', 0] to [d_j, 0, 0].
    std::vector<LateralProfile> lateral;
    for (double dj : linspace(-0.5 * sp.lane_width, 0.5 * sp.lane_width, sp.offset_count)) {
      const QuinticPolynomial q = quintic_from_boundary(f0.d, f0.d_d, 0.0, dj, 0.0, 0.0, T);
      LateralProfile lp{dj, {}, {}, {}};
      for (double t : times) {
        lp.d.push_back(q.value(t));
        lp.d_d.push_back(q.d1(t));
        lp.d_dd.push_back(q.d2(t));
      }
      lateral.push_back(std::move(lp));
    }
    // Longitudinal profiles: quartic from [s0, s0', 0] to [v_i, 0].
    const double v_lo = std::max(0.0, f0.s_d - sp.speed_span * T);
    const double v_hi = std::max(v_lo, std::min(sp.speed_cap, f0.s_d + sp.speed_span * T));
    std::vector<LongitudinalProfile> longitudinal;
    for (double vi : linspace(v_lo, v_hi, sp.speed_count)) {
      const QuarticPolynomial q = quartic_from_boundary(f0.s, f0.s_d, 0.0, vi, 0.0, T);
      LongitudinalProfile lp;
      lp.end_speed = vi;
      for (double t : times) {
        lp.s.push_back(q.value(t));
        lp.s_d.push_back(q.d1(t));
        lp.s_dd.push_back(q.d2(t));
        lp.ref.push_back(ref.at(lp.s.back()));
      }
      longitudinal.push_back(std::move(lp));
    }

    for (std::size_t i = 0; i < longitudinal.size(); ++i) {
      auto block = std::make_shared<EagerStates>(lateral.size(), steps);
      std::vector<Candidate> batch = combine(longitudinal[i], lateral, times, out.paths.size(), i, *block);
      for (Candidate& c : batch) {
        c.states = CandidateStates(block, c.offset_index, steps);
        check_constraints(c, block->states.data() + c.offset_index * steps, steps, longitudinal[i], map, obstacles, cs);
        if (c.feasible()) {
          ++summary.feasible;
          out.feasible.push_back(std::move(c));
        } else {
          ++summary.rejected;
          ++out.rejected_by_reason[static_cast<std::size_t>(c.reason)];
          out.rejected.push_back(std::move(c));
        }
      }
    }
    out.paths.push_back(summary);
    out.references.push_back(std::move(path));
  }
  out.timing.sampling_ms = ms_since(sampling_start);
  out.timing.total_ms = ms_since(start);
  if (out.feasible.empty()) out.failure = "no candidate satisfies the constraints";
  return out;
}

}  // namespace prime::legacy
