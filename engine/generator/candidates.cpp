#include "generator/candidates.h"
#include "params/param_binding.h"

#include "generator/coverage.h"
#include "generator/feasibility.h"
#include "generator/polynomial.h"
#include "generator/truth_audit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
      {"sampling.turn_in_share", &S::turn_in_share, 0.05, 1.0, 0.05, "share", "A d(s) profile turns onto its path's heading over at least the distance that keeps that turn within this share of the curvature limit"},
      {"sampling.state_fallback", &S::state_fallback, 0, 1, 1, "bool", "Targets with no feasible lane candidate get a reference path from their own heading and turn rate (and where every candidate leaves the mapped road surface, off-road is not judged)"},
      {"sampling.state_beside_lanes", &S::state_beside_lanes, 0, 1, 1, "bool", "The reference from the target's own state is sampled beside the lane paths where it parts from every reachable one within the distance the candidates drive"},
      {"sampling.stop_profiles", &S::stop_profiles, 0, 1, 1, "bool", "End speeds below zero become profiles that stop before the horizon (the grid of end positions goes on)"},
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
      {"constraints.reverse_distance", &S::reverse_distance, 0.0, 20.0, 0.5, "m", "Backing up at most this far over the horizon is driving, not reverse (0: any reversing is rejected)"},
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

// The sampled end offsets: d_lane / 2 either side, with the one nearest the current offset
// moved onto it, so that keeping the current offset is always a candidate (the only one a
// car about to stop, or pulling away, can drive without bending hard). Only within that
// span: a current offset beyond it means the target drives in another lane, whose own path
// holds that candidate; a copy on this path (d held at, say, -3.5 m) duplicates it under
// another Frenet context, and with those copies the evaluator stopped learning
// (tests/evaluator/training_test.cpp).
// The largest |g''(x)| over [0, 1] of g(x) = x - 6 x^3 + 8 x^4 - 3 x^5, the quintic from
// slope 1 to rest (g(0) = g(1) = 0, g'(0) = 1, g'(1) = g''(0) = g''(1) = 0); at x = 0.2427.
constexpr double kTurnInBend = 3.9403;

std::vector<double> end_offsets(double d0, const SamplingSettings& sp) {
  std::vector<double> v = linspace(-0.5 * sp.lane_width, 0.5 * sp.lane_width, sp.offset_count);
  if (v.empty() || std::abs(d0) > 0.5 * sp.lane_width) return v;
  std::size_t nearest = 0;
  for (std::size_t j = 1; j < v.size(); ++j)
    if (std::abs(v[j] - d0) < std::abs(v[nearest] - d0)) nearest = j;
  v[nearest] = d0;
  return v;
}

// A lateral quintic is linear in its end offset d_j (every other boundary value is fixed per
// path, or per longitudinal profile in arc length): d_j = base + d_j * unit, and the same for
// its derivatives. So one basis serves every end offset, and so do the splines of the check.
struct LateralBasis {
  double d = 0.0, d1 = 0.0, d2 = 0.0;     // the profile ending at offset 0
  double de = 0.0, d1e = 0.0, d2e = 0.0;  // per metre of end offset
};

// Everything one path's candidates are made of: per longitudinal profile i and step k the
// arc length, its rates and the reference point under it (looked up once for all lateral
// profiles), and the lateral bases. Candidate (i, j) is index i * offsets + j.
class PathSampling final : public StateBlock {
 public:
  PathSampling(std::size_t steps, std::size_t speeds, std::size_t offsets)
      : StateBlock(steps), steps(steps), speeds(speeds), offsets(offsets) {
    s.resize(speeds * steps);
    s_d.resize(speeds * steps);
    s_dd.resize(speeds * steps);
    inv_s_d.resize(speeds * steps);
    ref.resize(speeds * steps);
    arc.assign(speeds, 0);
    path_checked.assign(speeds, 0);
    stop_time.assign(speeds, 0.0);
    lateral_time.resize(steps);
  }

  const std::size_t steps, speeds, offsets;
  std::vector<double> times, end_speeds, end_offsets;
  std::vector<double> s, s_d, s_dd, inv_s_d;  // per (i, k); inv_s_d = 0 for a (nearly) stopped car
  std::vector<ReferencePoint> ref;            // per (i, k)
  // Per longitudinal profile: lateral profiles d(s) (low speed, stopping) rather than d(t),
  // and the time it comes to rest (0: it does not).
  std::vector<char> arc;
  std::vector<double> stop_time;
  std::vector<LateralBasis> lateral_time;  // d(t), per k
  std::vector<LateralBasis> lateral_arc;   // d(s), per (i, k) (allocated when one profile needs it)
  // For d(s) profiles, the path itself between the steps: `steps` points evenly spread over
  // the distance the profile drives (per (i, m)): the reference there, the lateral basis in
  // arc length, and the step by which the profile has driven that far.
  struct PathPoint {
    ReferencePoint ref;
    LateralBasis lateral;
    std::size_t step = 0;
  };
  std::vector<PathPoint> path_points;
  std::vector<char> path_checked;  // per i: path_points hold its path

  const LateralBasis& basis(std::size_t i, std::size_t k) const {
    return arc[i] ? lateral_arc[i * steps + k] : lateral_time[k];
  }

  // The lateral offset of candidate (i, j) at step k with its slopes in arc length, d' and
  // d''; `stopped_speed` is the speed of a (nearly) stopped car's sideways slide, or -1.
  void lateral_state(std::size_t i, double e, std::size_t k, double& d, double& dp, double& dpp,
                     double& stopped_speed) const {
    if (arc[i]) lateral_state_as<true>(i, e, k, d, dp, dpp, stopped_speed);
    else lateral_state_as<false>(i, e, k, d, dp, dpp, stopped_speed);
  }
  // The same where the caller knows arc[i] (the checks' loop over a candidate's steps).
  template <bool Arc>
  void lateral_state_as(std::size_t i, double e, std::size_t k, double& d, double& dp, double& dpp,
                        double& stopped_speed) const {
    const std::size_t ik = i * steps + k;
    const LateralBasis& b = Arc ? lateral_arc[ik] : lateral_time[k];
    d = b.d + e * b.de;
    stopped_speed = -1.0;
    if (Arc) {
      dp = b.d1 + e * b.d1e;
      dpp = b.d2 + e * b.d2e;
      return;
    }
    // d(t): d' from the time derivatives; a (nearly) stopped vehicle has no defined lateral
    // slope, and by continuity of the sampled profiles it moves along the path.
    const double d_d = b.d1 + e * b.d1e, d_dd = b.d2 + e * b.d2e;
    const double inv = inv_s_d[ik];
    dp = d_d * inv;
    dpp = (d_dd - dp * s_dd[ik]) * inv * inv;
    if (inv == 0.0) stopped_speed = std::abs(d_d);
  }

  // State k of candidate (i, j); false where the conversion is singular (on the reference's
  // centre of curvature). `d` gets the lateral offset either way.
  bool convert(std::size_t i, double e, std::size_t k, CartesianState& out, double& d) const {
    const std::size_t ik = i * steps + k;
    double dp, dpp, stopped_speed;
    lateral_state(i, e, k, d, dp, dpp, stopped_speed);
    if (!frenet_to_cartesian_arc(ref[ik], s_d[ik], s_dd[ik], d, dp, dpp, out)) return false;
    // |s_d| sqrt((1 - kappa_r d)^2 + d'^2) in general; a stopped car may still slide sideways.
    if (stopped_speed >= 0.0) out.speed = stopped_speed;
    return true;
  }

 protected:
  void fill(std::vector<TrajectoryState>& out) const override {
    out.resize(speeds * offsets * steps);
    TrajectoryState* st = out.data();
    for (std::size_t i = 0; i < speeds; ++i)
      for (std::size_t j = 0; j < offsets; ++j)
        for (std::size_t k = 0; k < steps; ++k, ++st) {
          CartesianState cart;
          st->t = times[k];
          st->s = s[i * steps + k];
          if (convert(i, end_offsets[j], k, cart, st->d)) {
            st->position = cart.position;
            st->heading = cart.heading;
            st->speed = cart.speed;
            st->accel = cart.accel;
            st->kappa = cart.kappa;
          } else {
            st->position = ref[i * steps + k].position;  // rejected as Singular at this step
          }
        }
  }
};

// Two doubles, each operation rounded as the scalar one is (IEEE: no fused multiply-add, no
// reordering): SSE2 registers where there are, else a plain pair.
struct Lanes2 {
#if defined(__SSE2__)
  __m128d v;
  static Lanes2 load(const double* p) { return {_mm_loadu_pd(p)}; }
  static Lanes2 all(double x) { return {_mm_set1_pd(x)}; }
  void store(double* p) const { _mm_storeu_pd(p, v); }
  friend Lanes2 operator+(Lanes2 a, Lanes2 b) { return {_mm_add_pd(a.v, b.v)}; }
  friend Lanes2 operator-(Lanes2 a, Lanes2 b) { return {_mm_sub_pd(a.v, b.v)}; }
  friend Lanes2 operator*(Lanes2 a, Lanes2 b) { return {_mm_mul_pd(a.v, b.v)}; }
  friend Lanes2 operator/(Lanes2 a, Lanes2 b) { return {_mm_div_pd(a.v, b.v)}; }
  friend Lanes2 sqrt(Lanes2 a) { return {_mm_sqrt_pd(a.v)}; }
  // Bit k set where a's lane k > b's (false for NaN, as the scalar comparison).
  friend int greater(Lanes2 a, Lanes2 b) { return _mm_movemask_pd(_mm_cmpgt_pd(a.v, b.v)); }
#else
  double v[2];
  static Lanes2 load(const double* p) { return {{p[0], p[1]}}; }
  static Lanes2 all(double x) { return {{x, x}}; }
  void store(double* p) const { p[0] = v[0], p[1] = v[1]; }
  friend Lanes2 operator+(Lanes2 a, Lanes2 b) { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
  friend Lanes2 operator-(Lanes2 a, Lanes2 b) { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
  friend Lanes2 operator*(Lanes2 a, Lanes2 b) { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
  friend Lanes2 operator/(Lanes2 a, Lanes2 b) { return {{a.v[0] / b.v[0], a.v[1] / b.v[1]}}; }
  friend Lanes2 sqrt(Lanes2 a) { return {{std::sqrt(a.v[0]), std::sqrt(a.v[1])}}; }
  friend int greater(Lanes2 a, Lanes2 b) { return (a.v[0] > b.v[0]) | (a.v[1] > b.v[1]) << 1; }
#endif
};

// The curvature check measures a candidate as the benchmark's audit will: the cubic spline
// through its positions at the benchmark's steps (`audit_dt`), parametrised by chord length
// (spline_first_over in feasibility.h), so that between steps and at low speed the
// generator is never more lenient than the audit. Positions are linear in the end offset
// (p = u + d_j w): u and w are made once per longitudinal profile. The splines of its
// lateral profiles that pass every other check are then solved together: the same
// arithmetic as spline_first_over, offset by offset, but the offsets' independent divisions
// overlap instead of waiting on each other along one tridiagonal solve.
struct SplineCheck {
  double audit_dt = 0.1;
  std::size_t audit_steps = 0;
  bool same_grid = true;  // the candidate's states are those positions
  struct Tap {            // audit knot m = (1 - w) state k0 + w state k1, as position_at reads
    std::size_t k0 = 0, k1 = 0;
    double w = 0.0;
  };
  std::vector<Tap> taps;
  std::vector<Vec2> u, w, step_u, step_w, points;
  // Per knot and batch slot (see check): positions, chords, slopes, Thomas factors,
  // second derivatives.
  std::vector<double> px, py, h, dx, dy, cp, mx, my;
  std::vector<int> first;  // per offset: first knot over the limit, -1 if none
  std::vector<int> close;  // per slot pair: bit b set where slot b has a chord below kSplineMinChord
  std::vector<std::size_t> active, batch;  // offsets to check; those solved together
  SplineScratch scratch;

  void resize(std::size_t steps, std::size_t offsets) {
    for (auto* v : {&u, &w, &points}) v->resize(audit_steps);
    for (auto* v : {&step_u, &step_w}) v->resize(steps);
    for (auto* v : {&px, &py, &h, &dx, &dy, &cp, &mx, &my}) v->resize(audit_steps * (offsets + 1));
    first.resize(offsets);
    close.resize(offsets / 2 + 1);
    active.reserve(offsets);
    batch.reserve(offsets);
    scratch.reserve(audit_steps);
  }

  // The first knot over `limit` of the lateral profiles `active` on longitudinal profile i.
  void check(const PathSampling& ps, std::size_t i, double limit) {
    const std::size_t n = audit_steps;
    for (std::size_t k = 0; k < ps.steps; ++k) {
      const ReferencePoint& r = ps.ref[i * ps.steps + k];
      const LateralBasis& b = ps.basis(i, k);
      const Vec2 normal(-r.sin_heading, r.cos_heading);
      step_u[k] = r.position + b.d * normal;
      step_w[k] = b.de * normal;
    }
    for (std::size_t m = 0; m < n; ++m) {
      if (same_grid) {
        u[m] = step_u[m];
        w[m] = step_w[m];
      } else {
        const Tap& t = taps[m];
        u[m] = step_u[t.k0] + t.w * (step_u[t.k1] - step_u[t.k0]);
        w[m] = step_w[t.k0] + t.w * (step_w[t.k1] - step_w[t.k0]);
      }
    }
    // The offsets are solved together, slot b of the batch at [m * stride + b] for knot m.
    // Slots go in pairs (Lanes2): an odd batch repeats its last slot in one that nobody
    // reads. Those whose positions come within kSplineMinChord of each other (a stop) leave
    // points out of their spline: the solve flags them, and they are judged one by one.
    const std::size_t stride = active.size() + active.size() % 2;
    double* __restrict xs = px.data();
    double* __restrict ys = py.data();
    batch.clear();
    // With fewer than five points the batch's not-a-knot rows do not apply: one by one.
    if (n < 5) {
      for (const std::size_t j : active) {
        for (std::size_t m = 0; m < n; ++m) points[m] = u[m] + ps.end_offsets[j] * w[m];
        first[j] = spline_first_over(points.data(), n, limit, scratch);
      }
      return;
    }
    for (const std::size_t j : active) {
      const double e = ps.end_offsets[j];
      const std::size_t slot = batch.size();
      for (std::size_t m = 0; m < n; ++m) {  // u + e w, as Vec2 arithmetic makes it
        xs[m * stride + slot] = u[m].x() + e * w[m].x();
        ys[m * stride + slot] = u[m].y() + e * w[m].y();
      }
      batch.push_back(j);
    }
    const std::size_t nb = batch.size() + batch.size() % 2;
    if (nb > batch.size())
      for (std::size_t m = 0; m < n; ++m) {
        xs[m * stride + nb - 1] = xs[m * stride + nb - 2];
        ys[m * stride + nb - 1] = ys[m * stride + nb - 2];
      }
    // The solve with its loops over slot pairs unrolled for the usual batch sizes.
    switch (nb / 2) {
      case 1: solve<1>(n, stride, nb, limit); break;
      case 2: solve<2>(n, stride, nb, limit); break;
      case 3: solve<3>(n, stride, nb, limit); break;
      case 4: solve<4>(n, stride, nb, limit); break;
      case 5: solve<5>(n, stride, nb, limit); break;
      default: solve<0>(n, stride, nb, limit);
    }
    // A slot two of whose points come within kSplineMinChord (a stop) leaves points out of
    // its spline: judged again by itself (the batch's verdict for it is discarded).
    for (std::size_t b = 0; b < batch.size(); ++b) {
      if (!(close[b / 2] >> (b % 2) & 1)) continue;
      const std::size_t j = batch[b];
      for (std::size_t m = 0; m < n; ++m) points[m] = u[m] + ps.end_offsets[j] * w[m];
      first[j] = spline_first_over(points.data(), n, limit, scratch);
    }
  }

  // The splines of the batch (nb slots at [m * stride + b], padded to pairs): each slot's
  // first knot over `limit` into `first`. Pairs = nb / 2, or 0 where only known at run time.
  template <std::size_t Pairs>
  void solve(std::size_t n, std::size_t stride, std::size_t nb_run, double limit) {
    const std::size_t nb = Pairs ? 2 * Pairs : nb_run;
    const double* __restrict xs = px.data();
    const double* __restrict ys = py.data();
    // Raw pointers: the vectors cannot alias, which the compiler cannot know of members.
    double* __restrict hs = h.data();
    double* __restrict sx = dx.data();
    double* __restrict sy = dy.data();
    double* __restrict cps = cp.data();
    double* __restrict mxs = mx.data();
    double* __restrict mys = my.data();
    // The arithmetic of solve_chordal_spline (feasibility.cpp), two slots at a time, each
    // operation as the scalar code rounds it. The chords of knot m are made just before the
    // elimination's row m needs them, and each knot's curvature as soon as back substitution
    // has its second derivatives: the elimination and the substitution are chains from row to
    // row, and the chords and curvatures (independent per knot) fill their waits.
    using L = Lanes2;
    const L one = L::all(1.0), two = L::all(2.0), six = L::all(6.0);
    // Per slot pair, the slots with a squared chord below kSplineMinChord^2 (as squaredNorm
    // of the points' difference computes it).
    const L min_chord2 = L::all(kSplineMinChord * kSplineMinChord);
    for (std::size_t p = 0; p < nb / 2; ++p) close[p] = 0;
    auto chords = [&](std::size_t m) {
      for (std::size_t c = m * stride; c < m * stride + nb; c += 2) {
        const L ex = L::load(xs + c + stride) - L::load(xs + c), ey = L::load(ys + c + stride) - L::load(ys + c);
        const L q = ex * ex + ey * ey;
        close[(c - m * stride) / 2] |= greater(min_chord2, q);
        const L inv = one / sqrt(q);
        (q * inv).store(hs + c);
        (ex * inv).store(sx + c);
        (ey * inv).store(sy + c);
      }
    };
    chords(0);
    chords(1);
    for (std::size_t b = 0; b < nb; b += 2) {  // row 1
      const L h0 = L::load(hs + b), h1 = L::load(hs + stride + b);
      const L inv = h1 / ((h0 + h1) * (h0 + two * h1));
      ((h1 - h0) * (h1 + h0) / h1 * inv).store(cps + stride + b);
      (six * (L::load(sx + stride + b) - L::load(sx + b)) * inv).store(mxs + stride + b);
      (six * (L::load(sy + stride + b) - L::load(sy + b)) * inv).store(mys + stride + b);
    }
    for (std::size_t m = 2; m + 2 < n; ++m) {  // rows 2 .. n-3
      chords(m);
      for (std::size_t b = 0; b < nb; b += 2) {
        const std::size_t c = m * stride + b, l = c - stride;
        const L hl = L::load(hs + l), hc = L::load(hs + c);
        const L inv = one / (two * (hl + hc) - hl * L::load(cps + l));
        (hc * inv).store(cps + c);
        ((six * (L::load(sx + c) - L::load(sx + l)) - hl * L::load(mxs + l)) * inv).store(mxs + c);
        ((six * (L::load(sy + c) - L::load(sy + l)) - hl * L::load(mys + l)) * inv).store(mys + c);
      }
    }
    chords(n - 2);
    for (std::size_t b = 0; b < nb; b += 2) {  // row n-2
      const std::size_t c = (n - 2) * stride + b, l = c - stride;
      const L ha = L::load(hs + (n - 3) * stride + b), hb = L::load(hs + (n - 2) * stride + b);
      const L lo = (ha - hb) * (ha + hb) / ha;
      const L inv = one / ((ha + hb) * (two * ha + hb) / ha - lo * L::load(cps + l));
      ((six * (L::load(sx + c) - L::load(sx + l)) - lo * L::load(mxs + l)) * inv).store(mxs + c);
      ((six * (L::load(sy + c) - L::load(sy + l)) - lo * L::load(mys + l)) * inv).store(mys + c);
    }
    // The curvature at knot m of every slot, as spline_first_over judges it (tangent, then
    // |t x M|^2 against limit^2 |t|^6 where |t|^2 > 1e-12); knots come last to first, so
    // each slot keeps the lowest knot over the limit.
    const L limit2 = L::all(limit * limit), tiny = L::all(1e-12);
    const int none = static_cast<int>(n);
    for (std::size_t b = 0; b < batch.size(); ++b) first[batch[b]] = none;
    auto curvature = [&](std::size_t m) {
      for (std::size_t b = 0; b < nb; b += 2) {
        const std::size_t c = m * stride + b;
        L tx, ty;
        if (m + 1 < n) {
          tx = L::load(sx + c) - L::load(hs + c) * (two * L::load(mxs + c) + L::load(mxs + c + stride)) / six;
          ty = L::load(sy + c) - L::load(hs + c) * (two * L::load(mys + c) + L::load(mys + c + stride)) / six;
        } else {
          const std::size_t l = c - stride;
          tx = L::load(sx + l) + L::load(hs + l) * (L::load(mxs + l) + two * L::load(mxs + c)) / six;
          ty = L::load(sy + l) + L::load(hs + l) * (L::load(mys + l) + two * L::load(mys + c)) / six;
        }
        const L speed2 = tx * tx + ty * ty;
        const L cross = tx * L::load(mys + c) - ty * L::load(mxs + c);
        const int over = greater(speed2, tiny) & greater(cross * cross, limit2 * speed2 * speed2 * speed2);
        if (over == 0) continue;
        for (std::size_t k = 0; k < 2 && b + k < batch.size(); ++k)
          if (over >> k & 1) first[batch[b + k]] = static_cast<int>(m);
      }
    };
    for (std::size_t m = n - 2; m-- > 1;) {  // back substitution
      for (std::size_t b = 0; b < nb; b += 2) {
        const std::size_t c = m * stride + b;
        const L f = L::load(cps + c);
        (L::load(mxs + c) - f * L::load(mxs + c + stride)).store(mxs + c);
        (L::load(mys + c) - f * L::load(mys + c + stride)).store(mys + c);
      }
      if (m + 3 == n) {
        for (std::size_t b = 0; b < nb; b += 2) {  // the not-a-knot end at knot n-1
          const L ha = L::load(hs + (n - 3) * stride + b), hb = L::load(hs + (n - 2) * stride + b);
          const std::size_t e = (n - 1) * stride + b;
          (((ha + hb) * L::load(mxs + e - stride) - hb * L::load(mxs + e - 2 * stride)) / ha).store(mxs + e);
          (((ha + hb) * L::load(mys + e - stride) - hb * L::load(mys + e - 2 * stride)) / ha).store(mys + e);
        }
        curvature(n - 1);
      }
      curvature(m + 1);  // its second derivatives and the next knot's are final now
    }
    for (std::size_t b = 0; b < nb; b += 2) {  // the not-a-knot end at knot 0
      const L h0 = L::load(hs + b), h1 = L::load(hs + stride + b);
      (((h0 + h1) * L::load(mxs + stride + b) - h0 * L::load(mxs + 2 * stride + b)) / h1).store(mxs + b);
      (((h0 + h1) * L::load(mys + stride + b) - h0 * L::load(mys + 2 * stride + b)) / h1).store(mys + b);
    }
    curvature(1);
    curvature(0);
    for (const std::size_t j : batch)
      if (first[j] == none) first[j] = -1;
  }
};

// What every path of one sample shares.
struct SampleContext {
  const SamplingSettings& sp;
  const ConstraintSettings& cs;
  const LaneMap& map;
  double horizon = 3.0;
  bool check_surface = true;
  std::vector<double> times;
  std::vector<ObstacleBox> obstacles;
  SplineCheck spline;
  std::vector<Candidate> profile;  // one longitudinal profile's candidates while they are checked
};

// The kinematic limits on one state (speed, |acceleration| along the path, |curvature|),
// compared in squared form and multiplied through by the powers of hyp and (1 - kappa_r d)
// that the state's formulas divide by (frenet.h), so a step costs no division and no root:
// with A = d'' (1 - kappa_r d) + (kappa_r d)' d' = delta' hyp^2,
//   accel (1 - kappa_r d) hyp = s_dd (1 - kappa_r d) hyp^2 + s_d^2 (d' A - (kappa_r d)' hyp^2),
//   kappa hyp^3 = A + kappa_r hyp^2.
// Mathematically the comparisons of frenet_to_cartesian_arc's values with the limits.
struct StepLimits {
  double speed2, accel2, kappa2;  // squared limits

  RejectReason check(const ReferencePoint& ref, double s_d, double s_dd, double d, double dp, double dpp,
                     double stopped_speed) const {
    const double one_minus = 1.0 - ref.kappa * d;
    if (!(one_minus > 1e-6)) return RejectReason::Singular;
    const double kappa_r_d_prime = ref.dkappa * d + ref.kappa * dp;
    const double hyp2 = one_minus * one_minus + dp * dp;
    const double speed_sq = stopped_speed >= 0.0 ? stopped_speed * stopped_speed : s_d * s_d * hyp2;
    if (speed_sq > speed2) return RejectReason::Speed;
    const double a = dpp * one_minus + kappa_r_d_prime * dp;
    const double scaled = s_dd * one_minus * hyp2 + s_d * s_d * (dp * a - kappa_r_d_prime * hyp2);
    if (scaled * scaled > accel2 * one_minus * one_minus * hyp2) return RejectReason::Acceleration;
    const double bend = a + ref.kappa * hyp2;
    if (bend * bend > kappa2 * hyp2 * hyp2 * hyp2) return RejectReason::Curvature;
    return RejectReason::None;
  }
};

// The path of a d(s) profile between the steps, for candidate c that passed every step:
// kappa hyp^3 = d'' (1 - kappa_r d) + (kappa_r d)' d' + kappa_r hyp^2 (frenet.h), squared
// against the limit. True where it passes and the spline audit is left to judge it.
bool check_path_between_steps(Candidate& c, const PathSampling& ps, std::size_t i, const SampleContext& ctx) {
  if (ps.path_checked[i]) {
    const double e = ps.end_offsets[c.offset_index];
    const double limit2 = ctx.cs.max_curvature * ctx.cs.max_curvature;
    for (std::size_t m = 0; m < ps.steps; ++m) {
      const PathSampling::PathPoint& pt = ps.path_points[i * ps.steps + m];
      const LateralBasis& b = pt.lateral;
      const double d = b.d + e * b.de, dp = b.d1 + e * b.d1e, dpp = b.d2 + e * b.d2e;
      const double one_minus = 1.0 - pt.ref.kappa * d;
      if (!(one_minus > 1e-6)) {
        c.reason = RejectReason::Singular;
        c.reject_step = static_cast<int>(pt.step);
        return false;
      }
      const double hyp2 = one_minus * one_minus + dp * dp;
      const double bend = dpp * one_minus + (pt.ref.dkappa * d + pt.ref.kappa * dp) * dp + pt.ref.kappa * hyp2;
      if (bend * bend > limit2 * hyp2 * hyp2 * hyp2) {
        c.reason = RejectReason::Curvature;
        c.reject_step = static_cast<int>(pt.step);
        return false;
      }
    }
  }
  return ctx.spline.audit_steps >= 3;
}

// Every check of candidate (i, j) at its steps, step by step with early exit (see
// RejectReason); true where it passes them all. Instantiated for what is fixed over a
// longitudinal profile (d(s) or d(t); the road surface judged; static obstacles around),
// so that the loop over the steps tests none of it.
template <bool Arc, bool Surface, bool Obstacles>
bool check_steps(Candidate& c, const PathSampling& ps, std::size_t i, SampleContext& ctx) {
  const ConstraintSettings& cs = ctx.cs;
  const double e = ps.end_offsets[c.offset_index];
  auto reject = [&](RejectReason r, std::size_t k) {
    c.reason = r;
    c.reject_step = static_cast<int>(k);
    return false;
  };
  const StepLimits limits{cs.max_speed * cs.max_speed, cs.max_accel * cs.max_accel, cs.max_curvature * cs.max_curvature};
  double backed = 0.0;  // distance driven backwards so far
  for (std::size_t k = 0; k < ps.steps; ++k) {
    const std::size_t ik = i * ps.steps + k;
    const ReferencePoint& r = ps.ref[ik];
    double d, dp, dpp, stopped_speed;
    ps.lateral_state_as<Arc>(i, e, k, d, dp, dpp, stopped_speed);
    // As the states are made (frenet_to_cartesian_arc; a singular one keeps the reference's).
    const bool singular = !(1.0 - r.kappa * d > 1e-6);
    const Vec2 p = singular ? r.position : Vec2(r.position + d * Vec2(-r.sin_heading, r.cos_heading));
    if (Surface && off_mapped_road(ctx.map, p)) return reject(RejectReason::OffRoad, k);
    if (Obstacles)
      for (const ObstacleBox& box : ctx.obstacles)
        if (box.contains(p)) return reject(RejectReason::Obstacle, k);
    if (singular) return reject(RejectReason::Singular, k);
    if (ps.s_d[ik] < -kReverseSpeed) {
      backed += -ps.s_d[ik] * (ps.times[k] - (k > 0 ? ps.times[k - 1] : 0.0));
      if (backed > cs.reverse_distance) return reject(RejectReason::Reverse, k);
    }
    if (const RejectReason why = limits.check(r, ps.s_d[ik], ps.s_dd[ik], d, dp, dpp, stopped_speed); why != RejectReason::None)
      return reject(why, k);
  }
  return true;
}

// The same for 2 P candidates of profile i at once, c[0 .. 2 P - 1], two per Lanes2 (lane l
// of pair q is candidate 2 q + l): each lane's arithmetic is check_steps' and
// StepLimits::check's, operation for operation, so each gets the verdict (reason and step)
// it gets alone; the step's shared values (reference point, basis, arc-length rates,
// distance backed up) are read and broadcast once for all of them. The limits are computed
// at every step for every lane and then judged in check_steps' order. Bit m of the result
// is set where c[m] passes every step.
template <std::size_t P, bool Arc, bool Surface, bool Obstacles>
int check_steps_lanes(Candidate* c, const PathSampling& ps, std::size_t i, SampleContext& ctx) {
  using L = Lanes2;
  constexpr int kAll = (1 << (2 * P)) - 1;
  const ConstraintSettings& cs = ctx.cs;
  L e[P];
  for (std::size_t q = 0; q < P; ++q) {
    const double offsets[2] = {ps.end_offsets[c[2 * q].offset_index], ps.end_offsets[c[2 * q + 1].offset_index]};
    e[q] = L::load(offsets);
  }
  const L one = L::all(1.0), regular_margin = L::all(1e-6);
  const L speed2 = L::all(cs.max_speed * cs.max_speed), accel2 = L::all(cs.max_accel * cs.max_accel),
          kappa2 = L::all(cs.max_curvature * cs.max_curvature);
  int alive = kAll;
  double backed = 0.0;  // distance driven backwards so far (the same for every offset)
  for (std::size_t k = 0; k < ps.steps; ++k) {
    const std::size_t ik = i * ps.steps + k;
    const ReferencePoint& r = ps.ref[ik];
    const LateralBasis& b = Arc ? ps.lateral_arc[ik] : ps.lateral_time[k];
    const double s_d = ps.s_d[ik], s_dd = ps.s_dd[ik];
    const double inv = Arc ? 0.0 : ps.inv_s_d[ik];
    const bool stopped = !Arc && inv == 0.0;
    const L bd = L::all(b.d), bde = L::all(b.de), bd1 = L::all(b.d1), bd1e = L::all(b.d1e), bd2 = L::all(b.d2),
            bd2e = L::all(b.d2e);
    const L vinv = L::all(inv), vs_dd = L::all(s_dd), vs_d2 = L::all(s_d * s_d);
    const L kappa = L::all(r.kappa), dkappa = L::all(r.dkappa);
    const L rx = L::all(r.position.x()), ry = L::all(r.position.y()), nx = L::all(-r.sin_heading), ny = L::all(r.cos_heading);
    int singular = 0, speed = 0, accel = 0, curvature = 0;
    double px[2 * P], py[2 * P];
    for (std::size_t q = 0; q < P; ++q) {
      // PathSampling::lateral_state.
      const L d = bd + e[q] * bde;
      L dp, dpp, speed_sq;
      if (Arc) {
        dp = bd1 + e[q] * bd1e;
        dpp = bd2 + e[q] * bd2e;
      } else {
        const L d_d = bd1 + e[q] * bd1e, d_dd = bd2 + e[q] * bd2e;
        dp = d_d * vinv;
        dpp = (d_dd - dp * vs_dd) * vinv * vinv;
        if (stopped) {
          double slide[2];
          d_d.store(slide);
          slide[0] = std::abs(slide[0]), slide[1] = std::abs(slide[1]);
          speed_sq = L::load(slide) * L::load(slide);
        }
      }
      // StepLimits::check.
      const L one_minus = one - kappa * d;
      const L kappa_r_d_prime = dkappa * d + kappa * dp;
      const L hyp2 = one_minus * one_minus + dp * dp;
      if (!stopped) speed_sq = vs_d2 * hyp2;
      const L a = dpp * one_minus + kappa_r_d_prime * dp;
      const L scaled = vs_dd * one_minus * hyp2 + vs_d2 * (dp * a - kappa_r_d_prime * hyp2);
      const L bend = a + kappa * hyp2;
      const int shift = static_cast<int>(2 * q);
      singular |= (~greater(one_minus, regular_margin) & 3) << shift;
      speed |= greater(speed_sq, speed2) << shift;
      accel |= greater(scaled * scaled, accel2 * one_minus * one_minus * hyp2) << shift;
      curvature |= greater(bend * bend, kappa2 * hyp2 * hyp2 * hyp2) << shift;
      if (Surface || Obstacles) {
        (rx + d * nx).store(px + 2 * q);
        (ry + d * ny).store(py + 2 * q);
      }
    }
    // The environment at the state's position (a singular one keeps the reference's).
    int off_road = 0, obstacle = 0;
    if (Surface || Obstacles) {
      for (std::size_t m = 0; m < 2 * P; ++m) {
        const int bit = 1 << m;
        if (!(alive & bit)) continue;
        const Vec2 p = (singular & bit) ? r.position : Vec2(px[m], py[m]);
        if (Surface && off_mapped_road(ctx.map, p)) {
          off_road |= bit;
          continue;
        }
        if (Obstacles)
          for (const ObstacleBox& box : ctx.obstacles)
            if (box.contains(p)) {
              obstacle |= bit;
              break;
            }
      }
    }
    bool reverse = false;
    if (s_d < -kReverseSpeed) {
      backed += -s_d * (ps.times[k] - (k > 0 ? ps.times[k - 1] : 0.0));
      reverse = backed > cs.reverse_distance;
    }
    const int failed = (off_road | obstacle | singular | (reverse ? kAll : 0) | speed | accel | curvature) & alive;
    if (failed == 0) continue;
    for (std::size_t m = 0; m < 2 * P; ++m) {
      const int bit = 1 << m;
      if (!(failed & bit)) continue;
      c[m].reason = (off_road & bit)    ? RejectReason::OffRoad
                    : (obstacle & bit)  ? RejectReason::Obstacle
                    : (singular & bit)  ? RejectReason::Singular
                    : reverse           ? RejectReason::Reverse
                    : (speed & bit)     ? RejectReason::Speed
                    : (accel & bit)     ? RejectReason::Acceleration
                                        : RejectReason::Curvature;
      c[m].reject_step = static_cast<int>(k);
    }
    alive &= ~failed;
    if (alive == 0) break;
  }
  return alive;
}

// Every check of one longitudinal profile's candidates but the spline audit; appends to
// `active` the offsets of those that the audit is left to judge.
template <bool Arc, bool Surface, bool Obstacles>
void check_profile(Candidate* profile, std::size_t count, const PathSampling& ps, std::size_t i, SampleContext& ctx,
                   std::vector<std::size_t>& active) {
  std::size_t j = 0;
  for (; j + 3 < count; j += 4) {
    const int pass = check_steps_lanes<2, Arc, Surface, Obstacles>(profile + j, ps, i, ctx);
    for (std::size_t l = 0; l < 4; ++l)
      if ((pass >> l & 1) && check_path_between_steps(profile[j + l], ps, i, ctx)) active.push_back(j + l);
  }
  for (; j + 1 < count; j += 2) {
    const int pass = check_steps_lanes<1, Arc, Surface, Obstacles>(profile + j, ps, i, ctx);
    for (std::size_t l = 0; l < 2; ++l)
      if ((pass >> l & 1) && check_path_between_steps(profile[j + l], ps, i, ctx)) active.push_back(j + l);
  }
  if (j < count && check_steps<Arc, Surface, Obstacles>(profile[j], ps, i, ctx) &&
      check_path_between_steps(profile[j], ps, i, ctx))
    active.push_back(j);
}

void check_profile_steps(Candidate* profile, std::size_t count, const PathSampling& ps, std::size_t i, SampleContext& ctx,
                         std::vector<std::size_t>& active) {
  const bool surface = ctx.cs.environment && ctx.check_surface;
  const bool obstacles = ctx.cs.environment && !ctx.obstacles.empty();
  const int which = (ps.arc[i] ? 4 : 0) + (surface ? 2 : 0) + (obstacles ? 1 : 0);
  switch (which) {
    case 0: return check_profile<false, false, false>(profile, count, ps, i, ctx, active);
    case 1: return check_profile<false, false, true>(profile, count, ps, i, ctx, active);
    case 2: return check_profile<false, true, false>(profile, count, ps, i, ctx, active);
    case 3: return check_profile<false, true, true>(profile, count, ps, i, ctx, active);
    case 4: return check_profile<true, false, false>(profile, count, ps, i, ctx, active);
    case 5: return check_profile<true, false, true>(profile, count, ps, i, ctx, active);
    case 6: return check_profile<true, true, false>(profile, count, ps, i, ctx, active);
    default: return check_profile<true, true, true>(profile, count, ps, i, ctx, active);
  }
}

// The spline audit's verdict on candidate c, whose offset the last SplineCheck::check held.
void apply_spline_verdict(Candidate& c, const PathSampling& ps, const SplineCheck& spline) {
  const int knot = spline.first[c.offset_index];
  if (knot < 0) return;
  // Reported at the candidate's own step nearest to the first knot over the limit.
  const double t = spline.audit_dt * static_cast<double>(knot + 1);
  std::size_t k = 0;
  while (k + 1 < ps.steps && ps.times[k] < t - 1e-9) ++k;
  c.reason = RejectReason::Curvature;
  c.reject_step = static_cast<int>(k);
}

// Samples and checks every candidate on one path; appends the path, its summary and its
// candidates to `out`.
void sample_path(CandidateSet& out, LanePath&& path, SampleContext& ctx) {
  const SamplingSettings& sp = ctx.sp;
  const double T = ctx.horizon;
  const ReferencePath& reference = path.reference;
  const PathProjection foot = reference.project(out.state.position);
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
  const double d0 = f0.d;
  // dd/ds from the heading relative to the path, defined even for a car standing still.
  const double d0_s = (1.0 - foot.reference.kappa * f0.d) * std::tan(wrap_angle(out.state.heading - foot.reference.heading));

  // Longitudinal profiles: quartic from [s0, s0', 0] to [v_i, 0] at T, or, for v_i < 0
  // (stop_profiles), to rest at t_stop = T (v0 + v_i) / v0, which keeps the end positions
  // s0 + T (v0 + v_i) / 2 evenly spaced. The quartic to rest peaks at 1.5 v0 / t_stop
  // deceleration: stops sooner than the acceleration limit allows are not sampled.
  const double v0 = f0.s_d;
  double v_lo = v0 - sp.speed_span * T;
  if (!sp.stop_profiles || !(v0 > 0.0) || v_lo >= 0.0) {
    v_lo = std::max(0.0, v_lo);
  } else {
    const double t_min = std::min(T, 1.5 * v0 / std::max(ctx.cs.max_accel, 1e-6));
    v_lo = std::max(v_lo, v0 * (t_min / T - 1.0));
  }
  const double v_hi = std::max(v_lo, std::min(sp.speed_cap, v0 + sp.speed_span * T));
  // The shortest distance over which the d(s) profile that holds its offset turns onto the
  // path's heading within turn_in_share of the curvature limit: its bend d'' peaks at
  // kTurnInBend |d0'| / L over a distance L (the quintic from slope d0' to 0, zero offset
  // change), so L = kTurnInBend |d0'| / (share * max_curvature).
  const double turn_in = kTurnInBend * std::abs(d0_s) / std::max(sp.turn_in_share * ctx.cs.max_curvature, 1e-9);
  const std::size_t steps = ctx.times.size();
  auto ps = std::make_shared<PathSampling>(steps, sp.speed_count, sp.offset_count);
  ps->times = ctx.times;
  ps->end_speeds = linspace(v_lo, v_hi, sp.speed_count);
  ps->end_offsets = end_offsets(f0.d, sp);
  if (!arc_length) {
    // Quintics in time from [d0, d0', 0] to [d_j, 0, 0].
    const QuinticPolynomial base = quintic_from_boundary(d0, f0.d_d, 0.0, 0.0, 0.0, 0.0, T);
    const QuinticPolynomial unit = quintic_from_boundary(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, T);
    for (std::size_t k = 0; k < steps; ++k) {
      const double t = ctx.times[k];
      ps->lateral_time[k] = {base.value(t), base.d1(t), base.d2(t), unit.value(t), unit.d1(t), unit.d2(t)};
    }
  }
  for (std::size_t i = 0; i < sp.speed_count; ++i) {
    const double v = ps->end_speeds[i];
    const bool stops = v < 0.0;
    const double t_end = stops ? T * (v0 + v) / v0 : T;
    const QuarticPolynomial q = quartic_from_boundary(f0.s, v0, 0.0, stops ? 0.0 : v, 0.0, t_end);
    if (stops) {
      ps->end_speeds[i] = 0.0;
      ps->stop_time[i] = t_end;
    }
    for (std::size_t k = 0; k < steps; ++k) {
      const double t = ctx.times[k];
      const std::size_t ik = i * steps + k;
      if (stops && t >= t_end) {
        ps->s[ik] = q.value(t_end);
        ps->s_d[ik] = ps->s_dd[ik] = 0.0;
      } else {
        ps->s[ik] = q.value(t);
        ps->s_d[ik] = q.d1(t);
        ps->s_dd[ik] = q.d2(t);
      }
      ps->inv_s_d[ik] = std::abs(ps->s_d[ik]) > 1e-6 ? 1.0 / ps->s_d[ik] : 0.0;
      ps->ref[ik] = reference.at(ps->s[ik]);
    }
    // A car that comes to rest changes lane over the distance it still drives: d(s), as at
    // low speed (in time, it would slide sideways once stopped).
    if (arc_length || stops) {
      ps->arc[i] = 1;
      if (ps->lateral_arc.empty()) ps->lateral_arc.resize(sp.speed_count * steps);
      // d(s): quintic from [d0, d0', 0] to [d_j, 0, 0] over the distance this profile drives,
      // or over the turn-in distance where that is longer (the profile then ends partway).
      const double travel = std::max(ps->s[i * steps + steps - 1] - f0.s, 1e-3);
      const double span = std::max(travel, turn_in);
      const QuinticPolynomial base = quintic_from_boundary(d0, d0_s, 0.0, 0.0, 0.0, 0.0, span);
      const QuinticPolynomial unit = quintic_from_boundary(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, span);
      for (std::size_t k = 0; k < steps; ++k) {
        const double u = std::clamp(ps->s[i * steps + k] - f0.s, 0.0, travel);
        ps->lateral_arc[i * steps + k] = {base.value(u), base.d1(u), base.d2(u), unit.value(u), unit.d1(u), unit.d2(u)};
      }
      // The curvature of a d(s) profile is a property of its path: checked on the path, also
      // where the steps do not look (a profile that stops within the first step would
      // otherwise move sideways unseen). Needed where the steps sample the distance driven
      // coarsely: the first step already a tenth of the way, or fewer than ten steps moving.
      std::size_t moving = 0;
      for (std::size_t k = 0; k < steps; ++k) moving += ps->s[i * steps + k] - f0.s < travel - 1e-9;
      if (!(ps->s[i * steps] - f0.s > 0.1 * travel || moving < 10)) continue;
      ps->path_checked[i] = 1;
      if (ps->path_points.empty()) ps->path_points.resize(sp.speed_count * steps);
      std::size_t k = 0;
      for (std::size_t m = 0; m < steps; ++m) {
        const double u = travel * (static_cast<double>(m) + 0.5) / static_cast<double>(steps);
        while (k + 1 < steps && ps->s[i * steps + k] - f0.s < u) ++k;
        PathSampling::PathPoint& pt = ps->path_points[i * steps + m];
        pt.ref = reference.at(f0.s + u);
        pt.lateral = {base.value(u), base.d1(u), base.d2(u), unit.value(u), unit.d1(u), unit.d2(u)};
        pt.step = k;
      }
    }
  }

  const std::size_t path_index = out.paths.size();
  const std::shared_ptr<const StateBlock> block = ps;
  std::vector<Candidate>& profile = ctx.profile;
  profile.resize(sp.offset_count);
  for (std::size_t i = 0; i < sp.speed_count; ++i) {
    // Every check but the spline audit per lateral profile; then the audit for those that
    // pass, their splines together.
    SplineCheck& spline = ctx.spline;
    spline.active.clear();
    for (std::size_t j = 0; j < sp.offset_count; ++j) {
      Candidate& c = profile[j];
      c = Candidate{};
      c.path = path_index;
      c.speed_index = i;
      c.offset_index = j;
      c.end_speed = ps->end_speeds[i];
      c.end_offset = ps->end_offsets[j];
      c.stop_time = ps->stop_time[i];
    }
    check_profile_steps(profile.data(), sp.offset_count, *ps, i, ctx, spline.active);
    if (!spline.active.empty()) {
      spline.check(*ps, i, ctx.cs.max_curvature);
      for (const std::size_t j : spline.active) apply_spline_verdict(profile[j], *ps, spline);
    }
    for (std::size_t j = 0; j < sp.offset_count; ++j) {
      Candidate& c = profile[j];
      c.states = CandidateStates(block, i * sp.offset_count + j, steps);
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

// The second reference from the target's own state, for a target that turns: its turn rate
// falls linearly to zero over `unwind_m` (a clothoid from yaw_rate / speed to straight),
// then straight on, as a car finishing a turn straightens out; the first one
// (state_reference_path) keeps turning for up to a quarter circle. Between the two lies a
// car that turns on as it does now and one that leaves the turn within the horizon.
// Built as state_reference_path is: 1 m steps, exact arcs over each, no smoothing.
LanePath unwinding_state_path(const TargetState& state, double max_curvature, double unwind_m,
                              const PathSearchSettings& settings) {
  double kappa = state.speed > 1e-3 ? state.yaw_rate / state.speed : 0.0;
  kappa = std::clamp(kappa, -max_curvature, max_curvature);
  constexpr double kStep = 1.0;
  Polyline line;
  const Vec2 back_dir(std::cos(state.heading), std::sin(state.heading));
  for (double s = -settings.backward_m; s < 0.0; s += kStep) line.push_back(state.position + s * back_dir);
  Vec2 p = state.position;
  double h = state.heading;
  line.push_back(p);
  for (double s = kStep; s <= settings.forward_m + 1e-9; s += kStep) {
    // The turn over this step: the integral of kappa (1 - u / unwind_m) over it.
    const double a = std::min(s - kStep, unwind_m), b = std::min(s, unwind_m);
    const double turn = kappa * ((b - a) - (b * b - a * a) / (2.0 * std::max(unwind_m, 1e-9)));
    const double mid = h + 0.5 * turn;
    p += kStep * Vec2(std::cos(mid), std::sin(mid));
    h += turn;
    line.push_back(p);
  }
  LanePath path;
  path.origin = PathOrigin::EstimatedState;
  path.reference = ReferencePath::from_polyline(line, 0.25, 0.0);
  path.target_s = path.reference.project(state.position).s;
  return path;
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
  SampleContext ctx{sp, cs, *scene.map, settings.horizon_s, true, {}, {}, {}, {}};
  const double T = settings.horizon_s;
  const std::size_t steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(T / sp.dt)));
  ctx.times.resize(steps);
  for (std::size_t k = 0; k < steps; ++k) ctx.times[k] = sp.dt * static_cast<double>(k + 1);
  if (cs.environment) ctx.obstacles = static_obstacles(scene, sample, cs);
  out.road_surface_checked = cs.environment && scene.map->on_road_surface(out.state.position);
  ctx.check_surface = out.road_surface_checked;
  SplineCheck& spline = ctx.spline;
  spline.audit_dt = scene.dt;
  spline.audit_steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(T / scene.dt)));
  spline.same_grid = std::abs(scene.dt - sp.dt) < 1e-9 && spline.audit_steps == steps;
  spline.resize(steps, sp.offset_count);
  // The audit grid read off the candidate's states as position_at (coverage.h) reads them.
  spline.taps.resize(spline.audit_steps);
  for (std::size_t m = 0; m < spline.audit_steps; ++m) {
    const double t = spline.audit_dt * static_cast<double>(m + 1);
    SplineCheck::Tap& tap = spline.taps[m];
    if (steps < 2 || t <= ctx.times.front()) continue;
    if (t >= ctx.times.back()) {
      tap.k0 = tap.k1 = steps - 1;
      continue;
    }
    const double dt = ctx.times[1] - ctx.times[0];
    tap.k0 = std::min(steps - 2, static_cast<std::size_t>((t - ctx.times.front()) / dt));
    tap.k1 = tap.k0 + 1;
    tap.w = (t - ctx.times[tap.k0]) / (ctx.times[tap.k1] - ctx.times[tap.k0]);
  }

  const std::size_t per_path = sp.speed_count * sp.offset_count;
  out.feasible.reserve(per_path * (search.paths.size() + 1));
  out.rejected.reserve(per_path * (search.paths.size() + 1));
  for (LanePath& path : search.paths) sample_path(out, std::move(path), ctx);
  if (sp.state_fallback) {
    // Off the lane graph, or no lane path drivable: a reference from the target's own state.
    // Beside reachable lane paths, only where it parts from each of them (see
    // SamplingSettings::state_beside_lanes) over the farthest distance a profile drives.
    // As long as the farthest profile drives (a quartic to v_hi drives T (v0 + v_hi) / 2),
    // with slack; beyond its end a reference goes on straight.
    const double v0 = std::max(0.0, out.state.speed);
    const double reach = 0.5 * T * (v0 + std::max(v0, std::min(sp.speed_cap, v0 + sp.speed_span * T)));
    PathSearchSettings own_length = settings.paths;
    own_length.forward_m = std::min(settings.paths.forward_m, reach + 10.0);
    LanePath own = state_reference_path(out.state.position, out.state.heading, out.state.speed, out.state.yaw_rate,
                                        cs.max_curvature, own_length);
    bool add = out.feasible.empty();
    if (!add && sp.state_beside_lanes) {
      add = std::none_of(out.paths.begin(), out.paths.end(), [&](const PathSummary& p) {
        return p.reachable() && keeps_offset_ahead(own, out.references[static_cast<std::size_t>(&p - out.paths.data())], reach,
                                                   0.5 * sp.lane_width);
      });
    }
    // Where the lanes give nothing feasible, a turning target also gets the reference that
    // straightens out over the distance it drives in the horizon at its current speed, unless
    // the two coincide over the reach (a target that barely turns). Beside lane paths the
    // lanes hold the turns that follow the road.
    const bool alone = out.feasible.empty();
    if (add) {
      LanePath unwinding = unwinding_state_path(out.state, cs.max_curvature, v0 * T, own_length);
      const bool distinct = alone && !coincide_ahead(own, unwinding, reach, settings.paths.duplicate_m);
      sample_path(out, std::move(own), ctx);
      if (distinct) sample_path(out, std::move(unwinding), ctx);
    }
  }
  if (out.feasible.empty() && sp.state_fallback && ctx.check_surface &&
      out.rejected_by_reason[static_cast<std::size_t>(RejectReason::OffRoad)] > 0) {
    // A moving target on the road whose every candidate that gets past the road surface check
    // fails it: the map does not hold where it can go (a drivable area cut off, a cropped
    // map). As for a target off the known surface, off-road is then not judged, and the set
    // says so (road_surface_checked = false); the same paths are sampled again.
    std::vector<LanePath> paths = std::move(out.references);
    out.references.clear();
    out.paths.clear();
    out.feasible.clear();
    out.rejected.clear();
    out.rejected_by_reason = {};
    out.road_surface_checked = ctx.check_surface = false;
    for (LanePath& path : paths) sample_path(out, std::move(path), ctx);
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
