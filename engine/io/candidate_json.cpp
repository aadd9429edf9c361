#include "io/candidate_json.h"

#include <cmath>

namespace prime::io {

namespace {
using nlohmann::json;

double r3(double v) { return std::round(v * 1e3) / 1e3; }
double r5(double v) { return std::round(v * 1e5) / 1e5; }

json reasons_json(const CandidateSet& set) {
  json out = json::object();
  for (RejectReason r : kRejectReasons) out[to_string(r)] = set.rejected_by_reason[static_cast<std::size_t>(r)];
  return out;
}
}  // namespace

json truth_audit_json(const TruthAudit& audit) {
  json failures = json::array();
  for (const TruthFailure& f : audit.failures)
    failures.push_back({{"reason", to_string(f.reason)}, {"step", f.step}, {"t", r3(f.t)}, {"worst", r5(f.worst)}, {"limit", r5(f.limit)}});
  return {{"available", audit.available}, {"rejected", audit.rejected()}, {"failures", failures}};
}

json candidate_json(const Candidate& c, bool with_states) {
  json j{{"path", c.path},
         {"speed_index", c.speed_index},
         {"offset_index", c.offset_index},
         {"end_speed", r3(c.end_speed)},
         {"end_offset", r3(c.end_offset)},
         {"feasible", c.feasible()}};
  if (c.stop_time > 0.0) j["stop_time"] = r3(c.stop_time);  // a stopping profile: at rest from then on
  if (!c.feasible()) {
    j["reason"] = to_string(c.reason);
    j["reject_step"] = c.reject_step;
    j["reject_t"] = r3(c.states[static_cast<std::size_t>(c.reject_step)].t);
  }
  if (with_states) {
    // Column arrays: one per state variable, one entry per step.
    json t = json::array(), x = json::array(), y = json::array(), heading = json::array(), v = json::array(),
         a = json::array(), kappa = json::array(), s = json::array(), d = json::array();
    for (const auto& st : c.states) {
      t.push_back(r3(st.t));
      x.push_back(r3(st.position.x()));
      y.push_back(r3(st.position.y()));
      heading.push_back(r5(st.heading));
      v.push_back(r3(st.speed));
      a.push_back(r3(st.accel));
      kappa.push_back(r5(st.kappa));
      s.push_back(r3(st.s));
      d.push_back(r3(st.d));
    }
    j["states"] = {{"t", t}, {"x", x}, {"y", y}, {"heading", heading}, {"v", v}, {"a", a}, {"kappa", kappa}, {"s", s}, {"d", d}};
  }
  return j;
}

json candidate_set_json(const CandidateSet& set, StateDetail detail, const std::optional<OracleResult>& oracle) {
  json paths = json::array();
  for (std::size_t i = 0; i < set.paths.size(); ++i) {
    const PathSummary& p = set.paths[i];
    json line = json::array();
    const ReferencePath& ref = set.references[i].reference;
    for (double s = 0.0; s < ref.length(); s += 2.0) {
      const Vec2 q = ref.at(s).position;
      line.push_back({r3(q.x()), r3(q.y())});
    }
    const Vec2 end = ref.stations().back().position;
    line.push_back({r3(end.x()), r3(end.y())});
    paths.push_back({{"index", i}, {"lanes", p.lanes}, {"root", p.root}, {"target_s", r3(p.target_s)},
                     {"length", r3(ref.length())}, {"reachable", p.reachable()}, {"feasible", p.feasible},
                     {"rejected", p.rejected}, {"centerline", line}});
  }
  json feasible = json::array(), rejected = json::array();
  for (const auto& c : set.feasible) feasible.push_back(candidate_json(c, detail != StateDetail::None));
  for (const auto& c : set.rejected) rejected.push_back(candidate_json(c, detail == StateDetail::All));
  json out{{"scene", set.scene_id},
           {"target", set.target_id},
           {"t0", set.t0},
           {"state",
            {{"x", r3(set.state.position.x())}, {"y", r3(set.state.position.y())}, {"speed", r3(set.state.speed)},
             {"heading", r5(set.state.heading)}, {"observations", set.state.observations}}},
           {"paths", paths},
           {"counts",
            {{"paths", set.paths.size()}, {"reachable_paths", set.reachable_paths()}, {"candidates", set.total_candidates()},
             {"feasible", set.feasible.size()}, {"rejected", set.rejected.size()}}},
           {"rejected_by_reason", reasons_json(set)},
           {"feasible_candidates", feasible},
           {"rejected_candidates", rejected},
           {"timing_ms",
            {{"estimate", r3(set.timing.estimate_ms)}, {"paths", r3(set.timing.paths_ms)},
             {"sampling", r3(set.timing.sampling_ms)}, {"total", r3(set.timing.total_ms)}}}};
  if (!set.failure.empty()) out["failure"] = set.failure;
  out["truth_audit"] = truth_audit_json(set.truth);
  if (oracle) {
    out["oracle"] = {{"candidate", oracle->index}, {"ade", r3(oracle->ade)}, {"fde", r3(oracle->fde)}, {"miss", oracle->miss}};
  }
  return out;
}

}  // namespace prime::io
