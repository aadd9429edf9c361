#pragma once
// Steps 3 and 4 of PRIME's generator: sample Frenet trajectories on every reference path
// and keep those that satisfy the environmental and kinematic constraints.
#include "estimation/state_estimate.h"
#include "generator/frenet.h"
#include "generator/path_search.h"
#include "params/param_spec.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace prime {

struct SamplingSettings {
  std::size_t speed_count = 35;  // end speeds of the quartic longitudinal profiles
  double speed_span = 6.0;       // end speeds within v0 -+ speed_span * T_F ...
  double speed_cap = 30.0;       // ... and [0, speed_cap]
  std::size_t offset_count = 9;  // end offsets of the quintic lateral profiles
  double lane_width = 5.0;       // d_lane: end offsets within [-d_lane/2, d_lane/2]
  double dt = 0.1;               // time step of the sampled states
  // Below this speed the lateral profiles are quintics in arc length, d(s), not in time
  // (Werling et al. 2010): a car pulling away or stopping changes lane over the distance it
  // drives, not over the seconds it waits.
  double low_speed = 3.0;
  // A d(s) profile turns from the target's heading onto its path's over at least the
  // distance in which that turn stays within this share of constraints.max_curvature (the
  // rest is left to the path's own bends), however little the profile drives: a car pulling
  // away at an angle to its lane, or creeping while it waits, is partway through that turn
  // at the horizon instead of bending at a radius no car can drive (Werling et al. 2010
  // plan d(s) over a distance, not over the travel of one speed profile).
  double turn_in_share = 0.5;
  // A target none of whose lane paths gives a feasible candidate (or that has no lane path)
  // gets the fallback reference from its own state (path_search.h).
  bool state_fallback = true;
  // The reference from the target's own state is sampled beside the lane paths too where
  // it parts from every reachable one over the distance the candidates drive (its offset on
  // each strays on average by more than lane_width / 2, the band a path's end offsets
  // span): a car that turns wider than the lane's centreline, or pulls forward to wait
  // inside an intersection while its lane bends away, drives none of those candidates.
  bool state_beside_lanes = true;
  // End speeds below zero continue the grid of end positions (s(T) = s0 + T (v0 + v_i) / 2)
  // as profiles that come to rest before T_F, at t = T_F (v0 + v_i) / v0, and stay there: a
  // car stopping at a light within the horizon is sampled as finely as one that keeps going.
  bool stop_profiles = true;

  static std::vector<ParamSpec> param_specs();
  static SamplingSettings from(const ParamSet& params);
};

struct ConstraintSettings {
  bool environment = true;          // road surface and static obstacles
  // Off by default: a vehicle that stood still over the history is as often queued at a
  // light (and about to move) as parked; the AV2 forecasting focal sample is one such case.
  bool parked_as_obstacles = false;
  double obstacle_margin = 1.0;     // clearance around an obstacle's footprint (about half a car width)
  double max_speed = 33.33;
  double max_accel = 8.0;
  double max_curvature = 0.33;
  // Backing up this far (faster than kReverseSpeed, summed over the horizon) is still
  // driving: cars pull back from a stop line or out of a gap by a metre or two at walking
  // pace (two in the AV2 sensor logs back up 1.3-1.5 m). Farther is a reversing manoeuvre,
  // which PRIME's forward profiles do not sample.
  double reverse_distance = 2.0;

  static std::vector<ParamSpec> param_specs();
  static ConstraintSettings from(const ParamSet& params);
};

// The checks, step by step from t0 + dt: a candidate records the first step where one fails
// and, at that step, the first in this order; the spline curvature of the whole trajectory
// (the benchmark's audit) runs last, on candidates every step of which passes.
enum class RejectReason { None, OffRoad, Obstacle, Singular, Reverse, Speed, Acceleration, Curvature };
constexpr std::array<RejectReason, 7> kRejectReasons = {
    RejectReason::OffRoad, RejectReason::Obstacle, RejectReason::Singular, RejectReason::Reverse,
    RejectReason::Speed,   RejectReason::Acceleration, RejectReason::Curvature};
const char* to_string(RejectReason r);
// Backwards faster than this (m/s along the path, or against the heading) is reverse driving
// (beyond ConstraintSettings::reverse_distance it is rejected):
// above what the smoothed velocity of a recorded car at standstill shows from position noise
// alone (up to ~0.15 m/s with the default filter, so the truth audit does not call a queued
// car reversing), below any real reversing manoeuvre (1 m/s and more). The sampled profiles
// never reverse.
constexpr double kReverseSpeed = 0.3;
bool is_environmental(RejectReason r);

struct TrajectoryState {
  double t = 0.0;
  Vec2 position = Vec2::Zero();
  double heading = 0.0, speed = 0.0, accel = 0.0, kappa = 0.0;
  double s = 0.0, d = 0.0;  // Frenet coordinates on its reference path
};

// Where a path's candidates keep their states: made for all of them together, the first
// time any is read (thread-safe), from the profiles they were sampled from. The checks read
// only positions, speed, acceleration and curvature, so a set whose states nobody reads
// (a coverage run, a count) never pays for the rest.
class StateBlock {
 public:
  explicit StateBlock(std::size_t steps) : steps_(steps) {}
  virtual ~StateBlock() = default;
  StateBlock(const StateBlock&) = delete;
  StateBlock& operator=(const StateBlock&) = delete;
  const TrajectoryState* candidate(std::size_t index) const {
    std::call_once(once_, [this] { fill(states_); });
    return states_.data() + index * steps_;
  }

 protected:
  // Writes every candidate's states, candidate `index` at [index * steps, (index + 1) * steps).
  virtual void fill(std::vector<TrajectoryState>& out) const = 0;

 private:
  std::size_t steps_;
  mutable std::once_flag once_;
  mutable std::vector<TrajectoryState> states_;
};

// A candidate's states at t = dt, 2 dt, ..., T_F, read-only, used like a vector. Copies
// share the block, so a candidate copied out of its set keeps its states.
class CandidateStates {
 public:
  CandidateStates() = default;
  CandidateStates(std::shared_ptr<const StateBlock> block, std::size_t index, std::size_t steps)
      : block_(std::move(block)), index_(index), steps_(steps) {}
  std::size_t size() const { return steps_; }
  bool empty() const { return steps_ == 0; }
  const TrajectoryState* data() const { return block_ ? block_->candidate(index_) : nullptr; }
  const TrajectoryState* begin() const { return data(); }
  const TrajectoryState* end() const { return data() + steps_; }
  const TrajectoryState& operator[](std::size_t k) const { return data()[k]; }
  const TrajectoryState& front() const { return data()[0]; }
  const TrajectoryState& back() const { return data()[steps_ - 1]; }

 private:
  std::shared_ptr<const StateBlock> block_;
  std::size_t index_ = 0, steps_ = 0;
};

struct Candidate {
  std::size_t path = 0;        // index into CandidateSet::paths
  std::size_t speed_index = 0; // which longitudinal profile
  std::size_t offset_index = 0;
  double end_speed = 0.0;      // v_i, m/s (0 for a stopping profile)
  double end_offset = 0.0;     // d_j, m
  // A stopping profile (SamplingSettings::stop_profiles): at rest from this time (s after
  // t0) to the horizon; 0 for the profiles that reach end_speed at T_F.
  double stop_time = 0.0;
  CandidateStates states;      // t = dt, 2 dt, ..., T_F
  RejectReason reason = RejectReason::None;
  int reject_step = -1;        // index into states of the first failing step
  bool feasible() const { return reason == RejectReason::None; }
};

struct PathSummary {
  std::vector<LaneId> lanes;
  LaneId root = 0;
  PathOrigin origin = PathOrigin::Lanes;
  bool arc_length_lateral = false;  // lateral profiles d(s) (low speed) rather than d(t)
  double target_s = 0.0;
  std::size_t feasible = 0;
  std::size_t rejected = 0;
  // A path none of whose candidates survives is unreachable: it stays here, with its
  // rejected candidates, so users can see why, but gives nothing to the evaluator.
  bool reachable() const { return feasible > 0; }
};

// The generator's checks run on what the driver really did (see truth_audit.h): one entry
// per check that rejects the recorded future, at its first failing step (index as in
// Candidate::states: 0 is t0 + 1), with the worst value over the horizon and the limit.
struct TruthFailure {
  RejectReason reason = RejectReason::None;
  int step = -1;
  double t = 0.0;  // seconds after t0 of that step
  double worst = 0.0;
  double limit = 0.0;
};
struct TruthAudit {
  bool available = false;  // false where the future is not recorded in full (test splits, gaps)
  std::vector<TruthFailure> failures;  // in the order the checks run
  bool rejected() const { return !failures.empty(); }
  const TruthFailure* find(RejectReason r) const {
    for (const auto& f : failures)
      if (f.reason == r) return &f;
    return nullptr;
  }
};

struct GeneratorSettings {
  KalmanSettings kalman;
  PathSearchSettings paths;
  SamplingSettings sampling;
  ConstraintSettings constraints;
  double horizon_s = 3.0;  // T_F, from sample.future_s

  static GeneratorSettings from(const ParamSet& params);
};

struct CandidateSet {
  std::string scene_id;
  std::string target_id;
  std::size_t t0 = 0;
  TargetState state;
  std::vector<PathSummary> paths;    // every searched path, reachable or not
  std::vector<LanePath> references;  // their reference curves, same order
  std::vector<Candidate> feasible;
  std::vector<Candidate> rejected;
  std::array<std::size_t, kRejectReasons.size() + 1> rejected_by_reason{};  // indexed by RejectReason
  std::string failure;  // why there is no candidate at all, if so
  std::string lane_failure;  // why the lane graph gave no path, if so (the fallback may still)
  // False where the target itself is off the known road surface (parking lot, cropped map),
  // or where every candidate left it (a drivable area the map cut off): then no candidate is
  // rejected as off-road, since the map cannot tell.
  bool road_surface_checked = true;
  // Diagnostics only (never an input of the evaluator): the same checks on the ground truth.
  TruthAudit truth;
  struct Timing {
    double estimate_ms = 0, paths_ms = 0, sampling_ms = 0, total_ms = 0;
  } timing;

  std::size_t total_candidates() const { return feasible.size() + rejected.size(); }
  std::size_t reachable_paths() const;
  bool uses_state_fallback() const;
};

// Runs the whole generator G for one sample. Never throws for bad scene data: a target
// that cannot be estimated or placed on the map gives an empty set with `failure` set.
CandidateSet generate_candidates(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings);

}  // namespace prime
