// prime experiment tracking | ablation | curves | calibrate: the paper's robustness and
// ablation experiments, training curves and the mode probabilities' fit as commands. Each
// prints a table, writes DIR/<name>.json (and an SVG plot DIR/<name>.svg where it draws
// one), and with --json prints the JSON document instead of the table.
#include "commands.h"
#include "evaluation.h"
#include "model_args.h"
#include "param_args.h"
#include "pipeline/scoring.h"
#include "scene_args.h"
#include "training_curves.h"
#include "evaluator/mode_calibration.h"
#include "generator/candidates.h"
#include "metrics/paired_bootstrap.h"
#include "pipeline/dataset_source.h"
#include "renderer/chart.h"
#include "renderer/svg.h"
#include "scene/imperfect_tracking.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

namespace prime::cli {

namespace {

using nlohmann::json;
using namespace pipeline;
namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text)) throw std::runtime_error("cannot write " + path.string());
}

fs::path output_dir(const ParsedArgs& args) {
  const fs::path dir = args.require("out");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  return dir;
}

// The headline: real scenes when there are any, else synthetic ones.
std::string headline_source(const json& report) {
  return report["by_source"].contains("real") ? "real" : "synthetic";
}

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f %%", 100 * v);
  return buf;
}

// One PRIME model and the samples an experiment runs it on: --model (or the setting's
// default model), the data's index, the selection with --held-out applied.
struct ModelAndSamples {
  std::string model_path;
  Evaluator model;
  io::DatasetIndex index;
  SampleFilter filter;
};
ModelAndSamples model_and_samples(const ParsedArgs& args, const ParamSet& params, const std::string& root) {
  std::string path = resolve_model_path(args.get("model"), params);
  Evaluator model = load_model_for(path, params);
  io::DatasetIndex index = index_or_fail(root);
  SampleFilter filter = filter_from_args(args);
  apply_held_out(args, filter, model.notes_json(), path);
  return {std::move(path), std::move(model), std::move(index), std::move(filter)};
}

int tracking(const ParsedArgs& args) {
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  const std::vector<std::string> methods = method_list(args.get("baselines").value_or("cv,ranker,regressor"));
  const std::vector<double> rates =
      args.get_numbers("drop-rates").value_or(std::vector<double>{0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6});
  const std::uint64_t seed = args.get_count("seed", 1);
  const auto [model_path, model, index, filter] = model_and_samples(args, params, root);
  const fs::path dir = output_dir(args);
  const RunSettings settings = RunSettings::from(params);
  const BaselineModels baselines = load_baselines(args, methods, index, filter, params, settings);
  const MethodSet method_set(methods, {&model, nullptr, baselines.regressor ? &*baselines.regressor : nullptr,
                                       baselines.nn ? &*baselines.nn : nullptr, nullptr});
  const std::optional<std::string>& regressor_path = baselines.regressor_path;

  // Every rate on the same samples, each sample's drops seeded by (seed, sample, rate).
  std::vector<std::vector<json>> records(rates.size());
  for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t i) {
        for (std::size_t r = 0; r < rates.size(); ++r)
          records[r].push_back(
              evaluate_sample(drop_history_points(scene, sample, rates[r], seed), sample, i, method_set, settings));
      },
      "experiment tracking");

  json out{{"data", root},
           {"model", model_path},
           {"regressor_model", regressor_path ? json(*regressor_path) : json(nullptr)},
           {"scenes", filter.scenes},
           {"seed", seed},
           {"drop_rates", rates},
           {"training_augmentation",
            "the models' own: see train.drop_augmentation / train.drop_rate_max in their training logs"},
           {"reports", json::array()},
           {"sources", json::object()}};
  for (std::size_t r = 0; r < rates.size(); ++r) {
    json report = summarize_records(records[r], methods);
    report["drop_rate"] = rates[r];
    out["reports"].push_back(std::move(report));
  }
  out["samples"] = out["reports"][0]["samples"];
  for (const auto& [source, first] : out["reports"][0]["by_source"].items()) {
    json s{{"samples", first["samples"]}, {"oracle_MR", json::array()}, {"methods", json::object()}};
    for (const auto& report : out["reports"]) s["oracle_MR"].push_back(report["by_source"][source]["oracle_MR"]);
    for (const std::string& m : methods) {
      json series{{"MR6", json::array()}, {"minFDE6", json::array()}, {"minADE6", json::array()}};
      for (const auto& report : out["reports"])
        for (const char* metric : {"MR6", "minFDE6", "minADE6"})
          series[metric].push_back(report["by_source"][source]["methods"][m][metric]);
      for (const char* metric : {"MR6", "minFDE6"}) {
        const double at0 = series[metric].front().get<double>(), last = series[metric].back().get<double>();
        series[std::string("relative_increase_") + metric] = at0 > 0 ? json((last - at0) / at0) : json(nullptr);
      }
      s["methods"][m] = std::move(series);
    }
    out["sources"][source] = std::move(s);
  }
  const std::string headline = headline_source(out["reports"][0]);
  out["headline_source"] = headline;

  // Plot: MR6 and minFDE6 against the drop rate, headline source.
  std::vector<std::string> categories;
  for (double r : rates) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.2g", r);
    categories.push_back(buf);
  }
  std::vector<render::Figure> panels;
  for (const char* metric : {"MR6", "minFDE6"}) {
    render::ChartSpec chart;
    chart.title = std::string(metric) + " vs history drop rate (" + headline + " scenes, " +
                  out["sources"][headline]["samples"].dump() + " samples)";
    chart.x_label = "drop rate of observed history points (last kept)";
    chart.y_label = std::string(metric) + (std::string(metric) == "MR6" ? "" : " (m)");
    chart.categories = categories;
    std::size_t i = 0;
    for (const std::string& m : methods)
      chart.series.push_back({m, render::series_colour(i++), out["sources"][headline]["methods"][m][metric].get<std::vector<double>>()});
    panels.push_back(render::line_chart(chart));
  }
  write_text(dir / "tracking.svg", render::render_svg_grid(panels, 2));
  write_text(dir / "tracking.json", out.dump(2) + "\n");
  std::cerr << "experiment tracking: wrote " << (dir / "tracking.json").string() << " and " << (dir / "tracking.svg").string()
            << "\n";
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("imperfect tracking: data %s, model %s%s%s, seed %llu\n", root.c_str(), model_path.c_str(),
              regressor_path ? ", regressor " : "", regressor_path ? regressor_path->c_str() : "",
              static_cast<unsigned long long>(seed));
  for (const auto& [source, s] : out["sources"].items()) {
    std::printf("\n%s scenes%s, %zu samples: MR6 / minFDE6 per drop rate\n%-10s", source.c_str(),
                source == headline ? " (headline)" : "", s["samples"].get<std::size_t>(), "method");
    for (const auto& c : categories) std::printf(" %13s", c.c_str());
    std::printf(" | %9s %9s\n", "dMR6", "dminFDE6");
    for (const std::string& m : methods) {
      const json& series = s["methods"][m];
      std::printf("%-10s", m.c_str());
      for (std::size_t r = 0; r < rates.size(); ++r)
        std::printf("  %5.3f/%6.3f", series["MR6"][r].get<double>(), series["minFDE6"][r].get<double>());
      const auto rel = [](const json& v) { return v.is_null() ? std::string("n/a") : percent(v.get<double>()); };
      std::printf(" | %9s %9s\n", rel(series["relative_increase_MR6"]).c_str(), rel(series["relative_increase_minFDE6"]).c_str());
    }
  }
  return 0;
}

std::string variant_name(const ModelSettings& m) {
  if (m.use_f2f && m.use_frenet) return "full";
  if (m.use_f2f) return "+F2F";
  if (m.use_frenet) return "+SD";
  return "Base";
}

// Each variant against the reference (the full model if given, else the last one), on the
// headline source's samples that both scored: the mean difference of MR6, minFDE6, MR1 and
// minFDE1 with a 95 % cluster-bootstrap interval (clusters: a target in its scene, since one
// car's overlapping windows are not independent). An interval that holds 0 means the
// samples cannot tell the two apart.
void add_paired_differences(json& out, const std::vector<std::vector<json>>& records, const std::string& headline) {
  std::size_t reference = records.size() - 1;
  for (std::size_t i = 0; i < out["variants"].size(); ++i)
    if (out["variants"][i]["use_f2f"].get<bool>() && out["variants"][i]["use_frenet"].get<bool>()) reference = i;
  const std::string reference_name = out["variants"][reference]["name"];
  out["paired_differences"] = {
      {"reference", reference_name},
      {"doc", "variant minus reference, mean over the samples both scored, with the 2.5 and 97.5 percentiles of 2000 "
              "cluster-bootstrap resamples (clusters: a target in its scene; seed 1)"}};
  const char* metrics[] = {"MR6", "minFDE6", "MR1", "minFDE1"};
  const auto value = [](const json& m, const char* key) {
    return m[key].is_boolean() ? (m[key].get<bool>() ? 1.0 : 0.0) : m[key].get<double>();
  };
  for (std::size_t i = 0; i < records.size(); ++i) {
    if (i == reference) continue;
    std::map<std::pair<std::string, std::string>, std::size_t> cluster_ids;
    std::vector<std::size_t> cluster;
    std::vector<std::vector<double>> a(4), b(4);
    for (std::size_t n = 0; n < records[i].size() && n < records[reference].size(); ++n) {
      const json &x = records[i][n], &y = records[reference][n];
      if (!x.value("scored", false) || !y.value("scored", false) || x.value("source", "") != headline) continue;
      const json &mx = x["methods"]["prime"], &my = y["methods"]["prime"];
      const auto key = std::make_pair(x.value("scene", ""), x.value("target", ""));
      cluster.push_back(cluster_ids.emplace(key, cluster_ids.size()).first->second);
      for (std::size_t k = 0; k < 4; ++k) {
        a[k].push_back(value(mx, metrics[k]));
        b[k].push_back(value(my, metrics[k]));
      }
    }
    if (cluster.empty()) continue;
    json d{{"reference", reference_name}, {"samples", cluster.size()}, {"clusters", cluster_ids.size()}};
    for (std::size_t k = 0; k < 4; ++k) {
      const PairedDifference p = paired_bootstrap(a[k], b[k], cluster);
      d[metrics[k]] = {{"mean", p.mean}, {"low", p.low}, {"high", p.high}};
    }
    out["variants"][i]["vs_reference"] = std::move(d);
  }
}

int ablation(const ParsedArgs& args) {
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  const std::vector<std::string> paths = split_list(args.require("models"));
  if (paths.empty()) throw UsageError("--models expects a comma-separated list of model files");
  std::vector<Evaluator> models;
  for (const auto& p : paths) models.push_back(load_model_for(p, params));
  const io::DatasetIndex index = index_or_fail(root);
  SampleFilter filter = filter_from_args(args);
  apply_held_out(args, filter, models.front().notes_json(), paths.front());
  const fs::path dir = output_dir(args);
  const RunSettings settings = RunSettings::from(params);
  const std::vector<std::string> methods{"prime"};
  std::vector<MethodSet> variants;
  for (const auto& m : models) variants.emplace_back(methods, MethodModels{&m});
  std::vector<std::vector<json>> records(models.size());
  for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t position) {
        for (std::size_t i = 0; i < models.size(); ++i)
          records[i].push_back(evaluate_sample(scene, sample, position, variants[i], settings));
      },
      "experiment ablation");
  json out{{"data", root}, {"scenes", filter.scenes}, {"variants", json::array()}};
  for (std::size_t i = 0; i < models.size(); ++i) {
    const ModelSettings& m = models[i].settings();
    const json report = summarize_records(records[i], methods);
    json v{{"name", variant_name(m)},
           {"model", paths[i]},
           {"use_f2f", m.use_f2f},
           {"use_frenet", m.use_frenet},
           {"parameters", models[i].parameter_count()},
           {"samples", report["samples"]},
           {"by_source", json::object()}};
    for (const auto& [source, g] : report["by_source"].items()) v["by_source"][source] = g["methods"]["prime"];
    out["variants"].push_back(std::move(v));
  }
  // Two models of one architecture (other data, other epochs): tell them apart by file.
  std::map<std::string, std::size_t> per_name;
  for (const auto& v : out["variants"]) ++per_name[v["name"].get<std::string>()];
  for (auto& v : out["variants"])
    if (per_name[v["name"].get<std::string>()] > 1)
      v["name"] = v["name"].get<std::string>() + " (" + fs::path(v["model"].get<std::string>()).stem().string() + ")";
  const std::string headline = out["variants"][0]["by_source"].contains("real") ? "real" : "synthetic";
  out["headline_source"] = headline;
  add_paired_differences(out, records, headline);

  render::ChartSpec chart;
  chart.title = "Ablations (" + headline + " scenes, " + out["variants"][0]["samples"].dump() + " samples)";
  chart.x_label = "variant";
  chart.y_label = "metres";
  const char* metrics[] = {"p_minADE6", "p_minFDE6", "minFDE6"};
  for (std::size_t k = 0; k < 3; ++k) chart.series.push_back({metrics[k], render::series_colour(k), {}});
  for (const auto& v : out["variants"]) {
    chart.categories.push_back(v["name"].get<std::string>());
    for (std::size_t k = 0; k < 3; ++k)
      chart.series[k].values.push_back(v["by_source"].contains(headline) ? v["by_source"][headline][metrics[k]].get<double>() : 0.0);
  }
  write_text(dir / "ablation.svg", render::render_svg(render::bar_chart(chart)));
  write_text(dir / "ablation.json", out.dump(2) + "\n");
  std::cerr << "experiment ablation: wrote " << (dir / "ablation.json").string() << " and " << (dir / "ablation.svg").string()
            << "\n";
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("ablations: data %s, %s scenes\n%-12s %-4s %-4s %10s %10s %10s %7s %9s  %s\n", root.c_str(), headline.c_str(),
              "name", "F2F", "SD", "params", "p-minADE6", "p-minFDE6", "MR6", "minFDE6", "model");
  for (const auto& v : out["variants"]) {
    if (!v["by_source"].contains(headline)) continue;
    const json& r = v["by_source"][headline];
    std::printf("%-12s %-4s %-4s %9.2fM %10.3f %10.3f %7.3f %9.3f  %s\n", v["name"].get<std::string>().c_str(),
                v["use_f2f"].get<bool>() ? "yes" : "no", v["use_frenet"].get<bool>() ? "yes" : "no",
                v["parameters"].get<double>() / 1e6, r["p_minADE6"].get<double>(), r["p_minFDE6"].get<double>(),
                r["MR6"].get<double>(), r["minFDE6"].get<double>(), v["model"].get<std::string>().c_str());
  }
  for (const auto& v : out["variants"]) {
    if (!v.contains("vs_reference")) continue;
    const json& d = v["vs_reference"];
    std::printf("%s - %s (%zu samples, %zu targets):", v["name"].get<std::string>().c_str(),
                d["reference"].get<std::string>().c_str(), d["samples"].get<std::size_t>(), d["clusters"].get<std::size_t>());
    for (const char* m : {"MR6", "minFDE6", "MR1", "minFDE1"})
      std::printf("  %s %+.3f [%+.3f, %+.3f]", m, d[m]["mean"].get<double>(), d[m]["low"].get<double>(), d[m]["high"].get<double>());
    std::printf("\n");
  }
  return 0;
}

int curves(const ParsedArgs& args) {
  const std::vector<std::string> logs = split_list(args.require("logs"));
  if (logs.empty()) throw UsageError("--logs expects a comma-separated list of training log files");
  std::vector<std::string> names;
  if (const auto given = args.get("names")) names = split_list(*given);
  if (!names.empty() && names.size() != logs.size())
    throw UsageError("--names gives " + std::to_string(names.size()) + " names for " + std::to_string(logs.size()) + " logs");
  std::vector<TrainingCurve> runs;
  for (std::size_t i = 0; i < logs.size(); ++i)
    runs.push_back(read_training_curve(logs[i], names.empty() ? fs::path(logs[i]).stem().string() : names[i]));
  const fs::path dir = output_dir(args);
  json out = training_curves_json(runs);
  out["logs"] = logs;
  write_text(dir / "curves.svg", training_curves_svg(runs));
  write_text(dir / "curves.json", out.dump(2) + "\n");
  std::cerr << "experiment curves: wrote " << (dir / "curves.json").string() << " and " << (dir / "curves.svg").string() << "\n";
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  int width = 16;
  for (const auto& r : runs) width = std::max(width, static_cast<int>(r.name.size()));
  std::printf("%-*s %6s %11s %22s %9s\n", width, "run", "epochs", "model epoch", "best val minFDE6 (ep)", "its MR6");
  for (const auto& r : runs) {
    std::size_t best = r.epochs.size();
    for (std::size_t i = 0; i < r.epochs.size(); ++i)
      if (!std::isnan(r.val_minFDE6[i]) && (best == r.epochs.size() || r.val_minFDE6[i] < r.val_minFDE6[best])) best = i;
    if (best == r.epochs.size())
      std::printf("%-*s %6d %11d %22s %9s\n", width, r.name.c_str(), r.epochs.back(), r.model_epoch, "not validated", "-");
    else
      std::printf("%-*s %6d %11d %16.3f (%3d) %9.3f\n", width, r.name.c_str(), r.epochs.back(), r.model_epoch, r.val_minFDE6[best],
                  r.epochs[best], r.val_MR6[best]);
  }
  return 0;
}

// One sample's six picks as the fit sees them, and where it came from.
struct CalibrationSample {
  std::string source;
  ModeCase modes;
  std::vector<double> end_error;  // per pick, metres from the truth's end point
};

// MR1 and minFDE1 (the most probable pick, the first on ties) of the samples under (a, b).
json top_pick_metrics(const std::vector<const CalibrationSample*>& samples, double a, double b, double miss_m) {
  double misses = 0.0, fde = 0.0;
  for (const auto* s : samples) {
    const std::vector<double> p = mode_probabilities(s->modes.mass, s->modes.spread, a, b);
    const std::size_t top = static_cast<std::size_t>(std::max_element(p.begin(), p.end()) - p.begin());
    fde += s->end_error[top];
    misses += s->end_error[top] > miss_m ? 1.0 : 0.0;
  }
  const double n = std::max<double>(1.0, static_cast<double>(samples.size()));
  return {{"MR1", misses / n}, {"minFDE1", fde / n}};
}

// Fits predict.mass_power and predict.spread_power (mode_calibration.h) by maximum
// likelihood of "this pick ends nearest the truth" over the samples of --data (meant for
// the training split: the fitted powers are then judged on validation by `prime eval`).
int calibrate(const ParsedArgs& args) {
  start_torch_program(args);
  const ParamSet params = params_from_args(args);
  const std::string root = args.require("data");
  const auto [model_path, model, index, filter] = model_and_samples(args, params, root);
  const fs::path dir = output_dir(args);
  const RunSettings settings = RunSettings::from(params);
  const double miss_m = settings.metrics.miss_threshold_m;
  std::vector<CalibrationSample> samples;
  std::size_t without_truth = 0, without_candidates = 0;
  for_each_sample(
      index, filter, settings.samples,
      [&](const Scene& scene, const PredictionSample& sample, std::size_t) {
        const auto truth = ground_truth(scene, sample);
        if (!truth || truth->empty()) {
          ++without_truth;
          return;
        }
        const CandidateSet set = generate_candidates(scene, sample, settings.generator);
        if (set.feasible.empty()) {
          ++without_candidates;
          return;
        }
        const Prediction p = model.predict(scene, sample, set, settings.predict);
        const Forecast f = to_benchmark_grid(p, sample.future_steps, scene.dt);
        CalibrationSample c;
        c.source = dataset_source(scene);
        for (std::size_t k = 0; k < p.trajectories.size(); ++k) {
          c.modes.mass.push_back(p.trajectories[k].mass);
          c.modes.spread.push_back(p.trajectories[k].spread_m);
          c.end_error.push_back((f.trajectories.at(k).back() - truth->back()).norm());
        }
        c.modes.nearest = static_cast<std::size_t>(std::min_element(c.end_error.begin(), c.end_error.end()) -
                                                   c.end_error.begin());
        samples.push_back(std::move(c));
      },
      "experiment calibrate");
  std::vector<ModeCase> cases;
  for (const auto& s : samples) cases.push_back(s.modes);
  const double a0 = settings.predict.mass_power, b0 = settings.predict.spread_power;
  ModeCalibration fit;
  try {
    fit = fit_mode_calibration(cases, a0, b0);
  } catch (const std::invalid_argument&) {
    throw std::runtime_error("experiment calibrate: no sample of " + root +
                             " with a ground truth and two or more predicted modes to fit on");
  }
  std::map<std::string, std::vector<const CalibrationSample*>> by_source;
  for (const auto& s : samples) {
    by_source[s.source].push_back(&s);
    by_source["all"].push_back(&s);
  }
  char flags[160];
  std::snprintf(flags, sizeof flags, "--param predict.mass_power=%.2f --param predict.spread_power=%.2f", fit.mass_power,
                fit.spread_power);
  json out{{"data", root},
           {"model", model_path},
           {"scenes", filter.scenes},
           {"samples", samples.size()},
           {"samples_without_truth", without_truth},
           {"samples_without_feasible_candidates", without_candidates},
           {"objective", "mean -log p(the pick whose end point is nearest the truth), p_k ~ mass^a spread^-b"},
           {"start", {{"mass_power", a0}, {"spread_power", b0}, {"log_loss", fit.loss_before}}},
           {"fit",
            {{"mass_power", fit.mass_power},
             {"spread_power", fit.spread_power},
             {"log_loss", fit.loss_after},
             {"cases", fit.cases},
             {"iterations", fit.iterations},
             {"converged", fit.converged}}},
           {"flags", flags},
           {"by_source", json::object()}};
  for (const auto& [source, list] : by_source)
    out["by_source"][source] = {{"samples", list.size()},
                                {"start", top_pick_metrics(list, a0, b0, miss_m)},
                                {"fit", top_pick_metrics(list, fit.mass_power, fit.spread_power, miss_m)}};
  write_text(dir / "calibration.json", out.dump(2) + "\n");
  std::cerr << "experiment calibrate: wrote " << (dir / "calibration.json").string() << "\n";
  if (args.has("json")) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("mode probabilities p ~ mass^a spread^-b, fitted on %zu samples of %s (model %s)\n", samples.size(),
              root.c_str(), model_path.c_str());
  std::printf("  start a %.3f b %.3f: log loss %.4f\n  fit   a %.3f b %.3f: log loss %.4f (%zu iterations%s)\n", a0, b0,
              fit.loss_before, fit.mass_power, fit.spread_power, fit.loss_after, fit.iterations,
              fit.converged ? "" : ", not converged");
  std::printf("%-22s %7s %18s %18s\n", "source", "samples", "MR1 start -> fit", "minFDE1 start -> fit");
  for (const auto& [source, r] : out["by_source"].items())
    std::printf("%-22s %7zu %8.3f -> %.3f %8.2f -> %.2f\n", source.c_str(), r["samples"].get<std::size_t>(),
                r["start"]["MR1"].get<double>(), r["fit"]["MR1"].get<double>(), r["start"]["minFDE1"].get<double>(),
                r["fit"]["minFDE1"].get<double>());
  std::printf("use: %s\n", flags);
  return 0;
}

std::vector<OptionSpec> common_options(std::vector<OptionSpec> own) {
  for (OptionSpec o : std::vector<OptionSpec>{
           text("data", "DIR", "dataset folder").needed(),
           text("out", "DIR", "folder for the JSON report and the SVG plot").needed(),
           flag("held-out", "only the scenes the (first) model's training held out for validation"),
           threads_option("torch threads (default 1)"),
           flag("json", "print the JSON report instead of the table")})
    own.push_back(std::move(o));
  return with_params(with_selection(std::move(own)));
}

}  // namespace

std::vector<CommandSpec> experiment_commands() {
  return {{"experiment tracking",
           "imperfect tracking: MR6 and minFDE6 of every method at history drop rates 0..0.6, relative increase, plot",
           common_options({text("model", "PATH", "PRIME model file (default samples/model/prime.pt)"),
                           text("regressor", "PATH", "regressor model file (default samples/model/regressor.pt)"),
                           text("baselines", "LIST", "comma-separated: cv, ranker, regressor, nn (default cv,ranker,regressor)"),
                           numbers("drop-rates", "LIST", "rates to test (default 0,0.1,0.2,0.3,0.4,0.5,0.6)", 0, 1),
                           count("seed", "N", "seed of the drops (default 1)")}),
           tracking},
          {"experiment ablation",
           "ablations (Base, +F2F, +SD, full): p-minADE6, p-minFDE6, MR6 and parameter counts of given models, plot",
           common_options({text("models", "PATH[,PATH...]", "model files, e.g. trained with model.use_f2f / model.use_frenet off").needed()}),
           ablation},
          {"experiment curves",
           "training curves of one or more `prime train` logs (loss, validation minFDE6 and MR6 per epoch) overlaid: JSON and SVG",
           {text("logs", "PATH[,PATH...]", "training log files (prime train --log)").needed(),
            text("names", "A[,B...]", "one name per log (default: each log's file name)"),
            text("out", "DIR", "folder for curves.json and curves.svg").needed(),
            flag("json", "print the JSON instead of the table")},
           curves},
          {"experiment calibrate",
           "fit the mode probabilities (predict.mass_power, predict.spread_power: p ~ mass^a spread^-b) by maximum "
           "likelihood of the pick nearest the truth, on e.g. --split train; prints the fit, MR1 and minFDE1 per source "
           "before and after, and the --param flags",
           common_options({text("model", "PATH", "PRIME model file (default samples/model/prime.pt, or the setting's)")}),
           calibrate}};
}

}  // namespace prime::cli
