#include "generator/coverage.h"

#include <algorithm>
#include <cmath>

namespace prime {

Vec2 position_at(const Candidate& c, double t) {
  const auto& st = c.states;
  if (st.empty()) return Vec2::Zero();
  if (t <= st.front().t) return st.front().position;
  if (t >= st.back().t) return st.back().position;
  const double dt = st[1].t - st[0].t;
  const std::size_t i = std::min(st.size() - 2, static_cast<std::size_t>((t - st.front().t) / dt));
  const double u = (t - st[i].t) / (st[i + 1].t - st[i].t);
  return st[i].position + u * (st[i + 1].position - st[i].position);
}

Polyline positions_at_steps(const Candidate& c, std::size_t steps, double dt) {
  Polyline p;
  p.reserve(steps);
  for (std::size_t k = 1; k <= steps; ++k) p.push_back(position_at(c, dt * static_cast<double>(k)));
  return p;
}

std::optional<OracleResult> oracle(const CandidateSet& set, const Scene& scene, const PredictionSample& sample,
                                   double miss_threshold) {
  const Track* target = scene.find_track(sample.target_id);
  if (!target || set.feasible.empty()) return std::nullopt;
  const std::size_t last = sample.last_step();
  if (last >= target->steps() || !target->valid[last]) return std::nullopt;
  const double horizon = scene.dt * static_cast<double>(sample.future_steps);
  const Vec2 gt_end = target->position[last];

  OracleResult best;
  best.fde = 1e300;
  for (std::size_t i = 0; i < set.feasible.size(); ++i) {
    const double fde = (position_at(set.feasible[i], horizon) - gt_end).norm();
    if (fde < best.fde) {
      best.fde = fde;
      best.index = i;
    }
  }
  double total = 0.0;
  int count = 0;
  for (std::size_t m = 1; m <= sample.future_steps; ++m) {
    const std::size_t k = sample.t0 + m;
    if (!target->valid[k]) continue;
    total += (position_at(set.feasible[best.index], scene.dt * static_cast<double>(m)) - target->position[k]).norm();
    ++count;
  }
  best.ade = count > 0 ? total / count : best.fde;
  best.miss = best.fde > miss_threshold;
  return best;
}

const char* to_string(MissStage s) {
  switch (s) {
    case MissStage::NotMissed: return "not_missed";
    case MissStage::NoTruth: return "no_truth";
    case MissStage::NoLane: return "no_lane";
    case MissStage::NoPath: return "no_path";
    case MissStage::NoProfile: return "no_profile";
    case MissStage::Rejected: return "rejected";
  }
  return "unknown";
}

MissDiagnosis diagnose_miss(const CandidateSet& set, const Scene& scene, const PredictionSample& sample,
                            const SamplingSettings& sampling, double miss_threshold) {
  MissDiagnosis out;
  const Track* target = scene.find_track(sample.target_id);
  const std::size_t last = sample.last_step();
  if (!target || last >= target->steps() || !target->valid[last]) {
    out.stage = MissStage::NoTruth;
    return out;
  }
  const auto best = oracle(set, scene, sample, miss_threshold);
  if (best && !best->miss) return out;
  const Vec2 gt_end = target->position[last];
  if (set.paths.empty()) {
    out.stage = MissStage::NoLane;
    return out;
  }
  bool held = false;
  out.nearest_path_offset = 1e300;
  for (std::size_t i = 0; i < set.references.size(); ++i) {
    const PathProjection foot = set.references[i].reference.project(gt_end);
    const double d = std::abs(foot.d);
    if (d < out.nearest_path_offset) {
      out.nearest_path_offset = d;
      out.nearest_path = i;
      out.truth_travel = foot.s - set.paths[i].target_s;
      out.truth_offset = foot.d;
    }
    held = held || d <= 0.5 * sampling.lane_width + miss_threshold;
  }
  out.sampled_travel_min = 1e300;
  out.sampled_travel_max = -1e300;
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& c : *group)
      if (c.path == out.nearest_path && !c.states.empty()) {
        const double travel = c.states.back().s - set.paths[c.path].target_s;
        out.sampled_travel_min = std::min(out.sampled_travel_min, travel);
        out.sampled_travel_max = std::max(out.sampled_travel_max, travel);
      }
  if (out.sampled_travel_min > out.sampled_travel_max) out.sampled_travel_min = out.sampled_travel_max = 0.0;
  if (!held) {
    out.stage = MissStage::NoPath;
    return out;
  }
  const double horizon = scene.dt * static_cast<double>(sample.future_steps);
  for (const auto* group : {&set.feasible, &set.rejected})
    for (const Candidate& c : *group)
      if ((position_at(c, horizon) - gt_end).norm() <= miss_threshold) {
        ++out.reaching;
        ++out.reaching_by_reason[static_cast<std::size_t>(c.reason)];
      }
  if (out.reaching == 0) {
    out.stage = MissStage::NoProfile;
    return out;
  }
  out.stage = MissStage::Rejected;
  std::size_t most = 0;
  for (RejectReason r : kRejectReasons)
    if (out.reaching_by_reason[static_cast<std::size_t>(r)] > most) {
      most = out.reaching_by_reason[static_cast<std::size_t>(r)];
      out.reason = r;
    }
  return out;
}

}  // namespace prime
