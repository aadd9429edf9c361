// prime eval: the paper's Table 1 columns for PRIME and the baselines, side by side, on the
// same samples, with per-sample results in JSON lines for browsing failures; shards of a
// dataset-scale run and their merge.
#include "commands.h"
#include "evaluation.h"
#include "io/av2_submission.h"
#include "scene/resample.h"
#include "model_args.h"
#include "param_args.h"
#include "pipeline/scoring.h"
#include "pipeline/shard_files.h"
#include "pipeline/training_domain.h"
#include "scene_args.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>

namespace prime::cli {

namespace {

using nlohmann::json;
using namespace pipeline;

constexpr const char* kShardKind = "eval";

std::ofstream open_output(const std::optional<std::string>& path) {
  std::ofstream out;
  if (path) {
    out.open(*path);
    if (!out) throw std::runtime_error("cannot write " + *path);
  }
  return out;
}

// The model's training samples in initial-speed bands (pipeline/training_domain.h): as its
// notes record them (split.training_domain, written by `prime train` since it does), else
// counted here on the training side of the fixed split its notes name, where --data holds
// those scenes; else {"unknown": why}.
json training_speed_bands(const std::string& notes_json, const std::string& model_path, const io::DatasetIndex& index,
                          const RunSettings& settings) {
  json notes;
  try {
    notes = json::parse(notes_json);
  } catch (const json::exception&) {
    return {{"unknown", "the notes of " + model_path + " are not readable"}};
  }
  const json split = notes.value("split", json::object());
  if (split.contains("training_domain") && split["training_domain"].contains("speed_bands")) {
    try {
      const SpeedBandCounts counts = speed_band_counts_from_json(split["training_domain"]["speed_bands"], model_path);
      return {{"speed_bands", speed_band_counts_json(counts)}, {"from", "recorded in " + model_path}};
    } catch (const std::invalid_argument& e) {
      return {{"unknown", std::string("a damaged training-domain record: ") + e.what()}};
    }
  }
  if (!split.contains("fixed_split") || !split["fixed_split"].contains("file") || !split["fixed_split"].contains("trained_on"))
    return {{"unknown", model_path + " records neither its training samples' speeds nor a fixed split to count them on"}};
  const std::string file = repository_file(split["fixed_split"]["file"].get<std::string>());
  SampleFilter training;
  try {
    training.scenes = read_split(file, split["fixed_split"]["trained_on"].get<std::string>());
  } catch (const std::exception& e) {
    return {{"unknown", std::string("the split its notes name cannot be read: ") + e.what()}};
  }
  const bool any = std::any_of(index.scenes.begin(), index.scenes.end(),
                               [&](const io::SceneEntry& e) { return training.selects(e.id); });
  if (!any) return {{"unknown", "none of its training scenes (" + file + ", list \"" +
                                    split["fixed_split"]["trained_on"].get<std::string>() + "\") is in --data"}};
  const SpeedBandCounts counts = count_speed_bands(index, training, settings.samples, settings.generator.kalman);
  return {{"speed_bands", speed_band_counts_json(counts)},
          {"from", "counted on the training side of " + file + " in --data, at this run's sample settings (" + model_path +
                       " records none)"}};
}

// The report: what ran (data, model, setting) and the tables computed from the records;
// beside the scored samples' speed bands, the model's training samples' (where known).
json report_json(const json& run, const json& summary, const std::string& shard) {
  json out{{"data", run["data"]}, {"model", run["model"]}, {"shard", shard}, {"setting", run["setting"]}};
  if (!run["regressor"].is_null()) out["regressor_model"] = run["regressor"];
  out.update(summary);
  out["training_domain"] = run_training_domain(run, summary);
  return out;
}

// The report's account of the dataset walk: scenes selected, without samples under this
// setting, failed to load (named), and the samples left out because they failed.
void add_walk(json& report, const json& scenes) { report["scenes"] = scenes; }

int print_report(const ParsedArgs& args, const json& report, const std::vector<std::string>& methods) {
  // The training-domain warning reaches a scripted run's log too.
  const json& domain = report["training_domain"];
  if (domain.contains("warning") && domain["warning"].is_string())
    std::cerr << "eval: warning: " << domain["warning"].get<std::string>() << "\n";
  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
    return 0;
  }
  std::printf("data %s, %zu samples (shard %s), model %s\nall samples: oracle MR %.3f, %zu PRIME fallbacks to CV, %zu "
              "without ground truth, %zu failed\n",
              report["data"].get<std::string>().c_str(), report["samples"].get<std::size_t>(),
              report["shard"].get<std::string>().c_str(), report["model"].get<std::string>().c_str(),
              report["oracle_MR"].get<double>(), report["prime_fallbacks_to_cv"].get<std::size_t>(),
              report["samples_without_full_truth"].get<std::size_t>(), report["samples_failed"].size());
  if (report.contains("scenes") && report["scenes"].contains("selected"))
    std::printf("scenes: %zu selected, %zu without a sample in this setting (skipped), %zu failed to load\n",
                report["scenes"]["selected"].get<std::size_t>(), report["scenes"]["without_samples"].get<std::size_t>(),
                report["scenes"]["failed"].size());
  if (report.contains("regressor_model")) std::printf("regressor model %s\n", report["regressor_model"].get<std::string>().c_str());
  print_method_tables(report, methods);
  return 0;
}

int merge(const ParsedArgs& args) {
  const MergedShards merged = read_shards(*args.get("merge"), kShardKind);
  const auto methods = merged.run.at("methods").get<std::vector<std::string>>();
  std::ofstream per_sample = open_output(args.get("per-sample"));
  for (const auto& r : merged.records)
    if (per_sample) per_sample << r.dump() << "\n";
  std::cerr << "eval: merged " << merged.records.size() << " records of " << merged.shards << " shards\n";
  json report = report_json(merged.run, summarize_records(merged.records, methods),
                            "merged " + std::to_string(merged.shards) + " shards");
  add_walk(report, merged.walk.value("scenes", json::object()));
  return print_report(args, report, methods);
}

int eval(const ParsedArgs& args) {
  if (args.has("merge")) return merge(args);
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  std::vector<std::string> methods = method_list(args.get("baselines").value_or("cv,ranker"));
  const std::string model_path = resolve_model_path(args.get("model"), params);
  const Evaluator model = load_model_for(model_path, params);
  const io::DatasetIndex index = index_or_fail(root);
  SampleFilter filter = filter_from_args(args);
  apply_held_out(args, filter, model.notes_json(), model_path);
  const RunSettings settings = RunSettings::from(params);
  std::ofstream per_sample = open_output(args.get("per-sample"));
  std::ofstream exported = open_output(args.get("export"));
  std::vector<io::AgentForecast> submission;  // written at the end, when --submission
  const io::SubmissionForm submission_form =
      args.has("submission-multi-agent") ? io::SubmissionForm::MultiAgent : io::SubmissionForm::SingleAgent;
  if (args.has("submission") &&
      std::llround(settings.samples.future_s / kBenchmarkStep) != static_cast<long long>(io::kAv2ChallengeHorizon))
    throw UsageError("--submission: the Argoverse 2 challenge scores " + std::to_string(io::kAv2ChallengeHorizon) +
                     " future steps (6 s at 10 Hz), this run predicts " + std::to_string(settings.samples.future_s) +
                     " s: run with --setting av2");
  std::set<std::string> submitted;                 // scene/target pairs in it
  const BaselineModels baselines = load_baselines(args, methods, index, filter, params, settings);
  std::map<std::string, Forecast> imported;
  const std::string imported_name = args.get("import-name").value_or("imported");
  if (auto path = args.get("import")) {
    imported = read_predictions(*path);
    methods.push_back(imported_name);
  }
  const MethodModels models{&model, nullptr, baselines.regressor ? &*baselines.regressor : nullptr,
                            baselines.nn ? &*baselines.nn : nullptr, args.has("import") ? &imported : nullptr};
  const MethodSet method_set(methods, models, imported_name);
  const std::optional<std::string>& regressor_path = baselines.regressor_path;

  json tunables = json::object();
  for (const auto& spec : params.specs()) tunables[spec.name] = params.get(spec.name);
  const json run{{"data", root},
                 {"model", model_path},
                 {"regressor", regressor_path ? json(*regressor_path) : json(nullptr)},
                 {"import", args.get("import") ? json(*args.get("import")) : json(nullptr)},
                 {"methods", methods},
                 {"scenes", filter.scenes},
                 {"limit", filter.limit == SIZE_MAX ? json(nullptr) : json(filter.limit)},
                 {"setting", {{"history_s", settings.samples.history_s}, {"future_s", settings.samples.future_s}}},
                 {"tunables", tunables},
                 {"training_speed_bands", training_speed_bands(model.notes_json(), model_path, index, settings)}};
  std::optional<ShardWriter> shard_out;
  if (auto dir = args.get("out")) shard_out.emplace(*dir, kShardKind, filter.shard, run);

  std::vector<json> records;
  const DatasetWalk walk = for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t index) {
        std::map<std::string, Forecast> forecasts;
        const bool keep = exported || args.has("submission");
        json record = evaluate_sample(scene, sample, index, method_set, settings, keep ? &forecasts : nullptr);
        if (keep && !record.contains("failed")) {
          const Forecast& f = forecasts.at("prime");
          if (exported) exported << prediction_line(scene.id, sample.target_id, sample.t0, f).dump() << "\n";
          if (args.has("submission")) {
            if (!submitted.insert(scene.id + "/" + sample.target_id).second)
              throw UsageError("--submission: an AV2 submission holds one forecast per (scenario, track), but " + scene.id +
                               "/" + sample.target_id + " has several windows (a long log): use --export");
            submission.push_back({{scene.id, sample.target_id, f.trajectories, f.probabilities},
                                  sample.origin == SampleOrigin::Focal});
          }
        }
        if (per_sample) per_sample << record.dump() << "\n";
        if (shard_out) shard_out->write(record);
        records.push_back(std::move(record));
      },
      "eval");
  if (shard_out) std::cerr << "eval: wrote " << shard_out->finish(walk.to_json()) << "\n";
  if (const auto path = args.get("submission")) {
    std::vector<io::SubmissionForecast> challenge;
    try {
      challenge = io::challenge_submission(submission, submission_form);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--submission: ") + e.what());
    }
    io::write_av2_submission_file(*path, challenge);
    std::cerr << "eval: wrote " << challenge.size() << " forecasts in the AV2 "
              << (submission_form == io::SubmissionForm::MultiAgent ? "multi-agent" : "single-agent")
              << " submission form to " << *path << "\n";
  }
  json report = report_json(run, summarize_records(records, methods), filter.shard.text());
  add_walk(report, walk.scenes_json());
  return print_report(args, report, methods);
}

}  // namespace

std::vector<CommandSpec> eval_commands() {
  return {{"eval", "metrics of PRIME and baselines side by side (Table 1 columns), per-sample results as JSON lines",
           with_params(with_selection({text("data", "DIR", "dataset folder"),
                        text("model", "PATH", "model file, or A.pt+B.pt to score an ensemble of them (default samples/model/prime.pt)"),
                        text("baselines", "LIST", "comma-separated: cv, ranker, regressor, nn (default cv,ranker; nn needs --held-out or --scenes)"),
                        text("regressor", "PATH", "the learned regressor's model file (default samples/model/regressor.pt)"),
                        text("per-sample", "FILE", "write one JSON line per sample (every method's metrics, the oracle)"),
                        text("export", "FILE", "write PRIME's predictions in the exchange form (JSON lines, see README)"),
                        text("submission", "FILE", "write PRIME's predictions as an Argoverse 2 challenge submission (parquet; the focal track per scenario; needs --setting av2)"),
                        flag("submission-multi-agent", "with --submission: the multi-agent form (every scored track, one probability vector per scenario)"),
                        text("import", "FILE", "score another model's predictions (exchange form, or an AV2 submission .parquet)"),
                        text("import-name", "NAME", "method name for --import (default imported)"),
                        text("out", "DIR", "write this shard's records to DIR/eval-shard-I-of-N.jsonl for --merge"),
                        text("merge", "DIR", "combine the shard files in DIR into the tables of a single run (no --data)"),
                        flag("held-out", "only the scenes the model's training held out for validation (from its notes)"),
                        threads_option("torch threads (default 1: shared machines slow down badly with more)"),
                        flag("json", "print one JSON document")})),
           eval}};
}

}  // namespace prime::cli
