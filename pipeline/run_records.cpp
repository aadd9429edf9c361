#include "pipeline/run_records.h"

#include "pipeline/forecaster.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "pipeline/shard_files.h"

#include <sys/stat.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

namespace prime::pipeline {

using nlohmann::json;
namespace fs = std::filesystem;

const char* to_string(RunSource source) {
  switch (source) {
    case RunSource::PerSample: return "per-sample";
    case RunSource::Shards: return "shards";
    case RunSource::Exchange: return "exchange";
    case RunSource::Submission: return "submission";
  }
  return "?";
}

namespace {

constexpr const char* kEvalShardKind = "eval";  // what `prime eval --out` writes

std::string modification_time(const std::vector<std::string>& files) {
  std::time_t newest = 0;
  for (const auto& f : files) {
    struct stat st {};
    if (::stat(f.c_str(), &st) == 0) newest = std::max(newest, st.st_mtime);
  }
  std::tm utc{};
  gmtime_r(&newest, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

// The methods the records score, "prime" first, then in the registry's order, then any
// other (an --import-name); every scored record must name the same ones.
std::vector<std::string> record_methods(const std::vector<json>& records, const std::string& where) {
  std::set<std::string> names;
  bool first = true;
  for (const json& r : records) {
    if (!r.value("scored", false)) continue;
    std::set<std::string> these;
    for (const auto& [name, value] : r.at("methods").items()) these.insert(name);
    if (first) names = these;
    else if (these != names)
      throw std::runtime_error(where + ": record " + r.at("index").dump() + " scores other methods than the first record");
    first = false;
  }
  std::vector<std::string> ordered;
  for (const auto& e : forecasters())
    if (names.erase(e.name)) ordered.push_back(e.name);
  ordered.insert(ordered.end(), names.begin(), names.end());
  return ordered;
}

// What every record must hold for the run to be browsed: the sample and whether it was scored.
void check_record(const json& r, const std::string& where) {
  if (!r.is_object()) throw std::runtime_error(where + ": expected a record object");
  for (const char* field : {"index", "scene", "target", "t0", "scored"})
    if (!r.contains(field)) throw std::runtime_error(where + ": a record needs \"" + std::string(field) + "\"");
  if (!r["index"].is_number_unsigned() || !r["t0"].is_number_unsigned() || !r["scene"].is_string() ||
      !r["target"].is_string() || !r["scored"].is_boolean())
    throw std::runtime_error(where + ": expected index and t0 whole numbers, scene and target strings, scored a boolean");
  if (r["scored"].get<bool>()) {
    if (!r.contains("methods") || !r["methods"].is_object() || r["methods"].empty())
      throw std::runtime_error(where + ": a scored record needs its \"methods\" object");
    for (const auto& [name, m] : r["methods"].items())
      for (const char* metric : {"minADE1", "minFDE1", "MR1", "minADE6", "minFDE6", "MR6"})
        if (!m.contains(metric) || !(m[metric].is_number() || m[metric].is_boolean()))
          throw std::runtime_error(where + ": method " + name + " has no " + metric);
  }
}

RunRecords read_per_sample(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  RunRecords run;
  run.path = path;
  run.source = RunSource::PerSample;
  std::string text;
  std::set<std::size_t> seen;
  for (std::size_t line = 1; std::getline(in, text); ++line) {
    if (text.empty()) continue;
    const std::string where = path + ": line " + std::to_string(line);
    json r;
    try {
      r = json::parse(text);
    } catch (const json::exception& e) {
      throw std::runtime_error(where + ": not JSON: " + e.what());
    }
    check_record(r, where);
    if (!seen.insert(r["index"].get<std::size_t>()).second)
      throw std::runtime_error(where + ": sample index " + r["index"].dump() + " appears twice");
    run.records.push_back(std::move(r));
  }
  if (run.records.empty()) throw std::runtime_error(path + ": no record (a `prime eval --per-sample` file has one per line)");
  std::sort(run.records.begin(), run.records.end(),
            [](const json& a, const json& b) { return a["index"].get<std::size_t>() < b["index"].get<std::size_t>(); });
  run.methods = record_methods(run.records, path);
  run.run = {{"methods", run.methods}};
  run.files = {path};
  return run;
}

RunRecords read_shard_folder(const std::string& dir) {
  MergedShards merged = read_shards(dir, kEvalShardKind);
  RunRecords run;
  run.path = dir;
  run.source = RunSource::Shards;
  run.run = merged.run;
  run.files = merged.files;
  for (std::size_t i = 0; i < merged.records.size(); ++i)
    check_record(merged.records[i], dir + ": record " + merged.records[i]["index"].dump());
  run.records = std::move(merged.records);
  if (run.run.contains("methods") && run.run["methods"].is_array()) run.methods = run.run["methods"].get<std::vector<std::string>>();
  else run.methods = record_methods(run.records, dir);
  return run;
}

RunRecords read_imported(const std::string& path, RunSource source) {
  RunRecords run;
  run.path = path;
  run.source = source;
  run.forecasts = read_predictions(path);
  if (run.forecasts.empty()) throw std::runtime_error(path + ": no prediction in it");
  run.imported_method = fs::path(path).stem().string();
  run.methods = {run.imported_method};
  run.files = {path};
  return run;
}

}  // namespace

RunRecords read_run(const std::string& path) {
  if (fs::is_directory(path)) {
    RunRecords run = read_shard_folder(path);
    run.date = modification_time(run.files);
    return run;
  }
  if (!fs::exists(path)) throw std::runtime_error(path + ": no such file or folder");
  if (path.size() > 8 && path.substr(path.size() - 8) == ".parquet") {
    RunRecords run = read_imported(path, RunSource::Submission);
    run.date = modification_time(run.files);
    return run;
  }
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string first;
  while (first.empty() && std::getline(in, first)) {}
  json head;
  try {
    head = json::parse(first);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": line 1: not JSON: " + e.what());
  }
  RunRecords run;
  if (head.is_object() && head.contains("kind") && head.contains("shards"))
    throw std::runtime_error(path + ": a shard file (shard " + head.value("shard", json()).dump() + " of " + head["shards"].dump() +
                             "): give its folder " + fs::path(path).parent_path().string() + " to --runs, so every shard is checked");
  if (head.is_object() && head.contains("trajectories")) run = read_imported(path, RunSource::Exchange);
  else if (head.is_object() && head.contains("index")) run = read_per_sample(path);
  else
    throw std::runtime_error(path + ": line 1: neither a per-sample record ({index, scene, target, t0, scored, methods}), "
                             "a shard folder, nor predictions ({scene, target, t0, trajectories, probabilities})");
  run.date = modification_time(run.files);
  return run;
}

void check_run_data(const RunRecords& run, const io::DatasetIndex& index) {
  if (run.run.contains("data") && run.run["data"].is_string()) {
    std::error_code ec1, ec2;
    const std::string recorded = run.run["data"].get<std::string>();
    const fs::path a = fs::weakly_canonical(recorded, ec1), b = fs::weakly_canonical(index.root, ec2);
    if (ec1 || ec2 || a != b)
      throw std::runtime_error(run.path + ": this run was made on --data " + recorded + ", the server serves " + index.root +
                               ": serve that folder (--data " + recorded + ") to browse it");
  }
  std::set<std::string> scenes;
  for (const auto& e : index.scenes) scenes.insert(e.id);
  for (const json& r : run.records)
    if (!scenes.count(r.at("scene").get<std::string>()))
      throw std::runtime_error(run.path + ": record " + r.at("index").dump() + " names scene " + r["scene"].get<std::string>() +
                               ", which " + index.root + " does not hold: serve the data the run was made on");
}

void score_imported_run(RunRecords& run, const io::DatasetIndex& index, const RunSettings& settings, const json& tunables) {
  std::set<std::string> scene_ids, used;
  for (const auto& [key, f] : run.forecasts) scene_ids.insert(key.substr(0, key.find('/')));
  SampleFilter filter;
  filter.scenes.assign(scene_ids.begin(), scene_ids.end());
  for (const std::string& id : filter.scenes)
    if (std::none_of(index.scenes.begin(), index.scenes.end(), [&](const io::SceneEntry& e) { return e.id == id; }))
      throw std::runtime_error(run.path + ": predictions for scene " + id + ", which " + index.root + " does not hold");
  const MethodSet methods({run.imported_method}, MethodModels{nullptr, nullptr, nullptr, nullptr, &run.forecasts},
                          run.imported_method);
  run.records.clear();
  try {
    for_each_sample(
        index, filter, settings.samples,
        [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
          const std::string exact = sample_key(scene.id, sample.target_id, sample.t0);
          const std::string any = scene.id + "/" + sample.target_id + "/*";
          const std::string& key = run.forecasts.count(exact) ? exact : any;
          if (!run.forecasts.count(key)) return;
          try {
            run.records.push_back(evaluate_sample(scene, sample, i, methods, settings));
          } catch (const InputError&) {
            throw;
          } catch (const std::exception& e) {
            throw InputError("runs", run.path + ": " + e.what());  // a wrong file: stop, do not skip
          }
          used.insert(key);
        },
        "runs");
  } catch (const InputError& e) {
    throw std::runtime_error(e.what());
  }
  for (const auto& [key, f] : run.forecasts)
    if (!used.count(key))
      throw std::runtime_error(run.path + ": no sample " + key + " in " + index.root + " at this setting (" +
                               std::to_string(settings.samples.history_s) + " s observed, " +
                               std::to_string(settings.samples.future_s) +
                               " s predicted; serve with the --setting the predictions were made for)");
  run.run = {{"data", index.root},
             {"import", run.path},
             {"methods", run.methods},
             {"setting", {{"history_s", settings.samples.history_s}, {"future_s", settings.samples.future_s}}},
             {"tunables", tunables}};
}

}  // namespace prime::pipeline
