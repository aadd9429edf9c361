#pragma once
// The runs a workbench serves (`prime serve --runs PATH`, repeatable): finished evaluation
// runs and imported predictions, loaded and checked at start (pipeline/run_records.h), and
// the JSON of the /api/runs routes: the list with metadata, one run's headline tables, its
// samples sorted, filtered and paged, histograms of a metric per method, one sample's record
// (and stored forecast), and two runs compared sample by sample. Routes and JSON mapping
// only; no HTTP here (server.cpp registers the routes). Every bad query value throws
// ApiError(400) naming the field; an unknown run is a 404.
#include "params/param_spec.h"
#include "web/api_error.h"
#include "web/workbench.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>
#include <vector>

namespace prime::web {

struct RunOptions {
  std::vector<std::string> paths;  // --runs, in the order given
  std::string data_root;           // the served dataset: every run must have been made on it
  std::string served_model;        // the model file the server runs (a run's model is compared to it)
};

class RunIndex {
 public:
  RunIndex();  // no run
  // Loads every run; throws std::runtime_error naming the path (and file, line) of the first
  // one that cannot be browsed: unreadable, a missing or unfinished shard, made on other data.
  // params: the served tunables; imported predictions are scored with them, and a run's
  // tunables are compared with their declared defaults.
  RunIndex(const RunOptions& options, const ParamSet& params);
  ~RunIndex();
  RunIndex(const RunIndex&) = delete;
  RunIndex& operator=(const RunIndex&) = delete;

  std::size_t size() const;
  // One line per run for a start-up message: "ID: N samples, methods ... (PATH)".
  std::vector<std::string> describe() const;

  // GET /api/runs: [{id, path, source, samples, unscored, failed, methods, data, model,
  // served_model, setting, date, files, imported, params}]
  nlohmann::json list() const;
  // GET /api/runs/{id}: the list entry, every tunable of the run and its headline tables
  // (summarize_records: all samples, and per source).
  nlohmann::json run(const std::string& id) const;
  // GET /api/runs/{id}/samples?method&sort&order&offset&limit and the filters
  // (source, filter, missed, oracle_missed, fallback, worse_than, margin, worse_metric).
  nlohmann::json samples(const std::string& id, const QueryParams& query) const;
  // GET /api/runs/{id}/histogram?method&metric&bins&min&max and the same filters.
  nlohmann::json histogram(const std::string& id, const QueryParams& query) const;
  // GET /api/runs/{id}/sample?scene&target&t0: its row, its whole record, the stored
  // forecast of an imported run, and the tunables that re-run it in /api/predict.
  nlohmann::json sample(const std::string& id, const QueryParams& query) const;
  // GET /api/runs/{a}/compare/{b}?method&method_b&metric&margin&show&offset&limit: the
  // samples both runs scored, which got worse or better from a to b, with counts.
  nlohmann::json compare(const std::string& a, const std::string& b, const QueryParams& query) const;

  struct Loaded;

 private:
  const Loaded& find(const std::string& id) const;
  std::vector<std::unique_ptr<Loaded>> runs_;
};

}  // namespace prime::web
