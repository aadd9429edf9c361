#pragma once
// What a model was trained on, beside what it is scored on: the targets' speed at t0 in
// bands. A learned evaluator ranks candidates well only for the kinds of motion its
// training windows held; a model trained on freeway windows has not seen a car pull away
// from a stop line. The initial speed is the plainest measure of that, and a report that
// counts it on both sides can say why a model does badly where it does, rather than only
// that it does.
#include "estimation/state_estimate.h"
#include "io/dataset.h"
#include "pipeline/sample_selection.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <map>
#include <set>
#include <string>
#include <tuple>

namespace prime::pipeline {

// [0, 3), [3, 6), [6, 10), [10, 20), [20, inf) m/s: standing and pulling away, urban
// crawl, urban, arterial, freeway.
constexpr std::size_t kSpeedBands = 5;
constexpr std::array<double, kSpeedBands - 1> kSpeedBandEdges{3.0, 6.0, 10.0, 20.0};
std::size_t speed_band(double speed_mps);
std::string speed_band_label(std::size_t band);  // "0-3 m/s", ..., "20+ m/s"

using SpeedBandCounts = std::array<std::size_t, kSpeedBands>;

// {"0-3 m/s": n, ...}, every band present. from_json throws std::invalid_argument naming
// `where` and the band that is missing or not a count.
nlohmann::json speed_band_counts_json(const SpeedBandCounts& counts);
SpeedBandCounts speed_band_counts_from_json(const nlohmann::json& j, const std::string& where);

// The samples a model trained on, identified as a run's records are.
using SampleKey = std::tuple<std::string, std::string, std::size_t>;  // scene, target, t0
using SampleKeys = std::set<SampleKey>;

// The targets' estimated speed at t0 (estimate_state, as the generator's state) of the
// samples of `filter` in `index`; where `only` is given, of those of its samples only.
using SampleSpeeds = std::map<SampleKey, double>;
SampleSpeeds initial_speeds(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& samples,
                            const KalmanSettings& kalman, const SampleKeys* only = nullptr);
SpeedBandCounts count_bands(const SampleSpeeds& speeds);

// count_bands(initial_speeds(...)).
SpeedBandCounts count_speed_bands(const io::DatasetIndex& index, const SampleFilter& filter, const SampleSettings& samples,
                                  const KalmanSettings& kalman, const SampleKeys* only = nullptr);

// A band is under-represented where it holds at least kFrequentShare of the scored samples
// but fewer than kMinTrainingSamples of the training samples. A count, not a ratio of
// shares: what a network learns of a kind of motion depends on how many windows of it it
// saw (the av1 model's 235 windows under 3 m/s are 5 % of its training set, and it does well
// there; the av2 model's 11 are not enough).
constexpr double kFrequentShare = 0.10;
constexpr std::size_t kMinTrainingSamples = 100;

// {"training_samples", "scored_samples", "bands": [{"band", "training_samples",
// "training_share", "scored_samples", "scored_share", "under_represented"}], "warning":
// one sentence naming the under-represented bands, or null}.
nlohmann::json compare_speed_bands(const SpeedBandCounts& training, const SpeedBandCounts& scored);

// A run's training_domain: compare_speed_bands of the training counts its header records
// (`training_speed_bands`: {speed_bands, from}, as `prime eval` writes it) against the scored
// samples of its summary's by_speed, with `from`; the header's {unknown: why} where it
// records none (a --per-sample file has no header: "not recorded in this run").
nlohmann::json run_training_domain(const nlohmann::json& run_header, const nlohmann::json& summary);

}  // namespace prime::pipeline
