// prime generate: run PRIME's model-based generator on one sample, or over a whole dataset
// with --stats to measure how well the candidate sets cover the ground truth.
#include "commands.h"
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "io/candidate_json.h"
#include "param_args.h"
#include "pipeline/dataset_source.h"
#include "pipeline/shard_files.h"
#include "scene_args.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

namespace prime::cli {

namespace {

using nlohmann::json;
using namespace pipeline;

io::StateDetail state_detail(const ParsedArgs& args) {
  const std::string v = args.get("states").value_or("feasible");
  if (v == "none") return io::StateDetail::None;
  if (v == "feasible") return io::StateDetail::Feasible;
  if (v == "all") return io::StateDetail::All;
  throw UsageError("--states expects none, feasible or all, got '" + v + "'");
}

constexpr double kMovingSpeed = 0.5;         // m/s
constexpr double kMovingDisplacement = 1.0;  // m over the horizon

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

int generate_one(const ParsedArgs& args, const ParamSet& params) {
  const io::DatasetIndex index = index_or_fail(args.require("data"));
  const Scene scene = pipeline::load_sample_scene(find_scene(index, args.require("scene")));
  const PredictionSample sample =
      sample_from_args(scene, SampleSettings::from(params), args.get("target"), args.get_count("t0"));
  const GeneratorSettings settings = GeneratorSettings::from(params);
  const CandidateSet set = generate_candidates(scene, sample, settings);
  const auto best = oracle(set, scene, sample);
  std::cout << io::candidate_set_json(set, state_detail(args), best).dump() << "\n";
  return 0;
}

json truth_audit_record(const TruthAudit& audit) {
  if (!audit.available) return nullptr;
  json failures = json::object();
  for (const TruthFailure& f : audit.failures) failures[to_string(f.reason)] = {{"step", f.step}, {"worst", f.worst}};
  return failures;
}

json miss_record(const MissDiagnosis& m) {
  if (m.stage == MissStage::NotMissed) return nullptr;
  json reaching = json::object();
  for (RejectReason r : kRejectReasons)
    if (m.reaching_by_reason[static_cast<std::size_t>(r)] > 0) reaching[to_string(r)] = m.reaching_by_reason[static_cast<std::size_t>(r)];
  return {{"stage", to_string(m.stage)},
          {"reason", m.stage == MissStage::Rejected ? json(to_string(m.reason)) : json(nullptr)},
          {"reaching", m.reaching},
          {"reaching_by_reason", reaching},
          {"nearest_path_offset", m.stage == MissStage::NoLane ? json(nullptr) : json(m.nearest_path_offset)},
          {"truth_travel", m.stage == MissStage::NoLane ? json(nullptr) : json(m.truth_travel)},
          {"truth_offset", m.stage == MissStage::NoLane ? json(nullptr) : json(m.truth_offset)},
          {"sampled_travel", m.stage == MissStage::NoLane ? json(nullptr) : json::array({m.sampled_travel_min, m.sampled_travel_max})}};
}

// One sample's coverage numbers: the record that shard files hold and reports sum.
json coverage_record(const Scene& scene, const PredictionSample& sample, std::size_t index, const GeneratorSettings& settings) {
  const CandidateSet set = generate_candidates(scene, sample, settings);
  json rejected = json::object();
  for (RejectReason r : kRejectReasons) rejected[to_string(r)] = set.rejected_by_reason[static_cast<std::size_t>(r)];
  const auto best = oracle(set, scene, sample);
  // Stationary: neither the estimate nor the recorded future moves (a car waiting at a light
  // that pulls away within the horizon is moving).
  const Track& target = *scene.find_track(sample.target_id);
  const std::size_t last = sample.last_step();
  const bool has_truth = last < target.steps() && target.valid[last];
  const bool moving = set.state.speed >= kMovingSpeed ||
                      target.max_displacement(sample.t0, std::min(sample.last_step(), target.steps() - 1)) > kMovingDisplacement;
  return {{"index", index},
          {"scene", scene.id},
          {"source", pipeline::dataset_source(scene)},
          {"target", sample.target_id},
          {"t0", sample.t0},
          {"moving", moving},
          {"truth_rejected", truth_audit_record(set.truth)},
          {"miss", miss_record(diagnose_miss(set, scene, sample, settings.sampling))},
          {"paths", set.paths.size()},
          {"reachable_paths", set.reachable_paths()},
          {"feasible", set.feasible.size()},
          {"candidates", set.total_candidates()},
          {"generator_ms", set.timing.total_ms},
          {"rejected", rejected},
          {"failure", set.failure.empty() ? json(nullptr) : json(set.failure.substr(0, set.failure.find(" in scene")))},
          {"oracle_ade", best ? json(best->ade) : json(nullptr)},
          {"oracle_fde", best ? json(best->fde) : json(nullptr)},
          // no feasible candidate: the set cannot cover the truth; without a recorded
          // future (test splits) there is nothing to miss, and MR leaves the sample out
          {"has_truth", has_truth},
          {"oracle_miss", has_truth && (!best || best->miss)}};
}

json coverage_report(const std::vector<json>& records) {
  std::size_t samples = 0, with_paths = 0, with_feasible = 0, misses = 0, with_oracle = 0, with_truth = 0;
  double paths = 0, reachable = 0, feasible = 0, candidates = 0, ade = 0, fde = 0, generator_ms = 0;
  std::vector<double> times, feasible_counts;
  std::map<std::string, std::size_t> reasons;
  for (RejectReason r : kRejectReasons) reasons[to_string(r)] = 0;
  std::map<std::string, std::size_t> failures;
  std::size_t moving_without = 0, stationary = 0, stationary_without = 0, audited = 0, truth_rejected = 0;
  std::map<std::string, std::size_t> truth_reasons, miss_stages, miss_reasons;
  for (RejectReason r : kRejectReasons) truth_reasons[to_string(r)] = 0;
  for (MissStage m : {MissStage::NoTruth, MissStage::NoLane, MissStage::NoPath, MissStage::NoProfile, MissStage::Rejected})
    miss_stages[to_string(m)] = 0;
  for (const json& r : records) {
    try {
      const bool moving = r.value("moving", true);
      const bool none_feasible = r.at("feasible").get<std::size_t>() == 0;
      stationary += !moving;
      moving_without += moving && none_feasible;
      stationary_without += !moving && none_feasible;
      if (r.contains("truth_rejected") && !r["truth_rejected"].is_null()) {
        ++audited;
        truth_rejected += !r["truth_rejected"].empty();
        for (const auto& [why, at] : r["truth_rejected"].items()) ++truth_reasons[why];
      }
      if (r.contains("miss") && !r["miss"].is_null()) {
        ++miss_stages[r["miss"].at("stage").get<std::string>()];
        if (!r["miss"].at("reason").is_null()) ++miss_reasons[r["miss"]["reason"].get<std::string>()];
      }
      ++samples;
      paths += r.at("paths").get<double>();
      reachable += r.at("reachable_paths").get<double>();
      feasible += r.at("feasible").get<double>();
      feasible_counts.push_back(r.at("feasible").get<double>());
      candidates += r.at("candidates").get<double>();
      generator_ms += r.at("generator_ms").get<double>();
      times.push_back(r.at("generator_ms").get<double>());
      for (auto& [why, count] : reasons) count += r.at("rejected").at(why).get<std::size_t>();
      with_paths += r.at("paths").get<std::size_t>() > 0;
      with_feasible += r.at("feasible").get<std::size_t>() > 0;
      if (!r.at("failure").is_null()) ++failures[r["failure"].get<std::string>()];
      misses += r.at("oracle_miss").get<bool>();
      with_truth += r.value("has_truth", true);
      if (!r.at("oracle_fde").is_null()) {
        ++with_oracle;
        ade += r.at("oracle_ade").get<double>();
        fde += r.at("oracle_fde").get<double>();
      }
    } catch (const std::exception& e) {
      throw std::runtime_error("record " + r.value("index", json(nullptr)).dump() + ": " + e.what());
    }
  }
  const double n = std::max<double>(1.0, static_cast<double>(samples));
  return {
      {"samples", samples},
      {"samples_with_paths", with_paths},
      {"samples_with_feasible", with_feasible},
      {"stationary_samples", stationary},
      {"moving_without_feasible", moving_without},
      {"stationary_without_feasible", stationary_without},
      {"failures", failures},
      // The checks run on the recorded future: samples whose truth they reject, per check.
      {"truth_audited", audited},
      {"truth_rejected", truth_rejected},
      {"truth_rejected_share", audited ? static_cast<double>(truth_rejected) / static_cast<double>(audited) : 0.0},
      {"truth_rejected_by_reason", truth_reasons},
      // Oracle misses by the stage that lost the truth; for "rejected", by the check.
      {"misses_by_stage", miss_stages},
      {"misses_rejected_by_reason", miss_reasons},
      {"paths_per_target", paths / n},
      {"reachable_paths_per_target", reachable / n},
      {"feasible_per_target", feasible / n},
      {"feasible_per_target_median", median(feasible_counts)},
      {"candidates_per_target", candidates / n},
      {"rejected_by_reason", reasons},
      {"oracle_minADE", with_oracle ? ade / static_cast<double>(with_oracle) : 0.0},
      {"oracle_minFDE", with_oracle ? fde / static_cast<double>(with_oracle) : 0.0},
      {"samples_with_truth", with_truth},
      {"oracle_MR", static_cast<double>(misses) / std::max<double>(1.0, static_cast<double>(with_truth))},
      {"time_per_target_ms", generator_ms / n},
      {"time_per_target_ms_median", median(times)},
      {"candidates_per_ms", generator_ms > 0 ? candidates / generator_ms : 0.0},
  };
}

// The whole report, and the same numbers for every source apart.
json coverage_report_by_source(const std::vector<json>& records) {
  json report = coverage_report(records);
  std::map<std::string, std::vector<json>> by_source;
  for (const json& r : records) by_source[r.value("source", std::string("unknown"))].push_back(r);
  json sources = json::object();
  for (const auto& [name, subset] : by_source) {
    json one = coverage_report(subset);
    // Timings once, for the whole run: per source they would only repeat its noise.
    for (const char* key : {"time_per_target_ms", "time_per_target_ms_median", "candidates_per_ms"}) one.erase(key);
    sources[name] = one;
  }
  report["sources"] = sources;
  return report;
}

void print_reason_counts(const char* label, const json& counts) {
  std::printf("%-24s", label);
  for (const auto& [why, count] : counts.items()) std::printf(" %s=%zu", why.c_str(), count.get<std::size_t>());
  std::printf("\n");
}

int print_coverage(const ParsedArgs& args, const json& report) {
  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
    return 0;
  }
  std::printf("data %s (shard %s)\n", report["data"].get<std::string>().c_str(), report["shard"].get<std::string>().c_str());
  std::printf("samples                 %zu (with paths %zu, with feasible candidates %zu)\n", report["samples"].get<std::size_t>(),
              report["samples_with_paths"].get<std::size_t>(), report["samples_with_feasible"].get<std::size_t>());
  std::printf("paths per target        %.2f (reachable %.2f)\n", report["paths_per_target"].get<double>(),
              report["reachable_paths_per_target"].get<double>());
  std::printf("feasible per target     %.1f (median %.0f of %.1f sampled)\n", report["feasible_per_target"].get<double>(),
              report["feasible_per_target_median"].get<double>(), report["candidates_per_target"].get<double>());
  std::printf("rejected by reason     ");
  for (const auto& [why, count] : report["rejected_by_reason"].items()) std::printf(" %s=%zu", why.c_str(), count.get<std::size_t>());
  std::printf("\noracle minADE / minFDE  %.3f / %.3f m\n", report["oracle_minADE"].get<double>(), report["oracle_minFDE"].get<double>());
  std::printf("oracle MR (2 m)         %.2f %% (of samples with a recorded future; no feasible candidate counts as a miss)\n",
              100.0 * report["oracle_MR"].get<double>());
  std::printf("time per target         %.2f ms mean, %.2f ms median; %.0f candidates per ms (one thread)\n",
              report["time_per_target_ms"].get<double>(), report["time_per_target_ms_median"].get<double>(),
              report["candidates_per_ms"].get<double>());
  for (const auto& [why, count] : report["failures"].items())
    std::printf("no candidates: %-40s %zu\n", why.c_str(), count.get<std::size_t>());
  std::printf("no feasible candidate   %zu moving, %zu stationary (of %zu stationary samples)\n",
              report["moving_without_feasible"].get<std::size_t>(), report["stationary_without_feasible"].get<std::size_t>(),
              report["stationary_samples"].get<std::size_t>());
  std::printf("truth rejected          %zu of %zu audited samples (%.2f %%), per check (a sample may count twice):\n",
              report["truth_rejected"].get<std::size_t>(), report["truth_audited"].get<std::size_t>(),
              100.0 * report["truth_rejected_share"].get<double>());
  print_reason_counts("  truth rejected by", report["truth_rejected_by_reason"]);
  print_reason_counts("misses by stage", report["misses_by_stage"]);
  print_reason_counts("  rejected misses by", report["misses_rejected_by_reason"]);
  if (report.contains("sources")) {
    std::printf("%-22s %7s %9s %8s %9s %10s\n", "per source", "samples", "moving-0", "oracleMR", "truth-rej", "cv-fallback");
    for (const auto& [name, r] : report["sources"].items())
      std::printf("%-22s %7zu %9zu %7.2f%% %8.2f%% %10zu\n", name.c_str(), r["samples"].get<std::size_t>(),
                  r["moving_without_feasible"].get<std::size_t>(), 100.0 * r["oracle_MR"].get<double>(),
                  100.0 * r["truth_rejected_share"].get<double>(), r["samples"].get<std::size_t>() - r["samples_with_feasible"].get<std::size_t>());
  }
  return 0;
}

constexpr const char* kShardKind = "generate-stats";

int generate_stats(const ParsedArgs& args, const ParamSet& params) {
  if (const auto dir = args.get("merge")) {
    const MergedShards merged = read_shards(*dir, kShardKind);
    std::cerr << "generate: merged " << merged.records.size() << " records of " << merged.shards << " shards\n";
    json report{{"data", merged.run.at("data")}, {"setting", merged.run.at("setting")},
                {"shard", "merged " + std::to_string(merged.shards) + " shards"}};
    report.update(coverage_report_by_source(merged.records));
    report["scenes"] = merged.walk.value("scenes", json::object());
    report["samples_failed"] = merged.walk.value("samples_failed", json::array());
    return print_coverage(args, report);
  }
  const std::string root = args.require("data");
  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings settings = GeneratorSettings::from(params);
  const io::DatasetIndex index = index_or_fail(root);
  SampleFilter filter = filter_from_args(args);
  if (const auto only = args.get("scene")) {
    if (args.has("scenes") || args.has("split")) throw UsageError("--scene (one scene) excludes --scenes and --split");
    filter.scenes = {*only};
  }
  json tunables = json::object();
  for (const auto& spec : params.specs()) tunables[spec.name] = params.get(spec.name);
  const json run{{"data", root},
                 {"scenes", filter.scenes},
                 {"limit", filter.limit == SIZE_MAX ? json(nullptr) : json(filter.limit)},
                 {"setting", {{"history_s", sample_settings.history_s}, {"future_s", sample_settings.future_s}}},
                 {"tunables", tunables}};
  std::optional<ShardWriter> shard_out;
  if (const auto dir = args.get("out")) shard_out.emplace(*dir, kShardKind, filter.shard, run);
  std::vector<json> records;
  const DatasetWalk walk = for_each_sample(
      index, filter, sample_settings,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t index) {
        records.push_back(coverage_record(scene, sample, index, settings));
        if (shard_out) shard_out->write(records.back());
      },
      "generate");
  if (shard_out) std::cerr << "generate: wrote " << shard_out->finish(walk.to_json()) << "\n";
  json report{{"data", root}, {"setting", run["setting"]}, {"shard", filter.shard.text()}};
  report.update(coverage_report_by_source(records));
  report["scenes"] = walk.scenes_json();
  report["samples_failed"] = walk.samples_failed_json();
  return print_coverage(args, report);
}

int generate(const ParsedArgs& args) {
  const ParamSet params = params_from_args(args);
  return args.has("stats") ? generate_stats(args, params) : generate_one(args, params);
}

}  // namespace

std::vector<CommandSpec> generate_commands() {
  return {{"generate",
           "run the model-based generator: candidate set of one sample as JSON, or coverage --stats over a dataset",
           with_params(with_selection({text("data", "DIR", "dataset folder"),
                        text("scene", "ID", "scene id (required without --stats; with --stats, only this scene)"),
                        text("target", "ID", "target track (default: the scene's first sample)"),
                        count("t0", "STEP", "current step index (default: the sample's)"),
                        choice("states", {"none", "feasible", "all"}, "which candidates carry per-step states (default feasible)"),
                        flag("stats", "report coverage over every sample of the dataset"),
                        text("out", "DIR", "with --stats: write this shard's records to DIR/generate-stats-shard-I-of-N.jsonl"),
                        text("merge", "DIR", "with --stats: combine the shard files in DIR into one report (no --data)"),
                        flag("json", "with --stats: print one JSON object")})),
           generate}};
}

}  // namespace prime::cli
