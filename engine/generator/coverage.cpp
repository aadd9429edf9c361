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

}  // namespace prime
