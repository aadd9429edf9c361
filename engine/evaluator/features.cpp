#include "evaluator/features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace prime {

namespace {

struct Frame {
  Vec2 origin;
  double c = 1.0, s = 0.0;
  Vec2 to_local(const Vec2& p) const {
    const Vec2 q = p - origin;
    return {c * q.x() + s * q.y(), -s * q.x() + c * q.y()};
  }
};

struct ChosenAgent {
  const Track* track = nullptr;
  double distance = 0.0;
};

// Target first, then vehicles before other road users, nearest first within each.
std::vector<ChosenAgent> choose_agents(const Scene& scene, const PredictionSample& sample, const Vec2& origin,
                                       const ModelSettings& settings) {
  std::vector<ChosenAgent> out;
  const Track* target = scene.find_track(sample.target_id);
  if (target) out.push_back({target, 0.0});
  std::vector<ChosenAgent> others;
  for (const Track& t : scene.tracks) {
    if (&t == target || t.type == AgentType::Static) continue;
    if (sample.t0 >= t.steps() || !t.valid[sample.t0]) continue;
    const double dist = (t.position[sample.t0] - origin).norm();
    if (dist <= settings.agent_radius_m) others.push_back({&t, dist});
  }
  std::stable_sort(others.begin(), others.end(), [](const ChosenAgent& a, const ChosenAgent& b) {
    const bool va = is_vehicle(a.track->type), vb = is_vehicle(b.track->type);
    if (va != vb) return va;
    return a.distance < b.distance;
  });
  for (const auto& a : others) {
    if (out.size() >= settings.max_agents) break;
    out.push_back(a);
  }
  return out;
}

}  // namespace

std::vector<int> nearest_observed(const std::vector<bool>& observed) {
  const int n = static_cast<int>(observed.size());
  std::vector<int> source(observed.size(), -1);
  for (int t = 0; t < n; ++t) {
    if (observed[static_cast<std::size_t>(t)]) {
      source[static_cast<std::size_t>(t)] = t;
      continue;
    }
    for (int r = 1; r < n; ++r) {
      if (t - r >= 0 && observed[static_cast<std::size_t>(t - r)]) {
        source[static_cast<std::size_t>(t)] = t - r;
        break;
      }
      if (t + r < n && observed[static_cast<std::size_t>(t + r)]) {
        source[static_cast<std::size_t>(t)] = t + r;
        break;
      }
    }
  }
  return source;
}


SampleFeatures build_features(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                              const ModelSettings& settings) {
  SampleFeatures f;
  f.origin = set.state.position;
  f.heading = set.state.heading;
  f.history_steps = sample.history_steps;
  f.path_points = settings.path_points();
  const Frame frame{f.origin, std::cos(f.heading), std::sin(f.heading)};

  // Paths: reachable ones, in generator order, at most max_paths.
  std::vector<std::int64_t> kept_slot(set.paths.size(), -1);
  for (std::size_t p = 0; p < set.paths.size() && f.path_index.size() < settings.max_paths; ++p) {
    if (!set.paths[p].reachable()) continue;
    kept_slot[p] = static_cast<std::int64_t>(f.path_index.size());
    f.path_index.push_back(p);
  }
  f.num_paths = f.path_index.size();

  // Candidates of kept paths; T_F from the first one.
  for (std::size_t i = 0; i < set.feasible.size(); ++i) {
    const Candidate& c = set.feasible[i];
    if (c.path >= kept_slot.size() || kept_slot[c.path] < 0 || c.states.empty()) continue;
    if (f.future_steps == 0) f.future_steps = c.states.size();
    if (c.states.size() != f.future_steps) continue;
    f.candidate_index.push_back(i);
    f.candidate_path.push_back(kept_slot[c.path]);
  }
  f.num_candidates = f.candidate_index.size();
  if (f.num_candidates == 0) {
    f.num_paths = 0;
    f.path_index.clear();
    return f;
  }
  f.futures.assign(f.num_candidates * f.future_steps * kFutureChannels, 0.0f);
  for (std::size_t n = 0; n < f.num_candidates; ++n) {
    const Candidate& c = set.feasible[f.candidate_index[n]];
    const double s0 = set.paths[c.path].target_s;
    for (std::size_t t = 0; t < f.future_steps; ++t) {
      const TrajectoryState& st = c.states[t];
      const Vec2 p = frame.to_local(st.position);
      f.future(n, t, 0) = static_cast<float>(p.x());
      f.future(n, t, 1) = static_cast<float>(p.y());
      f.future(n, t, 2) = static_cast<float>(st.s - s0);
      f.future(n, t, 3) = static_cast<float>(st.d);
    }
  }

  f.paths.assign(f.num_paths * f.path_points * 2, 0.0f);
  for (std::size_t j = 0; j < f.num_paths; ++j) {
    const std::size_t p = f.path_index[j];
    const ReferencePath& ref = set.references[p].reference;
    const double s0 = set.paths[p].target_s - settings.path_back_m;
    for (std::size_t w = 0; w < f.path_points; ++w) {
      // Beyond either end the reference continues straight, so every path has P points.
      const Vec2 q = frame.to_local(ref.at(s0 + settings.waypoint_spacing_m * static_cast<double>(w)).position);
      f.paths[(j * f.path_points + w) * 2] = static_cast<float>(q.x());
      f.paths[(j * f.path_points + w) * 2 + 1] = static_cast<float>(q.y());
    }
  }

  const std::vector<ChosenAgent> agents = choose_agents(scene, sample, f.origin, settings);
  f.num_agents = agents.size();
  for (const auto& a : agents) f.agent_ids.push_back(a.track->id);
  f.tracks.assign(f.num_paths * f.num_agents * f.history_steps * kTrackChannels, 0.0f);
  const std::size_t first = sample.first_step();
  for (std::size_t a = 0; a < f.num_agents; ++a) {
    const Track& track = *agents[a].track;
    std::vector<bool> observed(f.history_steps, false);
    for (std::size_t t = 0; t < f.history_steps; ++t) {
      const std::size_t k = first + t;
      observed[t] = k < track.steps() && track.valid[k] && std::isfinite(track.position[k].x()) &&
                    std::isfinite(track.position[k].y());
    }
    const std::vector<int> source = nearest_observed(observed);
    for (std::size_t t = 0; t < f.history_steps; ++t) {
      // A target never observed in its window cannot happen for a generated set; use the
      // estimated position rather than leaving zeros that look like a real point.
      const Vec2 world = source[t] >= 0 ? track.position[first + static_cast<std::size_t>(source[t])] : f.origin;
      const Vec2 local = frame.to_local(world);
      for (std::size_t j = 0; j < f.num_paths; ++j) {
        const std::size_t p = f.path_index[j];
        const PathProjection proj = set.references[p].reference.project(world);
        f.track(j, a, t, 0) = static_cast<float>(local.x());
        f.track(j, a, t, 1) = static_cast<float>(local.y());
        f.track(j, a, t, 2) = static_cast<float>(proj.s - set.paths[p].target_s);
        f.track(j, a, t, 3) = static_cast<float>(proj.d);
        f.track(j, a, t, 4) = observed[t] ? 0.0f : 1.0f;
      }
    }
  }
  return f;
}

std::array<float, kSummaryChannels> candidate_summary(const SampleFeatures& f, std::size_t n) {
  const std::size_t T = f.history_steps, F = f.future_steps;
  const double steps = static_cast<double>(F);
  // The target is agent 0; its (x, y) are the same on every path's copy.
  Vec2 v0 = Vec2::Zero();
  const std::size_t span = T > 1 ? std::min<std::size_t>(T - 1, 10) : 0;
  if (span > 0) {
    const Vec2 last{f.track(0, 0, T - 1, 0), f.track(0, 0, T - 1, 1)};
    const Vec2 before{f.track(0, 0, T - 1 - span, 0), f.track(0, 0, T - 1 - span, 1)};
    v0 = (last - before) / static_cast<double>(span);
  }
  const Vec2 end = f.endpoint(n);
  const Vec2 first{f.future(n, 0, 0), f.future(n, 0, 1)};
  const Vec2 before_end = F > 1 ? Vec2{f.future(n, F - 2, 0), f.future(n, F - 2, 1)} : Vec2::Zero();
  const double start_speed = first.norm(), end_speed = (end - before_end).norm(), current = v0.norm();
  const Vec2 cv_offset = end - v0 * steps;
  return {static_cast<float>(end.x()),
          static_cast<float>(end.y()),
          f.future(n, F - 1, 2),
          f.future(n, F - 1, 3),
          static_cast<float>(start_speed * steps),
          static_cast<float>(end_speed * steps),
          static_cast<float>(current * steps),
          static_cast<float>((end_speed - current) * steps),
          static_cast<float>(cv_offset.x()),
          static_cast<float>(cv_offset.y()),
          static_cast<float>(cv_offset.norm())};
}

void drop_track_points(SampleFeatures& f, double drop_rate, std::mt19937_64& rng) {
  if (f.num_paths == 0 || drop_rate <= 0.0) return;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t T = f.history_steps;
  // Values of observed steps before anything moves, so fills copy true points.
  const std::vector<float> original = f.tracks;
  for (std::size_t a = 0; a < f.num_agents; ++a) {
    // The path-0 copy holds the observation flags; every path's copy shares them.
    std::vector<bool> observed(T);
    int last = -1;
    for (std::size_t t = 0; t < T; ++t) {
      observed[t] = f.track(0, a, t, 4) == 0.0f;
      if (observed[t]) last = static_cast<int>(t);
    }
    if (last < 0) continue;
    bool dropped_any = false;
    for (std::size_t t = 0; t < T; ++t) {
      if (!observed[t] || static_cast<int>(t) == last) continue;
      if (u(rng) < drop_rate) {
        observed[t] = false;
        dropped_any = true;
      }
    }
    if (!dropped_any) continue;
    const std::vector<int> source = nearest_observed(observed);
    for (std::size_t j = 0; j < f.num_paths; ++j) {
      for (std::size_t t = 0; t < T; ++t) {
        if (observed[t]) continue;
        const std::size_t from = static_cast<std::size_t>(source[t]);
        for (std::size_t c = 0; c < 4; ++c)
          f.track(j, a, t, c) = original[((j * f.num_agents + a) * T + from) * kTrackChannels + c];
        f.track(j, a, t, 4) = 1.0f;
      }
    }
  }
}

void scale_features(SampleFeatures& f, double factor) {
  const auto k = static_cast<float>(factor);
  for (float& v : f.paths) v *= k;
  for (std::size_t i = 0; i < f.tracks.size(); ++i)
    if (i % kTrackChannels != 4) f.tracks[i] *= k;
  for (float& v : f.futures) v *= k;
}

SampleFeatures select_candidates(const SampleFeatures& f, const std::vector<std::size_t>& keep) {
  SampleFeatures out = f;
  out.num_candidates = keep.size();
  out.futures.assign(keep.size() * f.future_steps * kFutureChannels, 0.0f);
  out.candidate_path.resize(keep.size());
  out.candidate_index.resize(keep.size());
  const std::size_t stride = f.future_steps * kFutureChannels;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (keep[i] >= f.num_candidates) throw std::out_of_range("select_candidates: index beyond the candidates");
    std::copy_n(f.futures.begin() + static_cast<long>(keep[i] * stride), stride,
                out.futures.begin() + static_cast<long>(i * stride));
    out.candidate_path[i] = f.candidate_path[keep[i]];
    out.candidate_index[i] = f.candidate_index[keep[i]];
  }
  return out;
}

FeatureBatch collate(const std::vector<const SampleFeatures*>& samples) {
  FeatureBatch b;
  b.batch = samples.size();
  if (samples.empty()) return b;
  b.history_steps = samples[0]->history_steps;
  b.future_steps = samples[0]->future_steps;
  b.path_points = samples[0]->path_points;
  for (const SampleFeatures* s : samples) {
    if (s->history_steps != b.history_steps || s->future_steps != b.future_steps || s->path_points != b.path_points)
      throw std::invalid_argument("collate: samples differ in history steps, future steps or path points");
    b.num_paths = std::max(b.num_paths, s->num_paths);
    b.num_agents = std::max(b.num_agents, s->num_agents);
    b.num_candidates = std::max(b.num_candidates, s->num_candidates);
  }
  const std::size_t B = b.batch, J = b.num_paths, A = b.num_agents, N = b.num_candidates;
  const std::size_t T = b.history_steps, F = b.future_steps, P = b.path_points;
  b.paths.assign(B * J * P * 2, 0.0f);
  b.tracks.assign(B * J * A * T * kTrackChannels, 0.0f);
  b.futures.assign(B * N * F * kFutureChannels, 0.0f);
  b.summaries.assign(B * N * kSummaryChannels, 0.0f);
  b.candidate_path.assign(B * N, 0);
  b.path_mask.assign(B * J, 0.0f);
  b.agent_mask.assign(B * A, 0.0f);
  b.candidate_mask.assign(B * N, 0.0f);
  for (std::size_t i = 0; i < B; ++i) {
    const SampleFeatures& s = *samples[i];
    std::copy(s.paths.begin(), s.paths.end(), b.paths.begin() + static_cast<long>(i * J * P * 2));
    for (std::size_t j = 0; j < s.num_paths; ++j) {
      b.path_mask[i * J + j] = 1.0f;
      for (std::size_t a = 0; a < s.num_agents; ++a) {
        const std::size_t row = T * kTrackChannels;
        std::copy_n(s.tracks.begin() + static_cast<long>((j * s.num_agents + a) * row), row,
                    b.tracks.begin() + static_cast<long>(((i * J + j) * A + a) * row));
      }
    }
    for (std::size_t a = 0; a < s.num_agents; ++a) b.agent_mask[i * A + a] = 1.0f;
    std::copy(s.futures.begin(), s.futures.end(), b.futures.begin() + static_cast<long>(i * N * F * kFutureChannels));
    for (std::size_t n = 0; n < s.num_candidates; ++n) {
      const auto summary = candidate_summary(s, n);
      std::copy(summary.begin(), summary.end(), b.summaries.begin() + static_cast<long>((i * N + n) * kSummaryChannels));
      b.candidate_path[i * N + n] = s.candidate_path[n];
      b.candidate_mask[i * N + n] = 1.0f;
    }
  }
  return b;
}

}  // namespace prime
