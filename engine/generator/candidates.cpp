#include "generator/candidates.h"
#include "params/param_binding.h"

#include "generator/coverage.h"
#include "generator/feasibility.h"
#include "generator/polynomial.h"
#include "generator/truth_audit.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace prime {

namespace {
std::vector<ParamBinding<SamplingSettings>> sampling_bindings() {
  using S = SamplingSettings;
  return {
      {"sampling.speed_count", &S::speed_count, 1.0, 101.0, 1.0, "count", "End speeds v_i of the quartic longitudinal profiles"},
      {"sampling.speed_span", &S::speed_span, 0.0, 15.0, 0.5, "m/s^2", "End speeds span v0 -+ speed_span * T_F"},
      {"sampling.speed_cap", &S::speed_cap, 1.0, 60.0, 0.5, "m/s", "Largest end speed sampled"},
      {"sampling.offset_count", &S::offset_count, 1.0, 41.0, 1.0, "count", "End offsets d_j of the quintic lateral profiles"},
      {"sampling.lane_width", &S::lane_width, 0.0, 12.0, 0.1, "m", "d_lane: end offsets span [-d_lane/2, d_lane/2]"},
      {"sampling.dt", &S::dt, 0.05, 0.5, 0.05, "s", "Time step of the sampled trajectory states"},
      {"sampling.low_speed", &S::low_speed, 0.0, 15.0, 0.5, "m/s", "Below this speed lateral profiles are d(s) over the distance driven, not d(t)"},
      {"sampling.state_fallback", &S::state_fallback, 0, 1, 1, "bool", "Targets with no feasible lane candidate get a reference path from their own heading and turn rate"},
  };
}

std::vector<ParamBinding<ConstraintSettings>> constraint_bindings() {
  using S = ConstraintSettings;
  return {
      {"constraints.environment", &S::environment, 0, 1, 1, "bool", "Reject candidates that leave the road surface or hit a static obstacle"},
      {"constraints.parked_as_obstacles", &S::parked_as_obstacles, 0, 1, 1, "bool", "Vehicles that did not move over the history count as static obstacles"},
      {"constraints.obstacle_margin", &S::obstacle_margin, 0.0, 5.0, 0.1, "m", "Clearance added around each static obstacle's footprint"},
      {"constraints.max_speed", &S::max_speed, 1.0, 80.0, 0.5, "m/s", "Kinematic limit on speed"},
      {"constraints.max_accel", &S::max_accel, 0.5, 20.0, 0.5, "m/s^2", "Kinematic limit on |acceleration| along the path"},
      {"constraints.max_curvature", &S::max_curvature, 0.01, 2.0, 0.01, "1/m", "Kinematic limit on |curvature|"},
  };
}
}  // namespace

std::vector<ParamSpec> SamplingSettings::param_specs() { return specs_of(sampling_bindings()); }
SamplingSettings SamplingSettings::from(const ParamSet& params) { return settings_from(params, sampling_bindings()); }
std::vector<ParamSpec> ConstraintSettings::param_specs() { return specs_of(constraint_bindings()); }
ConstraintSettings ConstraintSettings::from(const ParamSet& params) { return settings_from(params, constraint_bindings()); }

GeneratorSettings GeneratorSettings::from(const ParamSet& params) {
  GeneratorSettings g;
  g.kalman = KalmanSettings::from(params);
  g.paths = PathSearchSettings::from(params);
  g.sampling = SamplingSettings::from(params);
  g.constraints = ConstraintSettings::from(params);
  g.horizon_s = params.get("sample.future_s");
  return g;
}

const char* to_string(RejectReason r) {
  switch (r) {
    case RejectReason::None: return "feasible";
    case RejectReason::OffRoad: return "off_road";
    case RejectReason::Obstacle: return "static_obstacle";
    case RejectReason::Singular: return "frenet_singular";
    case RejectReason::Reverse: return "reverse";
    case RejectReason::Speed: return "speed";
    case RejectReason::Acceleration: return "acceleration";
    case RejectReason::Curvature: return "curvature";
  }
  return "unknown";
}

bool CandidateSet::uses_state_fallback() const {
  return std::any_of(paths.begin(), paths.end(), [](const PathSummary& p) { return p.origin == PathOrigin::EstimatedState; });
}

std::size_t CandidateSet::reachable_paths() const {
  return static_cast<std::size_t>(std::count_if(paths.begin(), paths.end(), [](const PathSummary& p) { return p.reachable(); }));
}

bool is_environmental(RejectReason r) { return r == RejectReason::OffRoad || r == RejectReason::Obstacle; }

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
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
  double s0 = 0.0;  // arc length at t0
  std::vector<double> s, s_d, s_dd;
  std::vector<ReferencePoint> ref;
};

// A lateral profile in time: d, d_d, d_dd at every step. In arc length (low speed) its
// quintic is rebuilt per longitudinal profile, over the distance that profile drives.
struct LateralProfile {
  double end_offset = 0.0;
  std::vector<double> d, d_d, d_dd;
};

// The sampled end offsets: d_lane / 2 either side, with the one nearest the current offset
// moved onto it, so that keeping the current offset is always a candidate (the only one a
// car about to stop, or pulling away, can drive without bending hard). Only within that
// span: a current offset beyond it means the target drives in another lane, whose own path
// holds that candidate; a copy on this path (d held at, say, -3.5 m) duplicates it under
// another Frenet context, and with those copies the evaluator stopped learning
// (tests/evaluator/training_test.cpp).
std::vector<double> end_offsets(double d0, const SamplingSettings& sp) {
  std::vector<double> v = linspace(-0.5 * sp.lane_width, 0.5 * sp.lane_width, sp.offset_count);
  if (v.empty() || std::abs(d0) > 0.5 * sp.lane_width) return v;
  std::size_t nearest = 0;
  for (std::size_t j = 1; j < v.size(); ++j)
    if (std::abs(v[j] - d0) < std::abs(v[nearest] - d0)) nearest = j;
  v[nearest] = d0;
  return v;
}

struct LateralStart {
  double d0 = 0.0;
  double d0_t = 0.0;  // dd/dt, for d(t)
  double d0_s = 0.0;  // dd/ds, for d(s)
};

void set_state(TrajectoryState& st, const CartesianState& cart) {
  st.position = cart.position;
  st.heading = cart.heading;
  st.speed = cart.speed;
  st.accel = cart.accel;
  st.kappa = cart.kappa;
}

// Every lateral profile on one longitudinal profile. Step-major, so each reference point
// is loaded once for all the lateral profiles that use it. A state the conversion refuses
// keeps the reference position and marks the candidate with reject_step (reason Singular
// is set by check_constraints).
std::vector<Candidate> combine(const LongitudinalProfile& lon, const std::vector<LateralProfile>& lateral,
                               const LateralStart& start, bool arc_length, const std::vector<double>& times,
                               std::size_t path, std::size_t speed_index) {
  const std::size_t steps = times.size();
  std::vector<Candidate> batch(lateral.size());
  for (std::size_t j = 0; j < lateral.size(); ++j) {
    Candidate& c = batch[j];
    c.path = path;
    c.speed_index = speed_index;
    c.offset_index = j;
    c.end_speed = lon.end_speed;
    c.end_offset = lateral[j].end_offset;
    c.states.resize(steps);
  }
  // d(s): quintic from [d0, d0', 0] to [d_j, 0, 0] over the distance this profile drives.
  std::vector<QuinticPolynomial> in_arc;
  double s0 = 0.0, travel = 0.0;
  if (arc_length) {
    s0 = lon.s0;
    travel = std::max(lon.s.back() - s0, 1e-3);
    for (const LateralProfile& lat : lateral)
      in_arc.push_back(quintic_from_boundary(start.d0, start.d0_s, 0.0, lat.end_offset, 0.0, 0.0, travel));
  }
  for (std::size_t k = 0; k < steps; ++k) {
    const ReferencePoint& ref = lon.ref[k];
    const double u = std::clamp(lon.s[k] - s0, 0.0, travel);
    for (std::size_t j = 0; j < lateral.size(); ++j) {
      CartesianState cart;
      TrajectoryState& st = batch[j].states[k];
      st.t = times[k];
      st.s = lon.s[k];
      bool ok;
      if (arc_length) {
        const QuinticPolynomial& q = in_arc[j];
        st.d = q.value(u);
        ok = frenet_to_cartesian_arc(ref, lon.s_d[k], lon.s_dd[k], st.d, q.d1(u), q.d2(u), cart);
      } else {
        const LateralProfile& lat = lateral[j];
        st.d = lat.d[k];
        ok = frenet_to_cartesian(ref, {lon.s[k], lon.s_d[k], lon.s_dd[k], lat.d[k], lat.d_d[k], lat.d_dd[k]}, cart);
      }
      if (!ok) {
        if (batch[j].reject_step < 0) batch[j].reject_step = static_cast<int>(k);
        st.position = ref.position;
        continue;
      }
      set_state(st, cart);
    }
  }
  return batch;
}

// Environmental checks over the whole horizon first, then kinematic ones step by step;
// the first failure is the candidate's reason.
// The curvature check also measures the candidate as the benchmark's audit will: the cubic
// spline through its positions at the benchmark's steps (`audit_dt`), so that between steps
// and at low speed the generator is never more lenient than the audit.
struct SplineCheck {
  double audit_dt = 0.1;
  std::size_t audit_steps = 0;
  bool same_grid = true;  // the candidate's states are those positions
  std::vector<Vec2> points;
  std::vector<double> scratch;
};

void check_constraints(Candidate& c, const LongitudinalProfile& lon, const LaneMap& map,
                       const std::vector<ObstacleBox>& obstacles, const ConstraintSettings& cs, bool check_surface,
                       SplineCheck& spline) {
  const int singular_at = c.reject_step;
  c.reject_step = -1;
  auto reject = [&](RejectReason r, std::size_t k) {
    c.reason = r;
    c.reject_step = static_cast<int>(k);
  };
  const std::size_t steps = c.states.size();
  if (cs.environment) {
    for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
      if (check_surface && !map.on_road_surface(c.states[k].position)) reject(RejectReason::OffRoad, k);
      for (const ObstacleBox& box : obstacles)
        if (c.feasible() && box.contains(c.states[k].position)) reject(RejectReason::Obstacle, k);
    }
  }
  for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
    const TrajectoryState& st = c.states[k];
    if (static_cast<int>(k) == singular_at) reject(RejectReason::Singular, k);
    else if (lon.s_d[k] < -kReverseSpeed) reject(RejectReason::Reverse, k);
    else if (st.speed > cs.max_speed) reject(RejectReason::Speed, k);
    else if (std::abs(st.accel) > cs.max_accel) reject(RejectReason::Acceleration, k);
    else if (std::abs(st.kappa) > cs.max_curvature) reject(RejectReason::Curvature, k);
  }
  if (!c.feasible() || spline.audit_steps < 3) return;
  const std::size_t n = spline.audit_steps;
  const Vec2* points = spline.points.data();
  if (spline.same_grid) {
    for (std::size_t k = 0; k < n; ++k) spline.points[k] = c.states[k].position;
  } else {
    for (std::size_t k = 0; k < n; ++k) spline.points[k] = position_at(c, spline.audit_dt * static_cast<double>(k + 1));
  }
  double* kappa = spline.scratch.data() + 3 * n;
  spline_curvature(points, n, kappa, spline.scratch.data());
  std::size_t knot = 0;
  while (knot < n && !(kappa[knot] > cs.max_curvature)) ++knot;
  if (knot < n) {
    // Reported at the candidate's own step nearest to the first knot over the limit.
    const double t = spline.audit_dt * static_cast<double>(knot + 1);
    std::size_t k = 0;
    while (k + 1 < steps && c.states[k].t < t - 1e-9) ++k;
    reject(RejectReason::Curvature, k);
  }
}

// What every path of one sample shares.
struct SampleContext {
  const SamplingSettings& sp;
  const ConstraintSettings& cs;
  const LaneMap& map;
  double horizon = 3.0;
  std::vector<double> times;
  std::vector<ObstacleBox> obstacles;
  SplineCheck spline;
  LongitudinalProfile lon;
};

// Samples and checks every candidate on one path; appends the path, its summary and its
// candidates to `out`.
void sample_path(CandidateSet& out, LanePath&& path, SampleContext& ctx) {
  const SamplingSettings& sp = ctx.sp;
  const double T = ctx.horizon;
  const ReferencePath& ref = path.reference;
  const PathProjection foot = ref.project(out.state.position);
  FrenetState f0;
  const CartesianState c0{out.state.position, out.state.heading, out.state.speed, 0.0, 0.0};
  PathSummary summary{path.lanes, path.root, path.origin, false, foot.s, 0, 0};
  if (!cartesian_to_frenet(foot.reference, c0, f0)) {
    // Target across the path or at its centre of curvature: nothing can be sampled.
    out.paths.push_back(summary);
    out.references.push_back(std::move(path));
    return;
  }
  f0.s = foot.s;
  const bool arc_length = f0.s_d < sp.low_speed;
  summary.arc_length_lateral = arc_length;
  LateralStart start;
  start.d0 = f0.d;
  start.d0_t = f0.d_d;
  // dd/ds from the heading relative to the path, defined even for a car standing still.
  start.d0_s = (1.0 - foot.reference.kappa * f0.d) * std::tan(wrap_angle(out.state.heading - foot.reference.heading));

  std::vector<LateralProfile> lateral;
  for (double dj : end_offsets(f0.d, sp)) {
    LateralProfile lp{dj, {}, {}, {}};
    if (!arc_length) {
      // Quintic in time from [d0, d0', 0] to [d_j, 0, 0].
      const QuinticPolynomial q = quintic_from_boundary(start.d0, start.d0_t, 0.0, dj, 0.0, 0.0, T);
      for (double t : ctx.times) {
        lp.d.push_back(q.value(t));
        lp.d_d.push_back(q.d1(t));
        lp.d_dd.push_back(q.d2(t));
      }
    }
    lateral.push_back(std::move(lp));
  }
  // Longitudinal profiles: quartic from [s0, s0', 0] to [v_i, 0].
  const double v_lo = std::max(0.0, f0.s_d - sp.speed_span * T);
  const double v_hi = std::max(v_lo, std::min(sp.speed_cap, f0.s_d + sp.speed_span * T));
  const std::vector<double> speeds = linspace(v_lo, v_hi, sp.speed_count);
  const std::size_t path_index = out.paths.size();
  LongitudinalProfile& lon = ctx.lon;  // reused: its buffers keep their capacity
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const QuarticPolynomial q = quartic_from_boundary(f0.s, f0.s_d, 0.0, speeds[i], 0.0, T);
    lon.end_speed = speeds[i];
    lon.s0 = f0.s;
    lon.s.clear();
    lon.s_d.clear();
    lon.s_dd.clear();
    lon.ref.clear();
    for (double t : ctx.times) {
      lon.s.push_back(q.value(t));
      lon.s_d.push_back(q.d1(t));
      lon.s_dd.push_back(q.d2(t));
      lon.ref.push_back(ref.at(lon.s.back()));
    }
    std::vector<Candidate> batch = combine(lon, lateral, start, arc_length, ctx.times, path_index, i);
    for (Candidate& c : batch) {
      check_constraints(c, lon, ctx.map, ctx.obstacles, ctx.cs, out.road_surface_checked, ctx.spline);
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

CandidateSet run_generator(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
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
  PathSearchResult search = search_paths(*scene.map, out.state.position, out.state.heading, history, settings.paths);
  out.timing.paths_ms = ms_since(paths_start);
  out.lane_failure = search.failure;

  const auto sampling_start = Clock::now();
  const SamplingSettings& sp = settings.sampling;
  const ConstraintSettings& cs = settings.constraints;
  SampleContext ctx{sp, cs, *scene.map, settings.horizon_s, {}, {}, {}, {}};
  const double T = settings.horizon_s;
  const std::size_t steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(T / sp.dt)));
  ctx.times.resize(steps);
  for (std::size_t k = 0; k < steps; ++k) ctx.times[k] = sp.dt * static_cast<double>(k + 1);
  if (cs.environment) ctx.obstacles = static_obstacles(scene, sample, cs);
  out.road_surface_checked = cs.environment && scene.map->on_road_surface(out.state.position);
  ctx.spline.audit_dt = scene.dt;
  ctx.spline.audit_steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(T / scene.dt)));
  ctx.spline.same_grid = std::abs(scene.dt - sp.dt) < 1e-9 && ctx.spline.audit_steps == steps;
  ctx.spline.points.resize(ctx.spline.audit_steps);
  ctx.spline.scratch.resize(4 * ctx.spline.audit_steps);

  const std::size_t per_path = sp.speed_count * sp.offset_count;
  out.feasible.reserve(per_path * (search.paths.size() + 1));
  out.rejected.reserve(per_path * (search.paths.size() + 1));
  for (LanePath& path : search.paths) sample_path(out, std::move(path), ctx);
  if (out.feasible.empty() && sp.state_fallback) {
    // Off the lane graph, or no lane path drivable: a reference from the target's own state.
    sample_path(out,
                state_reference_path(out.state.position, out.state.heading, out.state.speed, out.state.yaw_rate,
                                     cs.max_curvature, settings.paths),
                ctx);
  }
  out.timing.sampling_ms = ms_since(sampling_start);
  out.timing.total_ms = ms_since(start);
  if (out.feasible.empty())
    out.failure = out.paths.empty() ? search.failure : "no candidate satisfies the constraints";
  return out;
}

}  // namespace

CandidateSet generate_candidates(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
  CandidateSet out = run_generator(scene, sample, settings);
  out.truth = audit_truth(scene, sample, settings);
  return out;
}

}  // namespace prime
