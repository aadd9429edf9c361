#include "generator/candidates.h"
#include "params/param_binding.h"

#include "generator/polynomial.h"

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

std::size_t CandidateSet::reachable_paths() const {
  return static_cast<std::size_t>(std::count_if(paths.begin(), paths.end(), [](const PathSummary& p) { return p.reachable(); }));
}

bool is_environmental(RejectReason r) { return r == RejectReason::OffRoad || r == RejectReason::Obstacle; }

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A static obstacle's footprint, an oriented box already grown by the clearance margin.
struct ObstacleBox {
  Vec2 centre;
  double cos_h, sin_h, half_length, half_width;
  bool contains(const Vec2& p) const {
    const Vec2 r = p - centre;
    const double along = r.x() * cos_h + r.y() * sin_h;
    const double across = -r.x() * sin_h + r.y() * cos_h;
    return std::abs(along) <= half_length && std::abs(across) <= half_width;
  }
};

std::vector<ObstacleBox> static_obstacles(const Scene& scene, const PredictionSample& sample,
                                          const ConstraintSettings& c) {
  std::vector<ObstacleBox> boxes;
  for (const Track& t : scene.tracks) {
    if (t.id == sample.target_id || sample.t0 >= t.steps() || !t.valid[sample.t0]) continue;
    const bool is_static = t.type == AgentType::Static;
    const bool parked = c.parked_as_obstacles && is_vehicle(t.type) &&
                        t.valid_over(sample.first_step(), sample.t0) &&
                        t.max_displacement(sample.first_step(), sample.t0) < 0.3;
    if (!is_static && !parked) continue;
    const double heading = t.has_heading ? t.heading[sample.t0] : 0.0;
    const AgentSize size = t.size.value_or(is_static ? AgentSize{0.5, 0.5} : AgentSize{4.5, 1.9});
    boxes.push_back({t.position[sample.t0], std::cos(heading), std::sin(heading),
                     0.5 * size.length + c.obstacle_margin, 0.5 * size.width + c.obstacle_margin});
  }
  return boxes;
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

// Every lateral profile on one longitudinal profile. Step-major, so each reference point
// is loaded once for all the lateral profiles that use it. A state the conversion refuses
// keeps the reference position and marks the candidate with reject_step (reason Singular
// is set by check_constraints).
std::vector<Candidate> combine(const LongitudinalProfile& lon, const std::vector<LateralProfile>& lateral,
                               const std::vector<double>& times, std::size_t path, std::size_t speed_index) {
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
  for (std::size_t k = 0; k < steps; ++k) {
    const ReferencePoint& ref = lon.ref[k];
    for (std::size_t j = 0; j < lateral.size(); ++j) {
      const LateralProfile& lat = lateral[j];
      const FrenetState fs{lon.s[k], lon.s_d[k], lon.s_dd[k], lat.d[k], lat.d_d[k], lat.d_dd[k]};
      CartesianState cart;
      TrajectoryState& st = batch[j].states[k];
      st.t = times[k];
      st.s = fs.s;
      st.d = fs.d;
      if (!frenet_to_cartesian(ref, fs, cart)) {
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
void check_constraints(Candidate& c, const LongitudinalProfile& lon, const LaneMap& map,
                       const std::vector<ObstacleBox>& obstacles, const ConstraintSettings& cs) {
  const int singular_at = c.reject_step;
  c.reject_step = -1;
  auto reject = [&](RejectReason r, std::size_t k) {
    c.reason = r;
    c.reject_step = static_cast<int>(k);
  };
  const std::size_t steps = c.states.size();
  if (cs.environment) {
    for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
      if (!map.on_road_surface(c.states[k].position)) reject(RejectReason::OffRoad, k);
      for (const ObstacleBox& box : obstacles)
        if (c.feasible() && box.contains(c.states[k].position)) reject(RejectReason::Obstacle, k);
    }
  }
  for (std::size_t k = 0; k < steps && c.feasible(); ++k) {
    const TrajectoryState& st = c.states[k];
    if (static_cast<int>(k) == singular_at) reject(RejectReason::Singular, k);
    else if (lon.s_d[k] < -0.05) reject(RejectReason::Reverse, k);
    else if (st.speed > cs.max_speed) reject(RejectReason::Speed, k);
    else if (std::abs(st.accel) > cs.max_accel) reject(RejectReason::Acceleration, k);
    else if (std::abs(st.kappa) > cs.max_curvature) reject(RejectReason::Curvature, k);
  }
}

}  // namespace

CandidateSet generate_candidates(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings) {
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
    PathSummary summary{path.lanes, path.root, foot.s, 0, 0};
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
      std::vector<Candidate> batch = combine(longitudinal[i], lateral, times, out.paths.size(), i);
      for (Candidate& c : batch) {
        check_constraints(c, longitudinal[i], map, obstacles, cs);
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

}  // namespace prime
