#pragma once
// JSON form of the generator's output, shared by `prime generate` and the web API.
#include "generator/candidates.h"
#include "generator/coverage.h"

#include <nlohmann/json.hpp>

#include <optional>

namespace prime::io {

enum class StateDetail { None, Feasible, All };  // which candidates carry their per-step states

// Coordinates rounded to the millimetre, angles and curvatures to 1e-5: plenty for any view,
// and a third the size of full doubles.
nlohmann::json candidate_set_json(const CandidateSet& set, StateDetail detail,
                                  const std::optional<OracleResult>& oracle);
nlohmann::json candidate_json(const Candidate& c, bool with_states);
// {"available", "rejected", "failures": [{"reason", "step", "t", "worst", "limit"}]}: which
// of the generator's checks reject the recorded future, at which step (t seconds after t0).
nlohmann::json truth_audit_json(const TruthAudit& audit);

}  // namespace prime::io
