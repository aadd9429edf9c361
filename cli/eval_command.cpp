// prime eval: the paper's Table 1 columns for PRIME and the baselines, side by side, on the
// same samples, with per-sample results in JSON lines for browsing failures.
#include "baselines/baselines.h"
#include "commands.h"
#include "evaluator/evaluator.h"
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "metrics/forecast_metrics.h"
#include "model_args.h"
#include "param_args.h"
#include "scene_args.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace prime::cli {

namespace {

using nlohmann::json;

struct MethodTotals {
  MetricTotals k1, k6;
  std::size_t trajectories = 0, infeasible = 0;
};

void score_method(MethodTotals& totals, const Forecast& forecast, const Polyline& gt, const MetricSettings& ms,
                  json& per_sample, const std::string& name) {
  const SampleMetrics m1 = forecast_metrics(forecast, gt, 1, ms);
  const SampleMetrics m6 = forecast_metrics(forecast, gt, 6, ms);
  totals.k1.add(m1);
  totals.k6.add(m6);
  for (const auto& t : forecast.trajectories) {
    ++totals.trajectories;
    totals.infeasible += is_infeasible(t, ms);
  }
  per_sample[name] = {{"minADE1", m1.min_ade}, {"minFDE1", m1.min_fde}, {"minADE6", m6.min_ade},
                      {"minFDE6", m6.min_fde}, {"MR6", m6.miss}, {"best", m6.best}};
}

json method_json(const MethodTotals& t) {
  const MetricTotals a = t.k1.mean(), b = t.k6.mean();
  return {{"minADE1", a.min_ade},
          {"minFDE1", a.min_fde},
          {"MR1", a.miss_rate},
          {"minADE6", b.min_ade},
          {"minFDE6", b.min_fde},
          {"p_minADE6", b.p_min_ade},
          {"p_minFDE6", b.p_min_fde},
          {"brier_minFDE6", b.brier_min_fde},
          {"MR6", b.miss_rate},
          {"infeasible", t.trajectories ? static_cast<double>(t.infeasible) / static_cast<double>(t.trajectories) : 0.0}};
}

std::string sample_key(const std::string& scene, const std::string& target, std::size_t t0) {
  return scene + "/" + target + "/" + std::to_string(t0);
}

// Predictions in the documented exchange form, one JSON object per line:
//   {"scene": ID, "target": ID, "t0": STEP, "trajectories": [[[x, y], ...], ...], "probabilities": [...]}
// with positions at the ground truth's steps t0 + 1 .. t0 + T_F (world frame, metres).
std::map<std::string, Forecast> read_predictions(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::string, Forecast> out;
  std::string text;
  for (std::size_t line = 1; std::getline(in, text); ++line) {
    if (text.empty()) continue;
    const std::string where = path + ": line " + std::to_string(line) + ": ";
    json j;
    try {
      j = json::parse(text);
      Forecast f;
      for (const auto& traj : j.at("trajectories")) {
        Polyline p;
        for (const auto& pt : traj) p.emplace_back(pt.at(0).get<double>(), pt.at(1).get<double>());
        f.trajectories.push_back(std::move(p));
      }
      if (j.contains("probabilities")) f.probabilities = j["probabilities"].get<std::vector<double>>();
      out[sample_key(j.at("scene").get<std::string>(), j.at("target").get<std::string>(), j.at("t0").get<std::size_t>())] =
          std::move(f);
    } catch (const json::exception& e) {
      throw std::runtime_error(where + "expected {scene, target, t0, trajectories, probabilities}: " + e.what());
    }
  }
  return out;
}

json prediction_line(const Scene& scene, const PredictionSample& sample, const Forecast& f) {
  json trajectories = json::array();
  for (const auto& t : f.trajectories) {
    json pts = json::array();
    for (const auto& p : t) pts.push_back({std::round(p.x() * 1e3) / 1e3, std::round(p.y() * 1e3) / 1e3});
    trajectories.push_back(pts);
  }
  return {{"scene", scene.id}, {"target", sample.target_id}, {"t0", sample.t0}, {"trajectories", trajectories},
          {"probabilities", f.probabilities}};
}

std::pair<std::size_t, std::size_t> parse_shard(const std::optional<std::string>& text) {
  if (!text) return {0, 1};
  std::size_t i = 0, n = 0;
  char slash = 0;
  std::istringstream in(*text);
  if (!(in >> i >> slash >> n) || slash != '/' || n == 0 || i >= n || !in.eof())
    throw UsageError("--shard expects I/N with 0 <= I < N, got '" + *text + "'");
  return {i, n};
}

int eval(const ParsedArgs& args) {
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  std::vector<std::string> methods{"prime"};
  for (std::string rest = args.get("baselines").value_or("cv,ranker"); !rest.empty();) {
    const auto comma = rest.find(',');
    const std::string m = rest.substr(0, comma);
    if (m != "cv" && m != "ranker") throw UsageError("--baselines knows cv and ranker, got '" + m + "'");
    methods.push_back(m);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  const std::string model_path = resolve_model_path(args.get("model"));
  const Evaluator model = load_model_for(model_path, params);
  const auto [shard, shards] = parse_shard(args.get("shard"));
  const std::size_t limit = args.get("limit") ? std::stoul(*args.get("limit")) : SIZE_MAX;
  std::ofstream per_sample_out, export_out;
  if (auto path = args.get("per-sample")) {
    per_sample_out.open(*path);
    if (!per_sample_out) throw std::runtime_error("cannot write " + *path);
  }
  if (auto path = args.get("export")) {
    export_out.open(*path);
    if (!export_out) throw std::runtime_error("cannot write " + *path);
  }
  std::map<std::string, Forecast> imported;
  const std::string imported_name = args.get("import-name").value_or("imported");
  if (auto path = args.get("import")) {
    imported = read_predictions(*path);
    methods.push_back(imported_name);
  }
  std::size_t imported_missing = 0;

  const SampleSettings sample_settings = SampleSettings::from(params);
  const GeneratorSettings generator = GeneratorSettings::from(params);
  const PredictSettings predict = PredictSettings::from(params);
  const MetricSettings metric_settings = MetricSettings::from(params);
  std::map<std::string, MethodTotals> totals;
  std::size_t samples = 0, oracle_misses = 0, fallbacks = 0, seen = 0, without_truth = 0;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> only_scenes;
  for (std::string rest = args.get("scenes").value_or(""); !rest.empty();) {
    const auto comma = rest.find(',');
    only_scenes.push_back(rest.substr(0, comma));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  for (const auto& entry : index_or_fail(root).scenes) {
    if (samples >= limit) break;
    if (!only_scenes.empty() && std::find(only_scenes.begin(), only_scenes.end(), entry.id) == only_scenes.end()) continue;
    const Scene scene = io::load_scene(entry);
    for (const auto& sample : select_samples(scene, sample_settings).samples) {
      if (samples >= limit) break;
      if (seen++ % shards != shard) continue;  // deterministic split: sample order is fixed
      const auto truth = ground_truth(scene, sample);
      if (!truth) {
        ++without_truth;  // a gap in the future (sample.require_full_window=0): nothing to score against
        continue;
      }
      ++samples;
      const Track& target = *scene.find_track(sample.target_id);
      const Polyline& gt = *truth;
      const CandidateSet set = generate_candidates(scene, sample, generator);
      const auto best = oracle(set, scene, sample);
      oracle_misses += !best || best->miss;
      json line{{"scene", scene.id}, {"target", sample.target_id}, {"t0", sample.t0},
                {"feasible", set.feasible.size()}, {"oracle_fde", best ? json(best->fde) : json(nullptr)}};
      const TargetState state = set.failure.empty() || !set.feasible.empty()
                                    ? set.state
                                    : estimate_state(target, sample.first_step(), sample.t0, scene.dt, generator.kalman);
      const Forecast cv = constant_velocity_forecast(state, sample.future_steps, scene.dt);
      for (const std::string& m : methods) {
        Forecast f;
        if (m == imported_name && !imported.empty()) {
          const auto it = imported.find(sample_key(scene.id, sample.target_id, sample.t0));
          if (it == imported.end()) {
            ++imported_missing;
            f = cv;  // no prediction for this sample: scored as CV, and counted
          } else {
            f = it->second;
          }
        } else if (m == "cv") {
          f = cv;
        } else if (set.feasible.empty()) {
          f = cv;  // nothing feasible: the generator-based methods fall back to CV
          if (m == "prime") ++fallbacks;
        } else if (m == "prime") {
          const Prediction p = model.predict(scene, sample, set, predict);
          for (const auto& t : p.trajectories) {
            f.trajectories.push_back(positions_at_steps(t.candidate, sample.future_steps, scene.dt));
            f.probabilities.push_back(t.probability);
          }
        } else {
          const RankedCandidates r = rank_by_lane_following(set, predict.k, predict.nms_threshold_m);
          for (std::size_t i = 0; i < r.chosen.size(); ++i) {
            f.trajectories.push_back(positions_at_steps(set.feasible[r.chosen[i]], sample.future_steps, scene.dt));
            f.probabilities.push_back(r.probabilities[i]);
          }
        }
        try {
          score_method(totals[m], f, gt, metric_settings, line, m);
        } catch (const MetricsError& e) {
          throw std::runtime_error(m + " on " + sample_key(scene.id, sample.target_id, sample.t0) + ": " + e.what());
        }
        if (m == "prime" && export_out) export_out << prediction_line(scene, sample, f).dump() << "\n";
      }
      if (per_sample_out) per_sample_out << line.dump() << "\n";
      if (samples % 50 == 0) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cerr << "eval: " << samples << " samples, " << static_cast<int>(samples / s) << " samples/s\n";
      }
    }
  }
  json out{{"data", root},
           {"samples", samples},
           {"model", model_path},
           {"shard", std::to_string(shard) + "/" + std::to_string(shards)},
           {"setting", {{"history_s", sample_settings.history_s}, {"future_s", sample_settings.future_s}}},
           {"oracle_MR", samples ? static_cast<double>(oracle_misses) / static_cast<double>(samples) : 0.0},
           {"prime_fallbacks_to_cv", fallbacks},
           {"imported_missing", imported_missing},
           {"samples_without_full_truth", without_truth},
           {"methods", json::object()}};
  for (const std::string& m : methods) out["methods"][m] = method_json(totals[m]);
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("data %s, %zu samples, model %s, oracle MR %.3f (%zu PRIME fallbacks to CV)\n", root.c_str(), samples,
              model_path.c_str(), out["oracle_MR"].get<double>(), fallbacks);
  std::printf("%-8s %8s %8s %6s | %8s %8s %9s %9s %9s %6s | %8s\n", "method", "minADE1", "minFDE1", "MR1", "minADE6",
              "minFDE6", "p-minADE6", "p-minFDE6", "b-minFDE6", "MR6", "infeas.");
  for (const std::string& m : methods) {
    const json& r = out["methods"][m];
    std::printf("%-8s %8.3f %8.3f %6.3f | %8.3f %8.3f %9.3f %9.3f %9.3f %6.3f | %7.2f%%\n", m.c_str(),
                r["minADE1"].get<double>(), r["minFDE1"].get<double>(), r["MR1"].get<double>(), r["minADE6"].get<double>(),
                r["minFDE6"].get<double>(), r["p_minADE6"].get<double>(), r["p_minFDE6"].get<double>(),
                r["brier_minFDE6"].get<double>(), r["MR6"].get<double>(), 100 * r["infeasible"].get<double>());
  }
  return 0;
}

}  // namespace

std::vector<CommandSpec> eval_commands() {
  return {{"eval", "metrics of PRIME and baselines side by side (Table 1 columns), per-sample results as JSON lines",
           with_params({{"data", "DIR", "dataset folder"},
                        {"model", "PATH", "model file (default samples/model/prime.pt)"},
                        {"baselines", "LIST", "comma-separated: cv, ranker (default both)"},
                        {"per-sample", "FILE", "write one JSON line per sample"},
                        {"export", "FILE", "write PRIME's predictions in the exchange form (JSON lines, see README)"},
                        {"import", "FILE", "score another model's predictions in the same form beside the others"},
                        {"import-name", "NAME", "method name for --import (default imported)"},
                        {"shard", "I/N", "evaluate every N-th sample starting at I (deterministic)"},
                        {"limit", "N", "stop after N samples"},
                        {"scenes", "LIST", "only these scene ids (e.g. the model's validation scenes, see its training log)"},
                        {"threads", "N", "torch threads (default 1: shared machines slow down badly with more)"},
                        {"json", "", "print one JSON document"}}),
           eval}};
}

}  // namespace prime::cli
