#include "pipeline/scoring.h"

#include "estimation/state_estimate.h"
#include "generator/coverage.h"
#include "pipeline/dataset_source.h"
#include "pipeline/training_domain.h"

#include <array>
#include <optional>

namespace prime::pipeline {

using nlohmann::json;

ForecastScore score_forecast(const Forecast& forecast, const Polyline& truth, const MetricSettings& settings) {
  ForecastScore s;
  s.k1 = forecast_metrics(forecast, truth, 1, settings);
  s.k6 = forecast_metrics(forecast, truth, 6, settings);
  s.trajectories = forecast.trajectories.size();
  for (const auto& t : forecast.trajectories) s.infeasible += is_infeasible(t, settings);
  return s;
}

namespace {

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json outcome_json(const ForecastScore& s) {
  return {{"minADE1", s.k1.min_ade},
          {"minFDE1", s.k1.min_fde},
          {"MR1", s.k1.miss},
          {"minADE6", s.k6.min_ade},
          {"minFDE6", s.k6.min_fde},
          {"MR6", s.k6.miss},
          {"best", s.k6.best},
          {"p_minADE6", optional_number(s.k6.p_min_ade)},
          {"p_minFDE6", optional_number(s.k6.p_min_fde)},
          {"brier_minFDE6", optional_number(s.k6.brier_min_fde)},
          {"p_best", optional_number(s.k6.best_probability)},
          {"trajectories", s.trajectories},
          {"infeasible", s.infeasible}};
}

}  // namespace

json evaluate_sample(const Scene& scene, const PredictionSample& sample, std::size_t index, const MethodSet& methods,
                     const RunSettings& settings, std::map<std::string, Forecast>* forecasts) {
  const bool synthetic = scene.metadata.count("generator") > 0;
  json record{{"index", index}, {"scene", scene.id}, {"target", sample.target_id}, {"t0", sample.t0},
              {"source", synthetic ? "synthetic" : "real"}, {"dataset", dataset_source(scene)}};
  const auto truth = ground_truth(scene, sample);
  const CandidateSet set = generate_candidates(scene, sample, settings.generator);
  const Track& target = *scene.find_track(sample.target_id);
  const TargetState state = set.failure.empty() || !set.feasible.empty()
                                ? set.state
                                : estimate_state(target, sample.first_step(), sample.t0, scene.dt, settings.generator.kalman);
  const ForecastInput input{scene, sample, set, state, settings};
  std::map<std::string, MethodForecast> predicted;
  for (const std::string& m : methods.names()) {
    try {
      predicted[m] = methods.at(m).predict(input);
    } catch (const std::exception& e) {
      record["scored"] = false;
      record["failed"] = m + ": " + e.what();
      return record;
    }
  }
  if (forecasts)
    for (const auto& [m, f] : predicted) (*forecasts)[m] = f.forecast;
  if (!truth) {
    record["scored"] = false;  // nothing to score against: a test scenario, or a gap in the future
    record["metrics"] = "no ground truth";
    return record;
  }
  const auto best = oracle(set, scene, sample);
  json outcomes = json::object(), fallbacks = json::array();
  bool imported_missing = false;
  for (const std::string& m : methods.names()) {
    const MethodForecast& f = predicted.at(m);
    try {
      outcomes[m] = outcome_json(score_forecast(f.forecast, *truth, settings.metrics));
    } catch (const MetricsError& e) {
      const std::string why = m + " on " + sample_key(scene.id, sample.target_id, sample.t0) + ": " + e.what();
      if (methods.imports(m)) throw std::runtime_error(why);  // the imported file is wrong: stop
      record["scored"] = false;
      record["failed"] = m + ": " + e.what();
      return record;
    }
    if (f.fell_back_to_cv) fallbacks.push_back(m);
    imported_missing = imported_missing || f.missing;
  }
  record["scored"] = true;
  record["initial_speed_mps"] = state.speed;
  record["feasible"] = set.feasible.size();
  record["oracle_fde"] = best ? json(best->fde) : json(nullptr);
  record["oracle_miss"] = !best || best->miss;
  record["prime_fallback"] = predicted.count("prime") && predicted.at("prime").fell_back_to_cv;
  record["fallbacks"] = std::move(fallbacks);
  record["imported_missing"] = imported_missing;
  record["methods"] = std::move(outcomes);
  return record;
}

namespace {

struct MethodTotals {
  MetricTotals k1, k6;
  std::size_t trajectories = 0, infeasible = 0;
};

struct GroupTotals {
  std::size_t samples = 0, oracle_misses = 0;
  std::map<std::string, MethodTotals> methods;
};

std::optional<double> optional_field(const json& j, const char* name) {
  const json& v = j.at(name);
  if (v.is_null()) return std::nullopt;
  return v.get<double>();
}

void add_record(GroupTotals& g, const json& r, const std::vector<std::string>& methods) {
  ++g.samples;
  g.oracle_misses += r.at("oracle_miss").get<bool>();
  for (const std::string& m : methods) {
    const json& o = r.at("methods").at(m);
    SampleMetrics m1, m6;
    m1.min_ade = o.at("minADE1").get<double>();
    m1.min_fde = o.at("minFDE1").get<double>();
    m1.miss = o.at("MR1").get<bool>();
    m6.min_ade = o.at("minADE6").get<double>();
    m6.min_fde = o.at("minFDE6").get<double>();
    m6.miss = o.at("MR6").get<bool>();
    m6.best = o.at("best").get<std::size_t>();
    m6.p_min_ade = optional_field(o, "p_minADE6");
    m6.p_min_fde = optional_field(o, "p_minFDE6");
    m6.brier_min_fde = optional_field(o, "brier_minFDE6");
    MethodTotals& t = g.methods[m];
    t.k1.add(m1);
    t.k6.add(m6);
    t.trajectories += o.at("trajectories").get<std::size_t>();
    t.infeasible += o.at("infeasible").get<std::size_t>();
  }
}

json group_json(const GroupTotals& g, const std::vector<std::string>& methods) {
  json out{{"samples", g.samples},
           {"oracle_MR", g.samples ? static_cast<double>(g.oracle_misses) / static_cast<double>(g.samples) : 0.0},
           {"methods", json::object()}};
  for (const std::string& m : methods) {
    const auto it = g.methods.find(m);
    const MethodTotals t = it == g.methods.end() ? MethodTotals{} : it->second;
    const MetricTotals a = t.k1.mean(), b = t.k6.mean();
    out["methods"][m] = {
        {"minADE1", a.min_ade},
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
  return out;
}

}  // namespace

json summarize_records(const std::vector<json>& records, const std::vector<std::string>& methods) {
  GroupTotals all;
  std::map<std::string, GroupTotals> by_source, by_dataset, by_family;
  std::array<GroupTotals, kSpeedBands> by_speed;
  std::size_t fallbacks = 0, imported_missing = 0, without_truth = 0;
  json fallbacks_by_method = json::object(), failed = json::array();
  for (const json& r : records) {
    try {
      if (!r.at("scored").get<bool>()) {
        if (r.contains("failed"))
          failed.push_back({{"scene", r.at("scene")}, {"target", r.at("target")}, {"t0", r.at("t0")}, {"reason", r.at("failed")}});
        else
          ++without_truth;
        continue;
      }
      const std::string source = r.at("source").get<std::string>();
      add_record(all, r, methods);
      add_record(by_source[source], r, methods);
      const std::string dataset = r.value("dataset", source);  // records written before "dataset": their source
      add_record(by_dataset[dataset], r, methods);
      add_record(by_family[dataset_family(dataset)], r, methods);
      if (r.contains("initial_speed_mps"))  // records written before it: in no band
        add_record(by_speed[speed_band(r.at("initial_speed_mps").get<double>())], r, methods);
      fallbacks += r.at("prime_fallback").get<bool>();
      imported_missing += r.at("imported_missing").get<bool>();
      for (const auto& m : r.value("fallbacks", json::array())) {
        json& count = fallbacks_by_method[m.get<std::string>()][source];
        count = count.is_null() ? 1 : count.get<std::size_t>() + 1;
      }
    } catch (const json::exception& e) {
      throw std::runtime_error("record " + r.value("index", json(nullptr)).dump() + " (" + r.value("scene", "?") + "/" +
                               r.value("target", "?") + "): " + e.what());
    }
  }
  json out = group_json(all, methods);
  out["prime_fallbacks_to_cv"] = fallbacks;
  out["fallbacks_to_cv"] = std::move(fallbacks_by_method);
  out["imported_missing"] = imported_missing;
  out["samples_without_full_truth"] = without_truth;
  out["samples_failed"] = std::move(failed);
  out["by_source"] = json::object();
  for (const auto& [source, g] : by_source) out["by_source"][source] = group_json(g, methods);
  out["by_dataset"] = json::object();
  for (const auto& [dataset, g] : by_dataset) out["by_dataset"][dataset] = group_json(g, methods);
  out["by_family"] = json::object();
  for (const auto& [family, g] : by_family) out["by_family"][family] = group_json(g, methods);
  out["by_speed"] = json::object();  // the bands that hold samples (an empty one has no rates)
  for (std::size_t b = 0; b < kSpeedBands; ++b)
    if (by_speed[b].samples) out["by_speed"][speed_band_label(b)] = group_json(by_speed[b], methods);
  return out;
}

}  // namespace prime::pipeline
