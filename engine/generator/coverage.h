#pragma once
// How well a candidate set covers the truth: its oracle is the feasible candidate whose
// endpoint lies closest to the ground truth's, as "best" is chosen in Argoverse metrics.
#include "generator/candidates.h"

#include <optional>

namespace prime {

// Candidate position at time t (seconds after t0), linear between states; t in (0, T].
Vec2 position_at(const Candidate& c, double t);

// Positions at t = dt, 2 dt, ..., steps * dt: a candidate read at the ground truth's times
// (its own time step may differ from the scene's).
Polyline positions_at_steps(const Candidate& c, std::size_t steps, double dt);

struct OracleResult {
  std::size_t index = 0;  // into CandidateSet::feasible
  double ade = 0.0;
  double fde = 0.0;
  bool miss = false;      // fde > miss_threshold
};

// Ground truth: the target's positions at steps t0 + 1 .. t0 + future_steps; ADE averages
// over the valid ones, FDE needs the last. Empty when there is no feasible candidate or
// no final ground truth.
std::optional<OracleResult> oracle(const CandidateSet& set, const Scene& scene, const PredictionSample& sample,
                                   double miss_threshold = 2.0);

// Which stage of the generator lost the truth of a sample whose oracle misses, in the order
// the stages run: no lane associated (no reference path at all), no path along the lanes
// the truth drives (its endpoint lies outside every path's sampled lateral band, widened by
// the miss threshold), a path holds it but no sampled profile ends within the threshold,
// or every candidate that does is rejected (`reason`: the most common check among them).
enum class MissStage { NotMissed, NoTruth, NoLane, NoPath, NoProfile, Rejected };
const char* to_string(MissStage s);

struct MissDiagnosis {
  MissStage stage = MissStage::NotMissed;
  RejectReason reason = RejectReason::None;  // for Rejected
  std::size_t reaching = 0;                  // candidates ending within the threshold
  std::array<std::size_t, kRejectReasons.size() + 1> reaching_by_reason{};
  double nearest_path_offset = 0.0;  // |d| of the truth's endpoint on the nearest path, m
  // On that path (index into CandidateSet::paths): how far along it the truth ends, from the
  // target's foot point, and the range the sampled profiles cover, so a profile miss says
  // whether the truth stopped sooner, went further or turned off the sampled band.
  std::size_t nearest_path = 0;
  double truth_travel = 0.0, truth_offset = 0.0;
  double sampled_travel_min = 0.0, sampled_travel_max = 0.0;
};

MissDiagnosis diagnose_miss(const CandidateSet& set, const Scene& scene, const PredictionSample& sample,
                            const SamplingSettings& sampling, double miss_threshold = 2.0);

}  // namespace prime
