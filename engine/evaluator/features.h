#pragma once
// The evaluator's inputs as plain padded arrays (no torch): for one sample and its
// candidate set, tracks, paths and feasible candidates in the target-centred frame, in
// PRIME's dual representation (x, y) and (s, d). Batches of samples with different
// numbers of paths, agents and candidates are padded to common sizes and carry masks.
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "scene/samples.h"
#include "scene/scene.h"

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace prime {

// Channels of one track step and of one candidate step.
constexpr std::size_t kTrackChannels = 5;   // x, y, s, d, b (b = 1 where the point is padded)
constexpr std::size_t kFutureChannels = 4;  // x, y, s, d
constexpr std::size_t kSummaryChannels = 11;  // see candidate_summary

struct SampleFeatures {
  // The target-centred frame: origin at the target's estimated position at t0, x along
  // its estimated heading. Every coordinate below is in metres in this frame; s is
  // measured from the target's station on the path in question.
  Vec2 origin = Vec2::Zero();
  double heading = 0.0;

  std::size_t num_paths = 0;       // J: reachable reference paths kept
  std::size_t num_agents = 0;      // A: target (agent 0) and neighbours
  std::size_t num_candidates = 0;  // N: feasible candidates of the kept paths
  std::size_t history_steps = 0;   // T_P
  std::size_t future_steps = 0;    // T_F
  std::size_t path_points = 0;     // P

  std::vector<float> paths;    // [J, P, 2] waypoints every model.waypoint_spacing_m
  std::vector<float> tracks;   // [J, A, T_P, 5]: each track once per path, (s, d) on that path
  std::vector<float> futures;  // [N, T_F, 4]
  std::vector<std::int64_t> candidate_path;  // [N] in [0, J)
  std::vector<std::size_t> candidate_index;  // [N] into CandidateSet::feasible
  std::vector<std::size_t> path_index;       // [J] into CandidateSet::paths
  std::vector<std::string> agent_ids;        // [A]

  float& track(std::size_t j, std::size_t a, std::size_t t, std::size_t c) {
    return tracks[((j * num_agents + a) * history_steps + t) * kTrackChannels + c];
  }
  float track(std::size_t j, std::size_t a, std::size_t t, std::size_t c) const {
    return tracks[((j * num_agents + a) * history_steps + t) * kTrackChannels + c];
  }
  float& future(std::size_t n, std::size_t t, std::size_t c) { return futures[(n * future_steps + t) * kFutureChannels + c]; }
  float future(std::size_t n, std::size_t t, std::size_t c) const { return futures[(n * future_steps + t) * kFutureChannels + c]; }
  Vec2 endpoint(std::size_t n) const {
    return {future(n, future_steps - 1, 0), future(n, future_steps - 1, 1)};
  }
};

// Features of the feasible candidates on the first model.max_paths reachable paths. A set
// without feasible candidates gives num_candidates == 0.
SampleFeatures build_features(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                              const ModelSettings& settings);

// The kinematic summary of candidate n, in metres in the target-centred frame, from the same
// arrays the encoders read (so augmentation changes it alike): the end point (x, y) and
// (s, d); the distance per step at the candidate's start (from the origin) and end, and of
// the target over its last 10 history steps (a second at the settings' 0.1 s; over what
// there is of it; unobserved steps hold the nearest observed point, so a gap reads as
// slower, never as a jump), each times the number of future steps (the distance that speed
// covers over the horizon); end minus current of those; the end point's offset (x, y) from
// the constant-velocity end point, and its length. Norms inside the network (per step where
// model.step_norm, per candidate in the scoring MLP) remove scale; this carries it.
std::array<float, kSummaryChannels> candidate_summary(const SampleFeatures& features, std::size_t n);

// For each step, the step whose point fills it: itself where observed, else the nearest
// observed one (the earlier on ties); -1 where nothing is observed. How every learned
// model's inputs fill the gaps of a track.
std::vector<int> nearest_observed(const std::vector<bool>& observed);

// Imperfect-tracking augmentation: every observed history point except each track's last
// observed one is dropped with probability drop_rate, then every unobserved step (b = 1)
// takes the (x, y, s, d) of the nearest remaining observed step, as in build_features.
void drop_track_points(SampleFeatures& features, double drop_rate, std::mt19937_64& rng);

// Multiplies every coordinate (paths, tracks, futures) by factor: global scaling augmentation.
void scale_features(SampleFeatures& features, double factor);

// The same sample restricted to the candidates at `keep` (positions into the features'
// candidate arrays), in that order.
SampleFeatures select_candidates(const SampleFeatures& features, const std::vector<std::size_t>& keep);

// A batch: every sample padded to the largest J, A and N among them; mask 1 marks real
// entries. Padded candidates point at path 0 and hold zeros.
struct FeatureBatch {
  std::size_t batch = 0, num_paths = 0, num_agents = 0, num_candidates = 0;
  std::size_t history_steps = 0, future_steps = 0, path_points = 0;
  std::vector<float> paths;                  // [B, J, P, 2]
  std::vector<float> tracks;                 // [B, J, A, T_P, 5]
  std::vector<float> futures;                // [B, N, T_F, 4]
  std::vector<float> summaries;              // [B, N, kSummaryChannels], candidate_summary
  std::vector<std::int64_t> candidate_path;  // [B, N]
  std::vector<float> path_mask;              // [B, J]
  std::vector<float> agent_mask;             // [B, A]
  std::vector<float> candidate_mask;         // [B, N]
};

// Throws std::invalid_argument when the samples disagree on T_P, T_F or P.
FeatureBatch collate(const std::vector<const SampleFeatures*>& samples);

}  // namespace prime
