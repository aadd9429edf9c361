#pragma once
// The workbench's JSON views of engine values: scenes (the raw recording, as the scene view
// draws it, and the samples that can be cut from it on the benchmark grid), candidates
// with their per-step states (compact float32 columns or plain number arrays), metrics.
#include "generator/candidates.h"
#include "metrics/forecast_metrics.h"
#include "params/param_spec.h"
#include "scene/samples.h"
#include "scene/scene.h"
#include "web/workbench.h"

#include <nlohmann/json.hpp>

#include <optional>

#include <string>
#include <vector>

namespace prime::web {

double r3(double v);

// The raw recording (map, tracks at the recording's own step) with the sampling view of
// its benchmark-grid twin at `params` (sampling_json) under "sampling" and "samples".
nlohmann::json scene_document(const Scene& raw, const Scene& grid, const ParamSet& params);

// Where samples can be cut from `grid` (the scene on the 10 Hz benchmark grid) under
// `params`: {"dt", "num_steps", "history_steps", "future_steps", "t0_range": {min, max} |
// null, "targets": [{"id", "t0_min", "t0_max"}] (vehicles with a full window somewhere),
// "samples": [...], "usable", "hint"}: when no sample can be cut, hint says which
// tunables would give some (a short scene: which of sample.history_s / sample.future_s to
// lower and to what).
nlohmann::json sampling_json(const Scene& grid, const ParamSet& params);

// How per-step states travel in a predict reply.
//   Json: "states": {"t": [...], "x": [...], ...} inside each candidate (rounded as
//         io::candidate_json rounds).
//   Float32: no "states" inside candidates; the list's states as one column per field over
//         all its candidates in order ("<list>_states": {"steps": [n per candidate],
//         "columns": {"t": base64, ...}}), each value a little-endian float32 rounded to
//         a power-of-two quantum (kStateColumns), its bytes split into four planes (every
//         value's byte 0, then byte 1...) before base64, so that compression finds the
//         repeating sign/exponent bytes. A third of the JSON arrays' size on the wire.
struct StateColumn {
  const char* name;
  double quantum;  // values are multiples of it: 2^-10 (about 1 mm, 1 ms...) or 2^-17 (angles, 1/m)
};
extern const std::vector<StateColumn> kStateColumns;
// Positions into kStateColumns: every column, or the one named (nullopt for an unknown name).
std::vector<std::size_t> all_state_columns();
std::optional<std::size_t> state_column_index(const std::string& name);
// {"encoding", "fields": [...], "quantum": {...}}: what a client needs to decode the columns
// (those of `columns`, in that order).
nlohmann::json state_columns_json(const std::vector<std::size_t>& columns = all_state_columns());

// The candidates as io::candidate_json writes them, with states (Json) written straight
// into the text: building them as JSON values costs about ten times as much.
std::string candidates_text(const std::vector<Candidate>& candidates, bool with_states, StateEncoding encoding);
// The Float32 columns of `candidates` as {"steps", "columns"} text: those of `columns`.
std::string state_columns_text(const std::vector<Candidate>& candidates,
                               const std::vector<std::size_t>& columns = all_state_columns());

nlohmann::json changed_params_json(const ParamSet& params);
// Full precision: the same numbers as `prime eval`'s records (the page rounds for display).
nlohmann::json metrics_json(const SampleMetrics& m);
// The checks in the order they run, with the colour the renderer draws each in.
nlohmann::json reasons_json();

}  // namespace prime::web
