#pragma once
// Argoverse 2 motion-forecasting challenge submissions: the Parquet table av2-api's
// ChallengeSubmission.to_parquet writes (pandas through pyarrow) and from_parquet reads.
// One row per (scenario, track, predicted mode), columns in this order:
//   scenario_id             string
//   track_id                string
//   probability             float64, the mode's probability
//   predicted_trajectory_x  list<float64>, world-frame metres, one value per future step
//   predicted_trajectory_y  list<float64>
// The official horizon is 60 steps (6 s at 10 Hz); av2-api also wants at most 6 modes per
// track whose probabilities sum to 1 (np.isclose). Those rules belong to the metrics, so
// the reader does not enforce them; av2_submission_problems lists where they fail.
//
// Written files mirror the Parquet schema pyarrow gives a pandas frame, every field
// OPTIONAL (pandas columns are nullable):
//   optional binary scenario_id (STRING); optional binary track_id (STRING);
//   optional double probability;
//   optional group predicted_trajectory_x (LIST) { repeated group list { optional double element; } }
// so pyarrow reads the trajectories back as list<element: double>, the very type it would
// have written. Text columns are dictionary-encoded, everything SNAPPY, data pages v1.
#include "geometry/polyline.h"

#include <cstddef>
#include <string>
#include <vector>

namespace prime::io {

// One (scenario, track): its predicted modes, in order.
struct SubmissionForecast {
  std::string scenario_id, track_id;
  std::vector<Polyline> trajectories;  // world frame, metres
  std::vector<double> probabilities;   // one per trajectory
};

// The Parquet bytes: one row per mode, forecasts in the given order, modes in order.
// Throws std::invalid_argument (naming the scenario and track) for a forecast whose
// probabilities do not match its trajectories in number, a trajectory that is empty or
// differs in length from the file's first one (the lists of a file share one length),
// non-finite coordinates or probabilities, and negative probabilities: the files the
// reader would refuse.
std::string write_av2_submission(const std::vector<SubmissionForecast>& forecasts);
// The same, written to `path`; throws std::runtime_error when the file cannot be written.
void write_av2_submission_file(const std::string& path,
                               const std::vector<SubmissionForecast>& forecasts);

// Reads a file in that form, written here or by av2-api/pandas (with the encodings
// parquet_file.h reads: pyarrow's defaults are among them). Rows of the same
// (scenario_id, track_id) become one forecast, forecasts in order of first appearance
// and modes in row order (av2-api sorts them by probability; this keeps the file's).
// Track ids stored as integers become their decimal text, float32 values widen.
// Throws ReadError naming the file, the row ("row N", 0-based) and the column for a
// missing column or one of an unusable type, a null, an empty trajectory, x and y lists
// of different lengths in a row or a list whose length differs from the first row's,
// non-finite values and negative probabilities.
std::vector<SubmissionForecast> read_av2_submission(const std::string& path);

// A forecast for one agent of a scenario, before it is put in the challenge's form.
struct AgentForecast {
  SubmissionForecast forecast;
  bool focal = false;  // the scenario's focal track (AV2 object_category 3)
};

enum class SubmissionForm {
  // The single-agent challenge: the focal track of each scenario, its own probabilities.
  SingleAgent,
  // The multi-agent challenge: every scored track of a scenario (focal included) with
  // ONE probability vector for the scenario (mode k of every track is one joint future).
  // Modes are paired by rank (each track's modes sorted by its own probability, highest
  // first); the shared probability of mode k is the mean of the tracks' k-th
  // probabilities, renormalised; a scenario keeps as many modes as its track with fewest.
  MultiAgent,
};

// The challenge's horizon: 60 future steps (6 s at 10 Hz).
inline constexpr std::size_t kAv2ChallengeHorizon = 60;

// The forecasts in the challenge's form, scenarios in order of first appearance. Throws
// std::invalid_argument when a trajectory has another length than 60 steps (naming
// `--setting av2`, the setting that predicts 60), and, in the single-agent form, when a
// scenario has no focal forecast.
std::vector<SubmissionForecast> challenge_submission(const std::vector<AgentForecast>& forecasts,
                                                     SubmissionForm form);

struct SubmissionRules {
  std::size_t max_modes = 6;      // the challenge scores K = 6
  std::size_t horizon = 60;       // future steps; 0 accepts any length
  double rtol = 1e-5, atol = 1e-8;  // numpy.isclose(1, sum), as av2-api checks it
};

// Where forecasts break the challenge's rules, one line each naming scenario and track:
// no modes, more than max_modes, probabilities not matching the modes in number or not
// summing to 1, trajectories of another length than the horizon, a (scenario, track)
// given twice. Empty when the submission is acceptable.
std::vector<std::string> av2_submission_problems(const std::vector<SubmissionForecast>& forecasts,
                                                 const SubmissionRules& rules = {});

}  // namespace prime::io
