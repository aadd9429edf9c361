// prime generate: run PRIME's model-based generator on one sample, or over a whole dataset
// with --stats to measure how well the candidate sets cover the ground truth.
#include "commands.h"
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "io/candidate_json.h"
#include "param_args.h"
#include "scene_args.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

namespace prime::cli {

namespace {

using nlohmann::json;

io::StateDetail state_detail(const ParsedArgs& args) {
  const std::string v = args.get("states").value_or("feasible");
  if (v == "none") return io::StateDetail::None;
  if (v == "feasible") return io::StateDetail::Feasible;
  if (v == "all") return io::StateDetail::All;
  throw UsageError("--states expects none, feasible or all, got '" + v + "'");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

int generate_one(const ParsedArgs& args, const ParamSet& params) {
  const io::DatasetIndex index = index_or_fail(args.require("data"));
  const Scene scene = io::load_scene(find_scene(index, args.require("scene")));
  const PredictionSample sample =
      choose_sample(scene, SampleSettings::from(params), args.get("target"), args.get("t0"));
  const GeneratorSettings settings = GeneratorSettings::from(params);
  const CandidateSet set = generate_candidates(scene, sample, settings);
  const auto best = oracle(set, scene, sample);
  std::cout << io::candidate_set_json(set, state_detail(args), best).dump() << "\n";
  return 0;
}

int generate_stats(const ParsedArgs& args, const ParamSet& params) {
  const std::string root = args.require("data");
  const io::DatasetIndex index = index_or_fail(root);
  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings settings = GeneratorSettings::from(params);
  const std::size_t limit = args.get("limit") ? std::stoul(*args.get("limit")) : SIZE_MAX;

  std::size_t samples = 0, with_paths = 0, with_feasible = 0, misses = 0, with_oracle = 0;
  double paths = 0, reachable = 0, feasible = 0, candidates = 0, ade = 0, fde = 0, generator_ms = 0;
  std::vector<double> times, feasible_counts;
  std::array<std::size_t, kRejectReasons.size() + 1> reasons{};
  std::map<std::string, std::size_t> failures;
  for (const auto& entry : index.scenes) {
    if (samples >= limit) break;
    if (auto only = args.get("scene"); only && entry.id != *only) continue;
    Scene scene;
    try {
      scene = io::load_scene(entry);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << " (scene skipped)\n";
      continue;
    }
    const SampleSelection selection = select_samples(scene, sample_settings);
    std::cerr << "generate: " << scene.id << ": " << selection.samples.size() << " samples\n";
    for (const auto& sample : selection.samples) {
      if (samples >= limit) break;
      ++samples;
      const CandidateSet set = generate_candidates(scene, sample, settings);
      paths += static_cast<double>(set.paths.size());
      reachable += static_cast<double>(set.reachable_paths());
      feasible += static_cast<double>(set.feasible.size());
      feasible_counts.push_back(static_cast<double>(set.feasible.size()));
      candidates += static_cast<double>(set.total_candidates());
      generator_ms += set.timing.total_ms;
      times.push_back(set.timing.total_ms);
      for (std::size_t r = 0; r < reasons.size(); ++r) reasons[r] += set.rejected_by_reason[r];
      with_paths += !set.paths.empty();
      with_feasible += !set.feasible.empty();
      if (!set.failure.empty()) ++failures[set.failure.substr(0, set.failure.find(" in scene"))];
      const auto best = oracle(set, scene, sample);
      if (best) {
        ++with_oracle;
        ade += best->ade;
        fde += best->fde;
        misses += best->miss;
      } else {
        ++misses;  // no feasible candidate: the set cannot cover the truth
      }
    }
  }
  const double n = std::max<double>(1.0, static_cast<double>(samples));
  json rejected = json::object();
  for (RejectReason r : kRejectReasons) rejected[to_string(r)] = reasons[static_cast<std::size_t>(r)];
  const json report{
      {"data", root},
      {"setting", {{"history_s", sample_settings.history_s}, {"future_s", sample_settings.future_s}}},
      {"samples", samples},
      {"samples_with_paths", with_paths},
      {"samples_with_feasible", with_feasible},
      {"failures", failures},
      {"paths_per_target", paths / n},
      {"reachable_paths_per_target", reachable / n},
      {"feasible_per_target", feasible / n},
      {"feasible_per_target_median", median(feasible_counts)},
      {"candidates_per_target", candidates / n},
      {"rejected_by_reason", rejected},
      {"oracle_minADE", with_oracle ? ade / static_cast<double>(with_oracle) : 0.0},
      {"oracle_minFDE", with_oracle ? fde / static_cast<double>(with_oracle) : 0.0},
      {"oracle_MR", static_cast<double>(misses) / n},
      {"time_per_target_ms", generator_ms / n},
      {"time_per_target_ms_median", median(times)},
      {"candidates_per_ms", generator_ms > 0 ? candidates / generator_ms : 0.0},
  };
  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
    return 0;
  }
  std::printf("samples                 %zu (with paths %zu, with feasible candidates %zu)\n", samples, with_paths, with_feasible);
  std::printf("paths per target        %.2f (reachable %.2f)\n", paths / n, reachable / n);
  std::printf("feasible per target     %.1f (median %.0f of %.1f sampled)\n", feasible / n, median(feasible_counts), candidates / n);
  std::printf("rejected by reason     ");
  for (RejectReason r : kRejectReasons) std::printf(" %s=%zu", to_string(r), reasons[static_cast<std::size_t>(r)]);
  std::printf("\noracle minADE / minFDE  %.3f / %.3f m\n", report["oracle_minADE"].get<double>(), report["oracle_minFDE"].get<double>());
  std::printf("oracle MR (2 m)         %.2f %% (samples without a feasible candidate count as misses)\n", 100.0 * misses / n);
  std::printf("time per target         %.2f ms mean, %.2f ms median; %.0f candidates per ms (one thread)\n", generator_ms / n,
              median(times), report["candidates_per_ms"].get<double>());
  for (const auto& [why, count] : failures) std::printf("no candidates: %-40s %zu\n", why.c_str(), count);
  return 0;
}

int generate(const ParsedArgs& args) {
  const ParamSet params = params_from_args(args);
  return args.has("stats") ? generate_stats(args, params) : generate_one(args, params);
}

}  // namespace

std::vector<CommandSpec> generate_commands() {
  return {{"generate",
           "run the model-based generator: candidate set of one sample as JSON, or coverage --stats over a dataset",
           with_params({{"data", "DIR", "dataset folder"},
                        {"scene", "ID", "scene id (required without --stats; with --stats, only this scene)"},
                        {"target", "ID", "target track (default: the scene's first sample)"},
                        {"t0", "STEP", "current step index (default: the sample's)"},
                        {"states", "none|feasible|all", "which candidates carry per-step states (default feasible)"},
                        {"stats", "", "report coverage over every sample of the dataset"},
                        {"limit", "N", "with --stats: stop after N samples"},
                        {"json", "", "with --stats: print one JSON object"}}),
           generate}};
}

}  // namespace prime::cli
