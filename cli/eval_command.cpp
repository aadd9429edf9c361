// prime eval: the paper's Table 1 columns for PRIME and the baselines, side by side, on the
// same samples, with per-sample results in JSON lines for browsing failures; shards of a
// dataset-scale run and their merge.
#include "baselines/nearest_neighbour.h"
#include "baselines/regressor.h"
#include "commands.h"
#include "evaluation.h"
#include "io/av2_submission.h"
#include "model_args.h"
#include "param_args.h"
#include "shard_files.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>

namespace prime::cli {

namespace {

using nlohmann::json;

constexpr const char* kShardKind = "eval";

std::ofstream open_output(const std::optional<std::string>& path) {
  std::ofstream out;
  if (path) {
    out.open(*path);
    if (!out) throw std::runtime_error("cannot write " + *path);
  }
  return out;
}

// The report: what ran (data, model, setting) and the tables computed from the records.
json report_json(const json& run, const json& summary, const std::string& shard) {
  json out{{"data", run["data"]}, {"model", run["model"]}, {"shard", shard}, {"setting", run["setting"]}};
  if (!run["regressor"].is_null()) out["regressor_model"] = run["regressor"];
  out.update(summary);
  return out;
}

int print_report(const ParsedArgs& args, const json& report, const std::vector<std::string>& methods) {
  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
    return 0;
  }
  std::printf("data %s, %zu samples (shard %s), model %s\nall samples: oracle MR %.3f, %zu PRIME fallbacks to CV\n",
              report["data"].get<std::string>().c_str(), report["samples"].get<std::size_t>(),
              report["shard"].get<std::string>().c_str(), report["model"].get<std::string>().c_str(),
              report["oracle_MR"].get<double>(), report["prime_fallbacks_to_cv"].get<std::size_t>());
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
  const json report = report_json(merged.run, summarize_records(merged.records, methods),
                                  "merged " + std::to_string(merged.shards) + " shards");
  return print_report(args, report, methods);
}

int eval(const ParsedArgs& args) {
  if (args.has("merge")) return merge(args);
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  std::vector<std::string> methods = method_list(args.get("baselines"));
  const std::string model_path = resolve_model_path(args.get("model"), params);
  const Evaluator model = load_model_for(model_path, params);
  std::optional<Regressor> regressor;
  std::optional<std::string> regressor_path;
  if (std::find(methods.begin(), methods.end(), "regressor") != methods.end()) {
    regressor_path = resolve_model_path(args.get("regressor"), params, ModelKind::Regressor);
    regressor.emplace(load_regressor_for(*regressor_path, params));
  }
  SampleFilter filter = SampleFilter::from(args);
  apply_held_out(args, filter, model, model_path);
  const EvalSettings settings = EvalSettings::from(params);
  std::ofstream per_sample = open_output(args.get("per-sample"));
  std::ofstream exported = open_output(args.get("export"));
  std::vector<io::SubmissionForecast> submission;  // written at the end, when --submission
  std::set<std::string> submitted;                 // scene/target pairs in it
  std::map<std::string, Forecast> imported;
  std::optional<NearestNeighbourLibrary> nn;
  if (std::find(methods.begin(), methods.end(), "nn") != methods.end())
    nn.emplace(build_nn_library(root, filter, params, settings));
  MethodModels models{&model, regressor ? &*regressor : nullptr, nn ? &*nn : nullptr, nullptr,
                      args.get("import-name").value_or("imported")};
  if (auto path = args.get("import")) {
    imported = read_predictions(*path);
    models.imported = &imported;
    methods.push_back(models.imported_name);
  }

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
                 {"tunables", tunables}};
  std::optional<ShardWriter> shard_out;
  if (auto dir = args.get("out")) shard_out.emplace(*dir, kShardKind, filter.shard, run);

  std::vector<json> records;
  for_each_sample(
      root, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t index) {
        std::map<std::string, Forecast> forecasts;
        const bool keep = exported || args.has("submission");
        json record = evaluate_sample(scene, sample, index, methods, models, settings, keep ? &forecasts : nullptr);
        if (keep && record["scored"].get<bool>()) {
          const Forecast& f = forecasts.at("prime");
          if (exported) exported << prediction_line(scene.id, sample.target_id, sample.t0, f).dump() << "\n";
          if (args.has("submission")) {
            if (!submitted.insert(scene.id + "/" + sample.target_id).second)
              throw UsageError("--submission: an AV2 submission holds one forecast per (scenario, track), but " + scene.id +
                               "/" + sample.target_id + " has several windows (a long log): use --export");
            submission.push_back({scene.id, sample.target_id, f.trajectories, f.probabilities});
          }
        }
        if (per_sample) per_sample << record.dump() << "\n";
        if (shard_out) shard_out->write(record);
        records.push_back(std::move(record));
      },
      "eval");
  if (shard_out) std::cerr << "eval: wrote " << shard_out->finish() << "\n";
  if (const auto path = args.get("submission")) {
    io::write_av2_submission_file(*path, submission);
    std::cerr << "eval: wrote " << submission.size() << " forecasts in the AV2 submission columns to " << *path << "\n";
  }
  return print_report(args, report_json(run, summarize_records(records, methods), filter.shard.text()), methods);
}

}  // namespace

std::vector<CommandSpec> eval_commands() {
  return {{"eval", "metrics of PRIME and baselines side by side (Table 1 columns), per-sample results as JSON lines",
           with_params({{"data", "DIR", "dataset folder"},
                        {"model", "PATH", "model file (default samples/model/prime.pt)"},
                        {"baselines", "LIST", "comma-separated: cv, ranker, regressor, nn (default cv,ranker; nn needs --held-out or --scenes)"},
                        {"regressor", "PATH", "the learned regressor's model file (default samples/model/regressor.pt)"},
                        {"per-sample", "FILE", "write one JSON line per sample (every method's metrics, the oracle)"},
                        {"export", "FILE", "write PRIME's predictions in the exchange form (JSON lines, see README)"},
                        {"submission", "FILE", "write PRIME's predictions as an Argoverse 2 challenge submission (parquet)"},
                        {"import", "FILE", "score another model's predictions (exchange form, or an AV2 submission .parquet)"},
                        {"import-name", "NAME", "method name for --import (default imported)"},
                        {"shard", "I/N", "evaluate every N-th sample starting at I (deterministic)"},
                        {"out", "DIR", "write this shard's records to DIR/eval-shard-I-of-N.jsonl for --merge"},
                        {"merge", "DIR", "combine the shard files in DIR into the tables of a single run (no --data)"},
                        {"limit", "N", "only the first N samples of the dataset (before sharding)"},
                        {"scenes", "LIST", "only these scene ids"},
                        {"held-out", "", "only the scenes the model's training held out for validation (from its notes)"},
                        {"threads", "N", "torch threads (default 1: shared machines slow down badly with more)"},
                        {"json", "", "print one JSON document"}}),
           eval}};
}

}  // namespace prime::cli
