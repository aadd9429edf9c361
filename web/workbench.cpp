#include "web/workbench.h"

#include "baselines/regressor.h"
#include "evaluator/evaluator.h"
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "estimation/state_estimate.h"
#include "generator/coverage.h"
#include "io/candidate_json.h"
#include "io/dataset.h"
#include "metrics/forecast_metrics.h"
#include "pipeline/param_catalog.h"
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "pipeline/failure_scan.h"
#include "pipeline/forecaster.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "scene/samples.h"
#include "scene/resample.h"
#include "web/failure_jobs.h"
#include "web/json_views.h"
#include "web/request_parsing.h"
#include "web/lru_cache.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

namespace prime::web {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// The pipeline's sample for (scene, target?, t0?), its errors as the API's.
PredictionSample sample_of_request(const Scene& scene, const SampleSettings& settings, const std::optional<std::string>& target,
                               const std::optional<std::size_t>& t0) {
  try {
    return pipeline::resolve_sample(scene, settings, target, t0);
  } catch (const pipeline::InputError& e) {
    throw ApiError(e.kind() == pipeline::InputError::Kind::NotFound ? 404 : 400, e.what(), e.field());
  }
}

// ApiError(422) when the reply would carry more states than the server's budget allows.
void check_budget(const CandidateSet& set, const PredictRequest& request, const ReplyBudget& budget) {
  std::size_t candidates = 0, states = 0;
  const auto count = [&](const std::vector<Candidate>& list) {
    candidates += list.size();
    for (const auto& c : list) states += c.states.size();
  };
  if (request.states != StateDetailRequest::None) count(set.feasible);
  if (request.states == StateDetailRequest::All) count(set.rejected);
  const std::string ways =
      ": lower sampling.speed_count, sampling.offset_count or path_search.max_paths, raise sampling.dt, or ask for "
      "states \"feasible\" or \"none\"";
  if (candidates > budget.max_candidates)
    throw ApiError(422, "this request gives " + std::to_string(candidates) + " candidates with per-step states, above the server's serve.max_candidates of " +
                            std::to_string(budget.max_candidates) + ways, "params");
  if (states > budget.max_states)
    throw ApiError(422, "this request gives " + std::to_string(states) + " per-step states (" + std::to_string(candidates) +
                            " candidates), above the server's serve.max_states of " + std::to_string(budget.max_states) + ways,
                   "params");
}

}  // namespace

struct Workbench::Impl {
  WorkbenchOptions options;
  io::DatasetIndex index;
  std::map<std::string, std::size_t> by_id;
  ParamSet defaults = default_params();
  std::string params_document;
  LruCache<Scene> scenes;       // as recorded: the scene view draws these
  LruCache<Scene> grid_scenes;  // resampled to the benchmark's 10 Hz grid: samples are cut from these
  LruCache<std::string> scene_documents;
  LruCache<std::string> predictions;
  LruCache<Payload> figures;
  std::mutex summary_mutex;
  std::map<std::string, json> summaries;  // one small entry per listed scene
  std::vector<std::unique_ptr<render::PngRenderer>> renderers;  // slot i touched only by worker i
  std::optional<pipeline::MethodSet> prime;  // PRIME as the pipeline runs it, when a model is loaded
  std::unique_ptr<FailureJobs> failure_jobs;

  explicit Impl(WorkbenchOptions o)
      : options(std::move(o)),
        scenes(options.caches.scene_entries, megabytes_to_bytes(options.caches.scenes_mb), &approximate_bytes),
        grid_scenes(options.caches.scene_entries, megabytes_to_bytes(options.caches.grid_scenes_mb), &approximate_bytes),
        scene_documents(options.caches.scene_entries, megabytes_to_bytes(options.caches.scene_documents_mb),
                        &approximate_bytes),
        predictions(options.caches.result_entries, megabytes_to_bytes(options.caches.predictions_mb), &approximate_bytes),
        figures(options.caches.result_entries, megabytes_to_bytes(options.caches.figures_mb), &approximate_bytes) {
    renderers.resize(std::max<std::size_t>(1, options.render_workers));
  }

  // Each cache's declared bounds and what it holds now (/api/health, bench/load/run.sh).
  json caches_json() const {
    const auto one = [](const auto& cache) {
      return json{{"entries", cache.size()}, {"max_entries", cache.max_entries()},
                  {"mb", static_cast<double>(cache.bytes()) / 1e6}, {"max_mb", static_cast<double>(cache.max_bytes()) / 1e6}};
    };
    return {{"scenes", one(scenes)}, {"grid_scenes", one(grid_scenes)}, {"scene_documents", one(scene_documents)},
            {"predictions", one(predictions)}, {"figures", one(figures)}, {"max_mb", options.caches.total_mb()}};
  }

  const io::SceneEntry& entry(const std::string& id, const std::string& field) const {
    const auto it = by_id.find(id);
    if (it == by_id.end()) throw ApiError(404, "no scene '" + id + "' in " + index.root, field);
    return index.scenes[it->second];
  }

  std::shared_ptr<const Scene> scene(const std::string& id) {
    if (auto hit = scenes.find(id)) return hit;
    const io::SceneEntry& e = entry(id, "scene");
    std::shared_ptr<const Scene> loaded;
    try {
      loaded = std::make_shared<const Scene>(io::load_scene(e));
    } catch (const std::exception& ex) {
      throw ApiError(422, std::string("scene failed to load: ") + ex.what(), "scene");
    }
    scenes.insert(id, loaded);
    return loaded;
  }

  // The scene samples come from: pipeline::load_sample_scene's resampling of the raw one.
  std::shared_ptr<const Scene> grid_scene(const std::string& id) {
    if (auto hit = grid_scenes.find(id)) return hit;
    const auto raw = scene(id);
    std::shared_ptr<const Scene> grid;
    try {
      grid = std::make_shared<const Scene>(resample_scene(*raw));
    } catch (const std::exception& ex) {
      throw ApiError(422, std::string("scene failed to resample to the 10 Hz grid: ") + ex.what(), "scene");
    }
    grid_scenes.insert(id, grid);
    return grid;
  }

  std::optional<Prediction> run_model(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                                      const PredictSettings& settings, double& ms) {
    if (!options.model || set.feasible.empty()) return std::nullopt;
    // No lock: a const Evaluator scores on any number of threads at once (evaluator.h), so
    // the workers score side by side, each its own sample, with the numbers of a serial run.
    const auto start = Clock::now();
    Prediction p = options.model->predict(scene, sample, set, settings);
    ms = ms_since(start);
    return p;
  }

  ParamSet budget_params() const {
    ParamSet values(ReplyBudget::param_specs());
    values.set("serve.max_candidates", static_cast<double>(options.budget.max_candidates));
    values.set("serve.max_states", static_cast<double>(options.budget.max_states));
    return values;
  }

  json model_json() const {
    json out{{"loaded", options.model != nullptr}, {"path", options.model_path}};
    if (options.model) out["parameters"] = options.model->parameter_count();
    else out["message"] = options.model_message.empty() ? "no model loaded: candidates only, no scores" : options.model_message;
    return out;
  }

};

Workbench::Workbench(WorkbenchOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  if (impl_->options.defaults) impl_->defaults = *impl_->options.defaults;
  impl_->index = io::index_dataset(impl_->options.data_root);
  if (impl_->index.scenes.empty()) throw std::runtime_error("no scenes found under " + impl_->options.data_root);
  for (std::size_t i = 0; i < impl_->index.scenes.size(); ++i) impl_->by_id[impl_->index.scenes[i].id] = i;
  if (impl_->options.model)
    impl_->prime.emplace(std::vector<std::string>{"prime"},
                         pipeline::MethodModels{impl_->options.model.get(), nullptr});
  impl_->failure_jobs = std::make_unique<FailureJobs>(impl_->index, impl_->prime ? &impl_->prime->at("prime") : nullptr,
                                                      impl_->options.max_jobs, impl_->options.limits);
  json list = json::array(), groups = json::array();
  for (const auto& spec : all_param_specs()) {
    const std::string group = spec.name.substr(0, spec.name.find('.'));
    list.push_back({{"name", spec.name}, {"group", group}, {"default", impl_->defaults.get(spec.name)}, {"min", spec.min},
                    {"max", spec.max}, {"step", spec.step}, {"unit", spec.unit}, {"doc", spec.doc}, {"integer", spec.integer}});
    if (std::none_of(groups.begin(), groups.end(), [&](const json& g) { return g["name"] == group; })) {
      // Training, the network's architecture and the offline baselines (regressor, nn, run
      // by `prime eval` only) do not change a served prediction: no sliders for them.
      const bool sliders = group != "model" && group != "train" && group != "regressor" && group != "nn";
      groups.push_back({{"name", group}, {"sliders", sliders}, {"open", group == "constraints" || group == "sampling"}});
    }
  }
  // The server's own limits (not request fields, so no sliders): the value this server runs with.
  json limits = json::array();
  const ParamSet budget_values = impl_->budget_params();
  for (const auto& spec : ReplyBudget::param_specs())
    limits.push_back({{"name", spec.name}, {"default", spec.default_value}, {"value", budget_values.get(spec.name)},
                      {"min", spec.min}, {"max", spec.max}, {"step", spec.step}, {"unit", spec.unit}, {"doc", spec.doc}});
  impl_->params_document = json{{"params", list}, {"groups", groups}, {"server_limits", limits}}.dump();
}

Workbench::~Workbench() { stop(); }

void Workbench::stop() { impl_->failure_jobs->stop(); }

bool Workbench::has_model() const { return impl_->options.model != nullptr; }
std::size_t Workbench::scene_count() const { return impl_->index.scenes.size(); }

json Workbench::health() const {
  return {{"status", "ok"}, {"scenes", impl_->index.scenes.size()}, {"data", impl_->index.root},
          {"model", impl_->model_json()}, {"index_errors", impl_->index.errors.size()}, {"methods", methods()["methods"]},
          {"caches", impl_->caches_json()}};
}

namespace {
// The loaded models the registry's methods may need (no imported predictions, no nn library).
pipeline::MethodModels served_models(const WorkbenchOptions& options) {
  pipeline::MethodModels models;
  models.prime = options.model.get();
  models.regressor = options.regressor.get();
  return models;
}
// Why this server cannot run a registry method, or "" when it can (POST /api/forecast).
std::string not_served_reason(const pipeline::ForecasterEntry& m, const WorkbenchOptions& options) {
  if (m.name == "imported") return "imported predictions come from a file: browse them with prime serve --runs";
  try {
    m.make(served_models(options));
  } catch (const std::exception& e) {
    std::string why = e.what();
    if (m.name == "regressor" && !options.regressor_message.empty()) why += " (" + options.regressor_message + ")";
    return why;
  }
  return "";
}
}  // namespace

json Workbench::methods() const {
  // The pipeline's Forecaster registry, as `prime eval --baselines` knows it, and which of its
  // methods POST /api/forecast runs here (the others with the reason).
  json methods = json::array(), served = json::array();
  for (const auto& m : pipeline::forecasters()) {
    const std::string why = not_served_reason(m, impl_->options);
    json item{{"name", m.name}, {"doc", m.doc}, {"baseline", m.baseline}, {"needs", m.needs}, {"served", why.empty()}};
    if (!why.empty()) item["why_not"] = why;
    else served.push_back(m.name);
    methods.push_back(std::move(item));
  }
  return {{"methods", methods}, {"served", served}};
}

Workbench::ForecastRequest Workbench::parse_forecast(const std::string& body_text) const {
  json body = parse_body_object(body_text, {"scene", "target", "t0", "params", "methods"},
                                "{scene, target?, t0?, params?, methods?}");
  std::vector<std::string> methods;
  if (body.contains("methods")) {
    const json& m = body["methods"];
    if (!m.is_array() || m.empty()) throw ApiError(400, "methods must be a non-empty array of method names", "methods");
    for (const json& name : m) {
      if (!name.is_string()) throw ApiError(400, "methods: " + name.dump() + " is not a method name", "methods");
      try {
        pipeline::find_forecaster(name.get<std::string>());
      } catch (const pipeline::InputError& e) {
        throw ApiError(400, std::string("methods: ") + e.what(), "methods");
      }
      if (std::find(methods.begin(), methods.end(), name.get<std::string>()) == methods.end())
        methods.push_back(name.get<std::string>());
    }
    body.erase("methods");
  } else {
    for (const auto& m : pipeline::forecasters())
      if (not_served_reason(m, impl_->options).empty()) methods.push_back(m.name);
  }
  body["states"] = "none";
  ForecastRequest request{parse_predict(body.dump()), std::move(methods), ""};
  request.cache_key = "forecast|" + request.sample.cache_key + "|";
  for (const auto& m : request.methods) request.cache_key += m + ",";
  return request;
}

std::shared_ptr<const std::string> Workbench::forecast(const ForecastRequest& request,
                                                      const pipeline::Cancellation* cancellation) {
  if (auto hit = impl_->predictions.find(request.cache_key)) return hit;
  pipeline::check_cancelled(cancellation, "loading the scene");
  const auto scene = impl_->grid_scene(request.sample.scene);
  const PredictionSample sample =
      sample_of_request(*scene, SampleSettings::from(request.sample.params), request.sample.target, request.sample.t0);
  const pipeline::RunSettings settings = pipeline::RunSettings::from(request.sample.params);
  pipeline::check_cancelled(cancellation, "generating candidates");
  // The input every method sees, made as `prime eval` makes it (pipeline::evaluate_sample).
  const CandidateSet set = generate_candidates(*scene, sample, settings.generator);
  const Track& target = *scene->find_track(sample.target_id);
  const TargetState state = set.failure.empty() || !set.feasible.empty()
                                ? set.state
                                : estimate_state(target, sample.first_step(), sample.t0, scene->dt, settings.generator.kalman);
  const pipeline::ForecastInput input{*scene, sample, set, state, settings};
  const auto truth = ground_truth(*scene, sample);
  json methods = json::array();
  for (const std::string& name : request.methods) {
    pipeline::check_cancelled(cancellation, "running the methods");
    const pipeline::ForecasterEntry& entry = pipeline::find_forecaster(name);
    json item{{"name", name}};
    if (const std::string why = not_served_reason(entry, impl_->options); !why.empty()) {
      item["error"] = why;
      methods.push_back(std::move(item));
      continue;
    }
    const auto start = Clock::now();
    try {
      const pipeline::MethodForecast f = entry.make(served_models(impl_->options))->predict(input);
      item["ms"] = r3(ms_since(start));
      item["fell_back_to_cv"] = f.fell_back_to_cv;
      json trajectories = json::array();
      for (std::size_t k = 0; k < f.forecast.trajectories.size(); ++k) {
        json x = json::array(), y = json::array();
        for (const Vec2& p : f.forecast.trajectories[k]) {
          x.push_back(r3(p.x()));
          y.push_back(r3(p.y()));
        }
        trajectories.push_back({{"rank", k + 1}, {"probability", f.forecast.probabilities.at(k)}, {"x", x}, {"y", y}});
      }
      item["trajectories"] = std::move(trajectories);
      if (!truth) {
        item["metrics"] = {{"error", "no ground truth"}};
      } else {
        try {
          const pipeline::ForecastScore score = pipeline::score_forecast(f.forecast, *truth, settings.metrics);
          item["metrics"] = {{"k1", metrics_json(score.k1)}, {"k6", metrics_json(score.k6)}, {"infeasible", score.infeasible}};
        } catch (const MetricsError& e) {
          item["metrics"] = {{"error", e.what()}};
        }
      }
    } catch (const pipeline::Cancelled&) {
      throw;
    } catch (const std::exception& e) {
      item["error"] = e.what();  // e.g. a horizon the method's model was not trained for
    }
    methods.push_back(std::move(item));
  }
  const json out{{"scene", scene->id},
                 {"sample", {{"target", sample.target_id}, {"t0", sample.t0}, {"future_steps", sample.future_steps}, {"dt", scene->dt}}},
                 {"miss_threshold_m", settings.metrics.miss_threshold_m},
                 {"methods", methods}};
  auto document = std::make_shared<const std::string>(out.dump());
  impl_->predictions.insert(request.cache_key, document);
  return document;
}

const std::string& Workbench::params_json() const { return impl_->params_document; }

json Workbench::scenes(const QueryParams& query) { return *scenes_page(query, true); }

std::optional<json> Workbench::cached_scenes(const QueryParams& query) { return scenes_page(query, false); }

std::optional<json> Workbench::scenes_page(const QueryParams& query, bool load) {
  const auto [offset, limit, given_filter] = parse_scene_list_query(query);
  const std::string filter = lowercase(given_filter);
  std::vector<const io::SceneEntry*> matching;
  for (const auto& e : impl_->index.scenes)
    if (filter.empty() || lowercase(e.id).find(filter) != std::string::npos ||
        lowercase(to_string(e.format)).find(filter) != std::string::npos)
      matching.push_back(&e);
  json items = json::array();
  const SampleSettings sample_settings = SampleSettings::from(impl_->defaults);
  for (std::size_t i = offset; i < matching.size() && i < offset + limit; ++i) {
    const io::SceneEntry& e = *matching[i];
    {
      std::lock_guard lock(impl_->summary_mutex);
      if (const auto it = impl_->summaries.find(e.id); it != impl_->summaries.end()) {
        items.push_back(it->second);
        continue;
      }
    }
    // First listing of this scene: load it once for its duration and sample count.
    if (!load) return std::nullopt;
    json summary{{"id", e.id}, {"format", to_string(e.format)}, {"source", e.path}};
    try {
      const auto scene = impl_->scene(e.id);
      summary["duration_s"] = scene->duration_s();
      summary["samples"] = select_samples(*impl_->grid_scene(e.id), sample_settings).samples.size();
      summary["tracks"] = scene->tracks.size();
      summary["lanes"] = scene->map->lanes().size();
      if (auto g = scene->metadata.find("generator"); g != scene->metadata.end()) summary["generator"] = g->second;
    } catch (const ApiError& ex) {
      summary["error"] = ex.what();
    }
    std::lock_guard lock(impl_->summary_mutex);
    impl_->summaries[e.id] = summary;
    items.push_back(std::move(summary));
  }
  return json{{"total", matching.size()}, {"offset", offset}, {"limit", limit}, {"filter", filter}, {"scenes", items}};
}

std::shared_ptr<const std::string> Workbench::scene_json(const std::string& id) {
  if (auto hit = impl_->scene_documents.find(id)) return hit;
  const auto scene = impl_->scene(id);
  auto doc = std::make_shared<const std::string>(scene_document(*scene, *impl_->grid_scene(id), impl_->defaults).dump());
  impl_->scene_documents.insert(id, doc);
  return doc;
}

json Workbench::scene_samples(const std::string& id, const QueryParams& query) {
  const ParamSet params = parse_sample_query(query, impl_->defaults);
  return sampling_json(*impl_->grid_scene(id), params);
}

PredictRequest Workbench::parse_predict(const std::string& body_text) const {
  PredictRequest request = parse_predict_request(body_text, impl_->defaults);
  impl_->entry(request.scene, "scene");
  return request;
}

std::shared_ptr<const std::string> Workbench::cached_prediction(const PredictRequest& request) {
  return impl_->predictions.find(request.cache_key);
}

std::shared_ptr<const std::string> Workbench::predict(const PredictRequest& request,
                                                     const pipeline::Cancellation* cancellation) {
  if (auto hit = impl_->predictions.find(request.cache_key)) return hit;
  const auto start = Clock::now();
  pipeline::check_cancelled(cancellation, "loading the scene");
  // Samples live on the benchmark's grid, as `prime eval` cuts them (the raw recording may be 25 Hz).
  const auto scene = impl_->grid_scene(request.scene);
  const PredictionSample sample =
      sample_of_request(*scene, SampleSettings::from(request.params), request.target, request.t0);
  pipeline::check_cancelled(cancellation, "generating candidates");
  const CandidateSet set = generate_candidates(*scene, sample, GeneratorSettings::from(request.params));
  check_budget(set, request, impl_->options.budget);
  pipeline::check_cancelled(cancellation, "scoring the candidates");
  const MetricSettings metric_settings = MetricSettings::from(request.params);
  const auto oracle_result = oracle(set, *scene, sample, metric_settings.miss_threshold_m);
  const io::StateDetail detail = request.states == StateDetailRequest::All        ? io::StateDetail::All
                                 : request.states == StateDetailRequest::Feasible ? io::StateDetail::Feasible
                                                                                  : io::StateDetail::None;
  json out = io::candidate_set_json(set, io::StateDetail::None, oracle_result);
  // The candidate lists are written below, straight to text (see candidates_text).
  out.erase("feasible_candidates");
  out.erase("rejected_candidates");
  const ConstraintSettings limits = ConstraintSettings::from(request.params);
  out["sample"] = {{"target", sample.target_id}, {"t0", sample.t0}, {"history_steps", sample.history_steps},
                   {"future_steps", sample.future_steps}, {"origin", to_string(sample.origin)}, {"dt", scene->dt}};
  out["limits"] = {{"max_speed", limits.max_speed}, {"max_accel", limits.max_accel}, {"max_curvature", limits.max_curvature}};
  out["params"] = changed_params_json(request.params);
  out["model"] = impl_->model_json();
  // The checks in the order they run, with the colour the renderer draws each in, so the
  // page and the server's figures agree.
  out["reasons"] = reasons_json();
  const std::vector<std::size_t> columns = request.state_fields.empty() ? all_state_columns() : request.state_fields;
  if (request.encoding == StateEncoding::Float32) out["state_columns"] = state_columns_json(columns);
  const auto truth = ground_truth(*scene, sample);
  if (truth) {
    json x = json::array(), y = json::array();
    for (const Vec2& p : *truth) {
      x.push_back(r3(p.x()));
      y.push_back(r3(p.y()));
    }
    out["ground_truth"] = {{"x", x}, {"y", y}};
  } else {
    out["ground_truth"] = nullptr;
  }
  double evaluator_ms = 0.0;
  const PredictSettings predict_settings = PredictSettings::from(request.params);
  pipeline::check_cancelled(cancellation, "running the evaluator");
  const auto prediction =
      request.score ? impl_->run_model(*scene, sample, set, predict_settings, evaluator_ms) : std::nullopt;
  out["scored"] = request.score;
  pipeline::check_cancelled(cancellation, "writing the answer");
  out["prediction"] = nullptr;
  out["metrics"] = nullptr;
  if (prediction) {
    json trajectories = json::array();
    for (std::size_t rank = 0; rank < prediction->trajectories.size(); ++rank) {
      const auto& t = prediction->trajectories[rank];
      json x = json::array(), y = json::array();
      for (const auto& st : t.candidate.states) {
        x.push_back(r3(st.position.x()));
        y.push_back(r3(st.position.y()));
      }
      trajectories.push_back({{"rank", rank + 1}, {"candidate_index", t.candidate_index}, {"score", t.score},
                              {"probability", t.probability}, {"mass", t.mass}, {"spread_m", t.spread_m}, {"x", x}, {"y", y}});
    }
    json scores = json::array();
    for (double s : prediction->scores) scores.push_back(std::round(s * 1e7) / 1e7);
    out["prediction"] = {{"k", prediction->trajectories.size()}, {"nms_threshold_m", prediction->nms_threshold_m},
                         {"evaluator_ms", r3(evaluator_ms)}, {"trajectories", trajectories}, {"scores", scores}};
    if (!truth) {
      out["metrics"] = {{"error", "no ground truth"}};
    } else if (!prediction->trajectories.empty()) {
      try {
        // Scored as `prime eval` scores: on the benchmark's grid, whatever sampling.dt is.
        const pipeline::ForecastScore score = pipeline::score_forecast(
            pipeline::to_benchmark_grid(*prediction, sample.future_steps, scene->dt), *truth, metric_settings);
        out["metrics"] = {{"k1", metrics_json(score.k1)},
                          {"k6", metrics_json(score.k6)},
                          {"infeasible", score.infeasible},
                          {"miss_threshold_m", metric_settings.miss_threshold_m}};
      } catch (const MetricsError& e) {
        out["metrics"] = {{"error", e.what()}};
      }
    }
  }
  out["timing_ms"]["evaluator"] = r3(evaluator_ms);
  std::string text = out.dump();
  text.pop_back();
  const bool feasible_states = detail != io::StateDetail::None, rejected_states = detail == io::StateDetail::All;
  text += ",\"feasible_candidates\":";
  text += candidates_text(set.feasible, feasible_states, request.encoding);
  text += ",\"rejected_candidates\":";
  text += candidates_text(set.rejected, rejected_states, request.encoding);
  if (request.encoding == StateEncoding::Float32) {
    text += ",\"feasible_states\":";
    text += feasible_states ? state_columns_text(set.feasible, columns) : "null";
    text += ",\"rejected_states\":";
    text += rejected_states ? state_columns_text(set.rejected, columns) : "null";
  }
  // Measured up to here, so the figure covers the whole answer; spliced in as the last key.
  char timing[64];
  std::snprintf(timing, sizeof timing, ",\"server_ms\":%.3f}", ms_since(start));
  text += timing;
  auto document = std::make_shared<const std::string>(std::move(text));
  impl_->predictions.insert(request.cache_key, document);
  return document;
}

FigureRequest Workbench::parse_figure(const QueryParams& query, FigureFormat format) const {
  FigureRequest request = parse_figure_request(query, format, impl_->defaults, impl_->options.model != nullptr);
  impl_->entry(request.scene, "scene");
  check_figure_size(impl_->options.limits, request.width_px, request.height_px);
  return request;
}

std::shared_ptr<const Payload> Workbench::cached_figure(const FigureRequest& request) {
  return impl_->figures.find(request.cache_key);
}

std::shared_ptr<const Payload> Workbench::figure(const FigureRequest& request, std::size_t worker,
                                                 const pipeline::Cancellation* cancellation) {
  if (auto hit = impl_->figures.find(request.cache_key)) return hit;
  pipeline::check_cancelled(cancellation, "loading the scene");
  const auto scene = impl_->grid_scene(request.scene);
  const PredictionSample sample = sample_of_request(*scene, SampleSettings::from(request.params), request.target, request.t0);
  figures::FigureOptions options;
  options.layers = request.layers;
  options.width_px = request.width_px;
  options.height_px = request.height_px;
  if (request.view) options.view = figures::ExplicitView{Vec2((*request.view)[0], (*request.view)[1]), (*request.view)[2]};
  options.metres_per_pixel = request.metres_per_pixel;
  options.legend = request.legend;
  options.title = scene->id + "  target " + sample.target_id + "  t0 " + std::to_string(sample.t0);
  const auto wants = [&](const char* layer) {
    return std::find(request.layers.begin(), request.layers.end(), layer) != request.layers.end();
  };
  const bool wants_selected = wants("selected"), wants_scores = wants("scores");
  std::optional<CandidateSet> set;
  if (wants("paths") || wants("candidates") || wants("rejected") || wants_selected || wants_scores)
    set = generate_candidates(*scene, sample, GeneratorSettings::from(request.params));
  std::vector<figures::SelectedTrajectory> selected;
  std::vector<double> scores;
  if ((wants_selected || wants_scores) && set) {
    pipeline::check_cancelled(cancellation, "running the evaluator");
    double ms = 0.0;
    if (const auto prediction = impl_->run_model(*scene, sample, *set, PredictSettings::from(request.params), ms)) {
      if (wants_selected)
        for (const auto& t : prediction->trajectories) {
          figures::SelectedTrajectory s;
          for (const auto& st : t.candidate.states) s.positions.push_back(st.position);
          s.probability = t.probability;
          selected.push_back(std::move(s));
        }
      if (wants_scores) scores.assign(prediction->scores.begin(), prediction->scores.end());
    }
  }
  // The page's hidden reasons: those rejected candidates are not drawn (after scoring, which
  // sees feasible candidates only).
  if (set && !request.hidden_reasons.empty())
    std::erase_if(set->rejected, [&](const Candidate& c) {
      return std::binary_search(request.hidden_reasons.begin(), request.hidden_reasons.end(), to_string(c.reason));
    });
  pipeline::check_cancelled(cancellation, "building the figure");
  render::Figure figure;
  try {
    figure = figures::build_figure(*scene, sample, set ? &*set : nullptr, selected, options, scores);
  } catch (const std::invalid_argument& e) {
    throw ApiError(400, e.what(), "layers");
  }
  pipeline::check_cancelled(cancellation, "drawing the figure");
  auto payload = std::make_shared<Payload>();
  if (request.format == FigureFormat::Svg) {
    payload->body = render::render_svg(figure);
    payload->content_type = "image/svg+xml";
  } else {
    auto& renderer = impl_->renderers[worker % impl_->renderers.size()];
    if (!renderer) renderer = std::make_unique<render::PngRenderer>();
    const std::vector<std::uint8_t> png = renderer->render_png(figure, request.png_level);
    payload->body.assign(reinterpret_cast<const char*>(png.data()), png.size());
    payload->content_type = "image/png";
  }
  std::shared_ptr<const Payload> result = std::move(payload);
  impl_->figures.insert(request.cache_key, result);
  return result;
}

json Workbench::start_failures(const std::string& body_text, const SubmitTask& submit) {
  const json body =
      parse_body_object(body_text, {"metric", "threshold", "params"}, "{metric, threshold, params}", true);
  FailureJobRequest request{nullptr, 2.0, impl_->defaults, ""};
  if (body.contains("metric") && !body["metric"].is_string()) throw ApiError(400, "metric must be a string", "metric");
  try {
    request.metric = &pipeline::find_failure_metric(body.value("metric", "minFDE6"));
  } catch (const pipeline::InputError& e) {
    throw ApiError(400, e.what(), "metric");
  }
  if (body.contains("threshold")) {
    if (!body["threshold"].is_number()) throw ApiError(400, "threshold must be a number", "threshold");
    request.threshold = body["threshold"].get<double>();
  }
  if (!(request.threshold >= 0.0)) throw ApiError(400, "threshold must be non-negative", "threshold");
  read_params_object(body, request.params);
  char threshold_text[32];
  std::snprintf(threshold_text, sizeof threshold_text, "%.17g", request.threshold);
  request.key = request.metric->name + "|" + threshold_text + "|" + params_key(request.params);
  return impl_->failure_jobs->start(request, submit);
}

json Workbench::job(const std::string& id) const { return impl_->failure_jobs->report(id); }

}  // namespace prime::web
