#pragma once
// The exchange form of forecasts (`prime eval --export` writes it, `--import` reads it back).
// A file of its own, apart from scoring.h, because it needs neither the Forecaster registry
// nor libtorch: prime_pipeline_core builds it, and the fuzz harness links only that.
#include "metrics/forecast_metrics.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <string>

namespace prime::pipeline {

// The exchange form, one JSON object per line (positions at the ground truth's steps t0+1
// .. t0+T_F, world frame, metres, written as the shortest decimal that reads back as the
// same double, so an import reproduces the exported forecast exactly):
//   {"scene", "target", "t0", "trajectories": [[[x, y], ...], ...], "probabilities": [...]}
nlohmann::json prediction_line(const std::string& scene, const std::string& target, std::size_t t0, const Forecast& f);
// That form, or (for a *.parquet path) an Argoverse 2 challenge submission, whose forecasts
// are keyed "scenario/track/*". Throws std::runtime_error naming the file and line (row).
std::map<std::string, Forecast> read_predictions(const std::string& path);

}  // namespace prime::pipeline
