#include "web/workbench.h"

#include "evaluator/evaluator.h"
#include "evaluator/settings.h"
#include "generator/candidates.h"
#include "generator/coverage.h"
#include "io/candidate_json.h"
#include "io/dataset.h"
#include "metrics/forecast_metrics.h"
#include "params/catalog.h"
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "pipeline/failure_scan.h"
#include "pipeline/forecaster.h"
#include "pipeline/run_settings.h"
#include "pipeline/sample_selection.h"
#include "pipeline/scoring.h"
#include "scene/samples.h"
#include "web/failure_jobs.h"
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
double r3(double v) { return std::round(v * 1e3) / 1e3; }

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::optional<std::string> query_value(const QueryParams& query, const std::string& name) {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

std::size_t parse_count(const std::string& text, const std::string& field, std::size_t max) {
  std::size_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
    throw ApiError(400, field + " expects a non-negative whole number, got '" + text + "'", field);
  if (value > max) throw ApiError(400, field + " must be at most " + std::to_string(max), field);
  return value;
}

double parse_number(const std::string& text, const std::string& field) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty() || !std::isfinite(value))
    throw ApiError(400, field + " expects a number, got '" + text + "'", field);
  return value;
}

void set_param(ParamSet& params, const std::string& name, double value, const std::string& field) {
  try {
    params.set(name, value);
  } catch (const ParamError& e) {
    throw ApiError(400, e.what(), field);
  }
}

// Tunables given in a query: "param=name%3Dvalue" (as `prime render --param`; the '=' inside
// must be encoded) or "p.name=value" (as the page's URL hash).
void apply_query_params(const QueryParams& query, ParamSet& params) {
  for (const auto& [key, value] : query) {
    std::string name, text;
    if (key == "param") {
      const auto eq = value.find('=');
      if (eq == std::string::npos)
        throw ApiError(400, "param expects name=value with the '=' encoded as %3D, got '" + value + "'", "param");
      name = value.substr(0, eq);
      text = value.substr(eq + 1);
    } else if (key.rfind("p.", 0) == 0) {
      name = key.substr(2);
      text = value;
    } else {
      continue;
    }
    set_param(params, name, parse_number(text, "params." + name), "params." + name);
  }
}

// The parameters that differ from their defaults, in declaration order: the part of a
// cache key (and of an answer) that says which tuning produced it.
std::string params_key(const ParamSet& params) {
  std::string key;
  char buffer[64];
  for (const auto& spec : params.specs()) {
    if (params.is_default(spec.name)) continue;
    std::snprintf(buffer, sizeof buffer, "%.17g", params.get(spec.name));
    key += spec.name + "=" + buffer + ";";
  }
  return key;
}

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.append(buffer, end);
}

// The candidates as io::candidate_json writes them (same fields, same rounding), with the
// per-step state columns written straight into the text: building them as JSON values cost
// about 120 ms per answer for a typical sample, a tenth of that this way.
std::string candidates_text(const std::vector<Candidate>& candidates, bool with_states) {
  std::string out = "[";
  out.reserve(with_states ? candidates.size() * 2600 : candidates.size() * 120);
  const auto column = [&](const char* name, const Candidate& c, auto&& value, double scale) {
    out += '"';
    out += name;
    out += "\":[";
    for (std::size_t i = 0; i < c.states.size(); ++i) {
      if (i) out += ',';
      append_number(out, std::round(value(c.states[i]) * scale) / scale);
    }
    out += ']';
  };
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (k) out += ',';
    std::string head = io::candidate_json(c, false).dump();
    if (!with_states) {
      out += head;
      continue;
    }
    head.pop_back();  // the closing brace: the states go inside
    out += head;
    out += ",\"states\":{";
    column("t", c, [](const TrajectoryState& st) { return st.t; }, 1e3);
    out += ',';
    column("x", c, [](const TrajectoryState& st) { return st.position.x(); }, 1e3);
    out += ',';
    column("y", c, [](const TrajectoryState& st) { return st.position.y(); }, 1e3);
    out += ',';
    column("heading", c, [](const TrajectoryState& st) { return st.heading; }, 1e5);
    out += ',';
    column("v", c, [](const TrajectoryState& st) { return st.speed; }, 1e3);
    out += ',';
    column("a", c, [](const TrajectoryState& st) { return st.accel; }, 1e3);
    out += ',';
    column("kappa", c, [](const TrajectoryState& st) { return st.kappa; }, 1e5);
    out += ',';
    column("s", c, [](const TrajectoryState& st) { return st.s; }, 1e3);
    out += ',';
    column("d", c, [](const TrajectoryState& st) { return st.d; }, 1e3);
    out += "}}";
  }
  out += ']';
  return out;
}

json changed_params_json(const ParamSet& params) {
  json out = json::object();
  for (const auto& spec : params.specs())
    if (!params.is_default(spec.name)) out[spec.name] = params.get(spec.name);
  return out;
}

json points_json(const Polyline& line) {
  json out = json::array();
  for (const Vec2& p : line) out.push_back({r3(p.x()), r3(p.y())});
  return out;
}

json scene_document(const Scene& scene, const SampleSelection& selection) {
  json lanes = json::array();
  for (const auto& lane : scene.map->lanes()) {
    lanes.push_back({{"id", lane.id},
                     {"type", to_string(lane.type)},
                     {"intersection", lane.is_intersection},
                     {"centerline", points_json(lane.centerline)},
                     {"left", points_json(lane.left_boundary)},
                     {"right", points_json(lane.right_boundary)},
                     {"successors", lane.successors},
                     {"predecessors", lane.predecessors}});
  }
  json areas = json::array();
  for (const auto& area : scene.map->drivable_areas())
    areas.push_back({{"id", area.id}, {"boundary", points_json(area.boundary)}});
  json tracks = json::array();
  for (const auto& track : scene.tracks) {
    json x = json::array(), y = json::array(), heading = json::array(), valid = json::array();
    for (std::size_t k = 0; k < track.steps(); ++k) {
      const bool ok = track.valid[k] != 0;
      valid.push_back(ok ? 1 : 0);
      x.push_back(ok ? json(r3(track.position[k].x())) : json(nullptr));
      y.push_back(ok ? json(r3(track.position[k].y())) : json(nullptr));
      heading.push_back(ok && track.has_heading ? json(std::round(track.heading[k] * 1e4) / 1e4) : json(nullptr));
    }
    json item{{"id", track.id}, {"type", to_string(track.type)}, {"category", track.category},
              {"role", to_string(track.role)}, {"vehicle", is_vehicle(track.type)},
              {"x", x}, {"y", y}, {"heading", heading}, {"valid", valid}};
    if (track.size) item["size"] = {{"length", track.size->length}, {"width", track.size->width}};
    tracks.push_back(std::move(item));
  }
  json samples = json::array();
  for (const auto& s : selection.samples)
    samples.push_back({{"target", s.target_id}, {"t0", s.t0}, {"history_steps", s.history_steps},
                       {"future_steps", s.future_steps}, {"origin", to_string(s.origin)}});
  const Bounds b = scene.map->bounds();
  json out{{"id", scene.id},
           {"format", to_string(scene.source.format)},
           {"dt", scene.dt},
           {"num_steps", scene.num_steps},
           {"duration_s", scene.duration_s()},
           {"observed_steps", scene.observed_steps},
           {"metadata", scene.metadata},
           {"warnings", scene.warnings},
           {"bounds", b.empty() ? json(nullptr) : json{r3(b.min.x()), r3(b.min.y()), r3(b.max.x()), r3(b.max.y())}},
           {"map", {{"lanes", lanes}, {"drivable_areas", areas}}},
           {"tracks", tracks},
           {"samples", samples}};
  out["focal_track_id"] = scene.focal_track_id ? json(*scene.focal_track_id) : json(nullptr);
  return out;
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

void apply_setting(ParamSet& params, const std::string& name) {
  try {
    pipeline::apply_setting(params, name);
  } catch (const pipeline::InputError& e) {
    throw ApiError(400, e.what(), "setting");
  }
}

// Full precision: the same numbers as `prime eval`'s records (the page rounds for display).
json metrics_json(const SampleMetrics& m) {
  json out{{"k_used", m.k_used}, {"best", m.best}, {"minADE", m.min_ade}, {"minFDE", m.min_fde}, {"MR", m.miss ? 1 : 0}};
  if (m.p_min_ade) out["p_minADE"] = *m.p_min_ade;
  if (m.p_min_fde) out["p_minFDE"] = *m.p_min_fde;
  if (m.brier_min_fde) out["brier_minFDE"] = *m.brier_min_fde;
  return out;
}

}  // namespace

struct Workbench::Impl {
  WorkbenchOptions options;
  io::DatasetIndex index;
  std::map<std::string, std::size_t> by_id;
  ParamSet defaults = default_params();
  std::string params_document;
  LruCache<Scene> scenes;
  LruCache<std::string> scene_documents;
  LruCache<std::string> predictions;
  LruCache<Payload> figures;
  std::mutex summary_mutex;
  std::map<std::string, json> summaries;  // one small entry per listed scene
  std::mutex model_mutex;                 // the network is run by one request at a time
  std::vector<std::unique_ptr<render::PngRenderer>> renderers;  // slot i touched only by worker i
  std::optional<pipeline::MethodSet> prime;  // PRIME as the pipeline runs it, when a model is loaded
  std::unique_ptr<FailureJobs> failure_jobs;

  explicit Impl(WorkbenchOptions o)
      : options(std::move(o)),
        scenes(options.scene_cache),
        scene_documents(options.scene_cache),
        predictions(options.result_cache),
        figures(options.result_cache) {
    renderers.resize(std::max<std::size_t>(1, options.render_workers));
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

  std::optional<Prediction> run_model(const Scene& scene, const PredictionSample& sample, const CandidateSet& set,
                                      const PredictSettings& settings, double& ms) {
    if (!options.model || set.feasible.empty()) return std::nullopt;
    std::lock_guard lock(model_mutex);
    const auto start = Clock::now();
    Prediction p = options.model->predict(scene, sample, set, settings);
    ms = ms_since(start);
    return p;
  }

  json model_json() const {
    json out{{"loaded", options.model != nullptr}, {"path", options.model_path}};
    if (options.model) out["parameters"] = options.model->parameter_count();
    else out["message"] = options.model_message.empty() ? "no model loaded: candidates only, no scores" : options.model_message;
    return out;
  }

};

Workbench::Workbench(WorkbenchOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  impl_->index = io::index_dataset(impl_->options.data_root);
  if (impl_->index.scenes.empty()) throw std::runtime_error("no scenes found under " + impl_->options.data_root);
  for (std::size_t i = 0; i < impl_->index.scenes.size(); ++i) impl_->by_id[impl_->index.scenes[i].id] = i;
  if (impl_->options.model)
    impl_->prime.emplace(std::vector<std::string>{"prime"},
                         pipeline::MethodModels{impl_->options.model.get(), &impl_->model_mutex});
  impl_->failure_jobs = std::make_unique<FailureJobs>(impl_->index, impl_->prime ? &impl_->prime->at("prime") : nullptr,
                                                      impl_->options.max_jobs, impl_->options.limits);
  json list = json::array(), groups = json::array();
  for (const auto& spec : all_param_specs()) {
    const std::string group = spec.name.substr(0, spec.name.find('.'));
    list.push_back({{"name", spec.name}, {"group", group}, {"default", spec.default_value},
                    {"min", spec.min}, {"max", spec.max}, {"step", spec.step}, {"unit", spec.unit}, {"doc", spec.doc}});
    if (std::none_of(groups.begin(), groups.end(), [&](const json& g) { return g["name"] == group; })) {
      // Training, the network's architecture and the offline baselines (regressor, nn, run
      // by `prime eval` only) do not change a served prediction: no sliders for them.
      const bool sliders = group != "model" && group != "train" && group != "regressor" && group != "nn";
      groups.push_back({{"name", group}, {"sliders", sliders}, {"open", group == "constraints" || group == "sampling"}});
    }
  }
  impl_->params_document = json{{"params", list}, {"groups", groups}}.dump();
}

Workbench::~Workbench() { stop(); }

void Workbench::stop() { impl_->failure_jobs->stop(); }

bool Workbench::has_model() const { return impl_->options.model != nullptr; }
std::size_t Workbench::scene_count() const { return impl_->index.scenes.size(); }

json Workbench::health() const {
  // The pipeline's methods, as `prime eval --baselines` knows them; the server runs PRIME.
  json methods = json::array();
  for (const auto& m : pipeline::forecasters())
    methods.push_back({{"name", m.name}, {"doc", m.doc}, {"baseline", m.baseline},
                       {"served", m.name == "prime" && impl_->options.model != nullptr}});
  return {{"status", "ok"}, {"scenes", impl_->index.scenes.size()}, {"data", impl_->index.root},
          {"model", impl_->model_json()}, {"index_errors", impl_->index.errors.size()}, {"methods", methods}};
}

const std::string& Workbench::params_json() const { return impl_->params_document; }

json Workbench::scenes(const QueryParams& query) { return *scenes_page(query, true); }

std::optional<json> Workbench::cached_scenes(const QueryParams& query) { return scenes_page(query, false); }

std::optional<json> Workbench::scenes_page(const QueryParams& query, bool load) {
  const std::size_t offset = query_value(query, "offset") ? parse_count(*query_value(query, "offset"), "offset", 1u << 30) : 0;
  const std::size_t limit = query_value(query, "limit") ? parse_count(*query_value(query, "limit"), "limit", 500) : 50;
  const std::string filter = lowercase(query_value(query, "filter").value_or(""));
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
      summary["samples"] = select_samples(*scene, sample_settings).samples.size();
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
  auto doc = std::make_shared<const std::string>(
      scene_document(*scene, select_samples(*scene, SampleSettings::from(impl_->defaults))).dump());
  impl_->scene_documents.insert(id, doc);
  return doc;
}

namespace {

// The request fields every sample-based route shares: scene, target, t0.
void read_sample_fields(const json& body, std::string& scene, std::optional<std::string>& target,
                        std::optional<std::size_t>& t0) {
  if (!body.contains("scene")) throw ApiError(400, "scene is required", "scene");
  if (!body["scene"].is_string()) throw ApiError(400, "scene must be a string", "scene");
  scene = body["scene"].get<std::string>();
  if (body.contains("target") && !body["target"].is_null()) {
    if (!body["target"].is_string()) throw ApiError(400, "target must be a string (a track id)", "target");
    target = body["target"].get<std::string>();
  }
  if (body.contains("t0") && !body["t0"].is_null()) {
    if (!body["t0"].is_number_integer() || body["t0"].get<long long>() < 0)
      throw ApiError(400, "t0 must be a non-negative whole number (a step index)", "t0");
    t0 = body["t0"].get<std::size_t>();
  }
}

// body.params, when there: {name: number or boolean}, each a declared tunable.
void read_params_object(const json& body, ParamSet& out) {
  if (!body.contains("params")) return;
  const json& params = body["params"];
  if (!params.is_object()) throw ApiError(400, "params must be an object of {name: number}", "params");
  for (const auto& [name, value] : params.items()) {
    const std::string field = "params." + name;
    double number = 0.0;
    if (value.is_boolean()) number = value.get<bool>() ? 1.0 : 0.0;
    else if (value.is_number()) number = value.get<double>();
    else throw ApiError(400, field + " must be a number", field);
    set_param(out, name, number, field);
  }
}

}  // namespace

PredictRequest Workbench::parse_predict(const std::string& body_text) const {
  json body;
  try {
    body = json::parse(body_text);
  } catch (const json::parse_error& e) {
    throw ApiError(400, std::string("malformed JSON: ") + e.what(), "body");
  }
  if (!body.is_object()) throw ApiError(400, "the body must be a JSON object", "body");
  static const std::vector<std::string> known = {"scene", "target", "t0", "params", "k", "states"};
  for (const auto& [key, value] : body.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ApiError(400, "unknown field '" + key + "' (known: scene, target, t0, params, k, states)", key);
  PredictRequest request{"", std::nullopt, std::nullopt, impl_->defaults, StateDetailRequest::All, ""};
  read_sample_fields(body, request.scene, request.target, request.t0);
  impl_->entry(request.scene, "scene");
  read_params_object(body, request.params);
  if (body.contains("k")) {
    if (!body["k"].is_number_integer()) throw ApiError(400, "k must be a whole number", "k");
    set_param(request.params, "predict.k", body["k"].get<double>(), "k");
  }
  if (body.contains("states")) {
    const json& s = body["states"];
    if (!s.is_string() || (s != "all" && s != "feasible" && s != "none"))
      throw ApiError(400, "states must be \"all\", \"feasible\" or \"none\"", "states");
    request.states = s == "all" ? StateDetailRequest::All : s == "feasible" ? StateDetailRequest::Feasible : StateDetailRequest::None;
  }
  request.cache_key = request.scene + "|" + request.target.value_or("") + "|" +
                      (request.t0 ? std::to_string(*request.t0) : std::string("-")) + "|" +
                      std::to_string(static_cast<int>(request.states)) + "|" + params_key(request.params);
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
  const auto scene = impl_->scene(request.scene);
  const PredictionSample sample =
      sample_of_request(*scene, SampleSettings::from(request.params), request.target, request.t0);
  pipeline::check_cancelled(cancellation, "generating candidates");
  const CandidateSet set = generate_candidates(*scene, sample, GeneratorSettings::from(request.params));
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
  json reasons = json::array();
  for (RejectReason r : kRejectReasons) {
    const render::Rgba c = figures::reject_colour(r);
    char colour[8];
    std::snprintf(colour, sizeof colour, "#%02x%02x%02x", c.r, c.g, c.b);
    reasons.push_back({{"name", to_string(r)}, {"colour", colour}, {"environmental", is_environmental(r)}});
  }
  out["reasons"] = reasons;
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
  const auto prediction = impl_->run_model(*scene, sample, set, predict_settings, evaluator_ms);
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
                              {"probability", t.probability}, {"x", x}, {"y", y}});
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
  text += ",\"feasible_candidates\":";
  text += candidates_text(set.feasible, detail != io::StateDetail::None);
  text += ",\"rejected_candidates\":";
  text += candidates_text(set.rejected, detail == io::StateDetail::All);
  // Measured up to here, so the figure covers the whole answer; spliced in as the last key.
  char timing[64];
  std::snprintf(timing, sizeof timing, ",\"server_ms\":%.3f}", ms_since(start));
  text += timing;
  auto document = std::make_shared<const std::string>(std::move(text));
  impl_->predictions.insert(request.cache_key, document);
  return document;
}

FigureRequest Workbench::parse_figure(const QueryParams& query, FigureFormat format) const {
  FigureRequest request{format, "", std::nullopt, std::nullopt, impl_->defaults, {}, 1024, 1024,
                        std::nullopt, std::nullopt, true, render::kDefaultPngLevel, ""};
  static const std::vector<std::string> known = {"scene", "target", "t0", "layers", "size", "view", "mpp",
                                                 "no-legend", "png-level", "param", "setting"};
  for (const auto& [key, value] : query)
    if (std::find(known.begin(), known.end(), key) == known.end() && key.rfind("p.", 0) != 0)
      throw ApiError(400, "unknown query parameter '" + key + "' (the options of `prime render`, or p.NAME=VALUE)", key);
  const auto scene = query_value(query, "scene");
  if (!scene) throw ApiError(400, "scene is required", "scene");
  request.scene = *scene;
  impl_->entry(request.scene, "scene");
  request.target = query_value(query, "target");
  if (const auto t0 = query_value(query, "t0")) request.t0 = parse_count(*t0, "t0", 1u << 30);
  if (const auto setting = query_value(query, "setting")) apply_setting(request.params, *setting);
  apply_query_params(query, request.params);
  request.layers = figures::default_layers();
  if (impl_->options.model) request.layers.push_back("selected");
  if (const auto layers = query_value(query, "layers")) {
    try {
      request.layers = figures::parse_layer_list(*layers);
    } catch (const std::invalid_argument& e) {
      throw ApiError(400, e.what(), "layers");
    }
    if (!impl_->options.model && std::find(request.layers.begin(), request.layers.end(), "selected") != request.layers.end())
      throw ApiError(409, "layer 'selected' needs the learned evaluator, and no model is loaded", "layers");
  }
  if (const auto size = query_value(query, "size")) {
    const auto x = size->find('x');
    if (x == std::string::npos) throw ApiError(400, "size expects WxH, e.g. 1024x768", "size");
    const RequestLimits& limits = impl_->options.limits;
    const auto side = static_cast<std::size_t>(limits.max_figure_side_px);
    request.width_px = static_cast<int>(parse_count(size->substr(0, x), "size", side));
    request.height_px = static_cast<int>(parse_count(size->substr(x + 1), "size", side));
    check_figure_size(limits, request.width_px, request.height_px);
  }
  if (const auto view = query_value(query, "view"); view && *view != "auto") {
    std::vector<double> parts;
    for (std::size_t p = 0; p <= view->size();) {
      std::size_t q = view->find(',', p);
      if (q == std::string::npos) q = view->size();
      parts.push_back(parse_number(view->substr(p, q - p), "view"));
      p = q + 1;
    }
    if (parts.size() != 3 || !(parts[2] > 0.0)) throw ApiError(400, "view expects auto or cx,cy,w with w > 0", "view");
    request.view = parts;
  }
  if (const auto mpp = query_value(query, "mpp")) {
    request.metres_per_pixel = parse_number(*mpp, "mpp");
    if (!(*request.metres_per_pixel > 0.0)) throw ApiError(400, "mpp must be positive", "mpp");
  }
  if (const auto legend = query_value(query, "no-legend")) request.legend = *legend == "0" || *legend == "false";
  if (const auto level = query_value(query, "png-level")) request.png_level = static_cast<int>(parse_count(*level, "png-level", 9));
  std::string layers_key;
  for (const auto& l : request.layers) layers_key += l + ",";
  char view_key[96] = "auto";
  if (request.view) std::snprintf(view_key, sizeof view_key, "%.6g,%.6g,%.6g", (*request.view)[0], (*request.view)[1], (*request.view)[2]);
  request.cache_key = std::string(format == FigureFormat::Svg ? "svg" : "png") + "|" + request.scene + "|" +
                      request.target.value_or("") + "|" + (request.t0 ? std::to_string(*request.t0) : "-") + "|" +
                      layers_key + "|" + std::to_string(request.width_px) + "x" + std::to_string(request.height_px) +
                      "|" + view_key + "|" + std::to_string(request.metres_per_pixel.value_or(0)) + "|" +
                      std::to_string(request.legend) + std::to_string(request.png_level) + "|" + params_key(request.params);
  return request;
}

std::shared_ptr<const Payload> Workbench::cached_figure(const FigureRequest& request) {
  return impl_->figures.find(request.cache_key);
}

std::shared_ptr<const Payload> Workbench::figure(const FigureRequest& request, std::size_t worker,
                                                 const pipeline::Cancellation* cancellation) {
  if (auto hit = impl_->figures.find(request.cache_key)) return hit;
  pipeline::check_cancelled(cancellation, "loading the scene");
  const auto scene = impl_->scene(request.scene);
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
  const bool wants_selected = wants("selected");
  std::optional<CandidateSet> set;
  if (wants("paths") || wants("candidates") || wants("rejected") || wants_selected)
    set = generate_candidates(*scene, sample, GeneratorSettings::from(request.params));
  std::vector<figures::SelectedTrajectory> selected;
  if (wants_selected && set) {
    pipeline::check_cancelled(cancellation, "running the evaluator");
    double ms = 0.0;
    if (const auto prediction = impl_->run_model(*scene, sample, *set, PredictSettings::from(request.params), ms)) {
      for (const auto& t : prediction->trajectories) {
        figures::SelectedTrajectory s;
        for (const auto& st : t.candidate.states) s.positions.push_back(st.position);
        s.probability = t.probability;
        selected.push_back(std::move(s));
      }
    }
  }
  pipeline::check_cancelled(cancellation, "building the figure");
  render::Figure figure;
  try {
    figure = figures::build_figure(*scene, sample, set ? &*set : nullptr, selected, options);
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
  json body;
  try {
    body = body_text.empty() ? json::object() : json::parse(body_text);
  } catch (const json::parse_error& e) {
    throw ApiError(400, std::string("malformed JSON: ") + e.what(), "body");
  }
  if (!body.is_object()) throw ApiError(400, "the body must be a JSON object {metric, threshold, params}", "body");
  for (const auto& [key, value] : body.items())
    if (key != "metric" && key != "threshold" && key != "params")
      throw ApiError(400, "unknown field '" + key + "' (known: metric, threshold, params)", key);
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
