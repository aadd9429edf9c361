#pragma once
// A finished evaluation run as records to browse: what `prime eval` wrote (a --per-sample
// file, or the --out shard folder of a job array), or another model's predictions (the
// exchange form, an AV2 submission) scored on the dataset as `prime eval --import` scores
// them. Every run ends up as the same per-sample records (scoring.h's evaluate_sample form)
// with the run's metadata, so a front end lists, sorts and compares any of them alike.
#include "io/dataset.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/run_settings.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace prime::pipeline {

enum class RunSource {
  PerSample,   // a `prime eval --per-sample` file: records only, no header
  Shards,      // a folder of `prime eval --shard I/N --out DIR` files (read_shards checks them)
  Exchange,    // another model's predictions, JSON lines (scoring.h's exchange form)
  Submission,  // an Argoverse 2 challenge submission (.parquet)
};
const char* to_string(RunSource source);

struct RunRecords {
  std::string path;  // as given
  RunSource source = RunSource::PerSample;
  // The run object the shards' headers share (data, model, methods, setting, tunables);
  // for a per-sample file only {"methods"}; for imported predictions {"data", "import",
  // "methods", "setting", "tunables"} of the scoring.
  nlohmann::json run = nlohmann::json::object();
  std::vector<std::string> methods;      // as the records name them, "prime" first
  std::vector<nlohmann::json> records;   // every record, in sample order (scored or not)
  std::map<std::string, Forecast> forecasts;  // imported runs: by sample key or "scenario/track/*"
  std::string imported_method;           // imported runs: the method name of `forecasts`
  std::vector<std::string> files;        // the files read
  std::string date;                      // the newest file's modification time, UTC ISO 8601
};

// Reads a run, telling its form from the path: a folder is a shard folder, *.parquet an AV2
// submission, a JSON-lines file whose first line holds "trajectories" the exchange form,
// records with an "index" a per-sample file. Refuses (std::runtime_error naming the file,
// and line where there is one): a shard folder that read_shards refuses (a missing,
// duplicated or unfinished shard, shards of different runs), a lone shard file (give its
// folder), a malformed record, records that do not name the same methods. Imported
// predictions are read here and scored by score_imported_run.
RunRecords read_run(const std::string& path);

// Refuses (std::runtime_error naming the run's path) a run made on other data than `index`:
// the run's recorded data folder is not index.root (compared as canonical paths), or a
// record names a scene the index does not hold.
void check_run_data(const RunRecords& run, const io::DatasetIndex& index);

// Scores an imported run's forecasts on the samples of `index` they name, each as `prime
// eval --import` scores it (evaluate_sample: the generator's oracle, the truth, the same
// metrics), filling run.records and run.run. Predictions for samples the dataset does not
// give under `settings` (another horizon, an unknown scene) are refused with the first one
// named; std::runtime_error for a malformed forecast.
void score_imported_run(RunRecords& run, const io::DatasetIndex& index, const RunSettings& settings,
                        const nlohmann::json& tunables);

}  // namespace prime::pipeline
