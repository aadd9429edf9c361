#include "web/request_parsing.h"

#include "pipeline/input_error.h"
#include "pipeline/run_settings.h"
#include "renderer/figure_builder.h"
#include "renderer/png_renderer.h"
#include "web/json_views.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace prime::web {

using nlohmann::json;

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

void apply_setting(ParamSet& params, const std::string& name) {
  try {
    pipeline::apply_setting(params, name);
  } catch (const pipeline::InputError& e) {
    throw ApiError(400, e.what(), "setting");
  }
}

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

}  // namespace

json parse_body_object(const std::string& body_text, const std::vector<std::string>& known, const std::string& shape,
                       bool empty_is_object) {
  json body;
  try {
    body = empty_is_object && body_text.empty() ? json::object() : json::parse(body_text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e999; found by fuzzing).
    throw ApiError(400, std::string("malformed JSON: ") + e.what(), "body");
  }
  if (!body.is_object()) throw ApiError(400, "the body must be a JSON object" + (shape.empty() ? "" : " " + shape), "body");
  for (const auto& [key, value] : body.items())
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw ApiError(400, "unknown field '" + key + "' (known: " + names + ")", key);
    }
  return body;
}

PredictRequest parse_predict_request(const std::string& body_text, const ParamSet& defaults) {
  const json body = parse_body_object(
      body_text, {"scene", "target", "t0", "params", "k", "states", "encoding", "state_fields", "score"});
  PredictRequest request{"", std::nullopt, std::nullopt, defaults, StateDetailRequest::All, StateEncoding::Float32, {}, true, ""};
  read_sample_fields(body, request.scene, request.target, request.t0);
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
  if (body.contains("encoding")) {
    const json& e = body["encoding"];
    if (!e.is_string() || (e != "float32" && e != "json"))
      throw ApiError(400, "encoding must be \"float32\" (state columns as base64 float32, the default) or \"json\" (number arrays)",
                     "encoding");
    request.encoding = e == "json" ? StateEncoding::Json : StateEncoding::Float32;
  }
  std::string fields_key;
  if (body.contains("state_fields")) {
    const json& f = body["state_fields"];
    std::string names;
    for (const auto& c : kStateColumns) names += (names.empty() ? "" : ", ") + std::string(c.name);
    if (!f.is_array() || f.empty())
      throw ApiError(400, "state_fields must be a non-empty array of state names (" + names + ")", "state_fields");
    if (request.encoding != StateEncoding::Float32)
      throw ApiError(400, "state_fields chooses float32 columns: it needs encoding \"float32\"", "state_fields");
    for (const json& name : f) {
      const auto index = name.is_string() ? state_column_index(name.get<std::string>()) : std::nullopt;
      if (!index) throw ApiError(400, "state_fields: " + name.dump() + " is not a state name (" + names + ")", "state_fields");
      if (std::find(request.state_fields.begin(), request.state_fields.end(), *index) != request.state_fields.end())
        throw ApiError(400, "state_fields: " + name.dump() + " is named twice", "state_fields");
      request.state_fields.push_back(*index);
      fields_key += std::to_string(*index) + ",";
    }
  }
  if (body.contains("score")) {
    if (!body["score"].is_boolean()) throw ApiError(400, "score must be true or false", "score");
    request.score = body["score"].get<bool>();
  }
  request.cache_key = request.scene + "|" + request.target.value_or("") + "|" +
                      (request.t0 ? std::to_string(*request.t0) : std::string("-")) + "|" +
                      std::to_string(static_cast<int>(request.states)) + std::to_string(static_cast<int>(request.encoding)) +
                      "|" + fields_key + "|" + (request.score ? "s" : "-") + "|" + params_key(request.params);
  return request;
}

FigureRequest parse_figure_request(const QueryParams& query, FigureFormat format, const ParamSet& defaults, bool has_model) {
  FigureRequest request{format, "", std::nullopt, std::nullopt, defaults, {}, {}, 1024, 1024,
                        std::nullopt, std::nullopt, true, render::kDefaultPngLevel, ""};
  static const std::vector<std::string> known = {"scene", "target", "t0", "layers", "hide", "size", "view", "mpp",
                                                 "no-legend", "png-level", "param", "setting"};
  for (const auto& [key, value] : query)
    if (std::find(known.begin(), known.end(), key) == known.end() && key.rfind("p.", 0) != 0)
      throw ApiError(400, "unknown query parameter '" + key + "' (the options of `prime render`, or p.NAME=VALUE)", key);
  const auto scene = query_value(query, "scene");
  if (!scene) throw ApiError(400, "scene is required", "scene");
  request.scene = *scene;
  request.target = query_value(query, "target");
  if (const auto t0 = query_value(query, "t0")) request.t0 = parse_count(*t0, "t0", 1u << 30);
  if (const auto setting = query_value(query, "setting")) apply_setting(request.params, *setting);
  apply_query_params(query, request.params);
  request.layers = figures::default_layers();
  if (has_model) request.layers.push_back("selected");
  if (const auto layers = query_value(query, "layers")) {
    try {
      request.layers = figures::parse_layer_list(*layers);
    } catch (const std::invalid_argument& e) {
      throw ApiError(400, e.what(), "layers");
    }
    for (const char* layer : {"selected", "scores"})
      if (!has_model && std::find(request.layers.begin(), request.layers.end(), layer) != request.layers.end())
        throw ApiError(409, std::string("layer '") + layer + "' needs the learned evaluator, and no model is loaded", "layers");
  }
  if (const auto hide = query_value(query, "hide")) {
    std::string names;
    for (RejectReason r : kRejectReasons) names += std::string(names.empty() ? "" : ", ") + to_string(r);
    for (std::size_t p = 0; p < hide->size();) {
      std::size_t q = hide->find(',', p);
      if (q == std::string::npos) q = hide->size();
      const std::string name = hide->substr(p, q - p);
      p = q + 1;
      if (name.empty()) continue;
      if (std::none_of(kRejectReasons.begin(), kRejectReasons.end(), [&](RejectReason r) { return to_string(r) == name; }))
        throw ApiError(400, "hide: '" + name + "' is not a rejection reason (" + names + ")", "hide");
      if (std::find(request.hidden_reasons.begin(), request.hidden_reasons.end(), name) == request.hidden_reasons.end())
        request.hidden_reasons.push_back(name);
    }
    std::sort(request.hidden_reasons.begin(), request.hidden_reasons.end());
  }
  if (const auto size = query_value(query, "size")) {
    const auto x = size->find('x');
    if (x == std::string::npos) throw ApiError(400, "size expects WxH, e.g. 1024x768", "size");
    // Only parsed here: the sides are bounded by the server's RequestLimits (check_figure_size).
    request.width_px = static_cast<int>(parse_count(size->substr(0, x), "size", 1u << 20));
    request.height_px = static_cast<int>(parse_count(size->substr(x + 1), "size", 1u << 20));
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
  layers_key += "hide:";
  for (const auto& r : request.hidden_reasons) layers_key += r + ",";
  char view_key[96] = "auto";
  if (request.view) std::snprintf(view_key, sizeof view_key, "%.6g,%.6g,%.6g", (*request.view)[0], (*request.view)[1], (*request.view)[2]);
  request.cache_key = std::string(format == FigureFormat::Svg ? "svg" : "png") + "|" + request.scene + "|" +
                      request.target.value_or("") + "|" + (request.t0 ? std::to_string(*request.t0) : "-") + "|" +
                      layers_key + "|" + std::to_string(request.width_px) + "x" + std::to_string(request.height_px) +
                      "|" + view_key + "|" + std::to_string(request.metres_per_pixel.value_or(0)) + "|" +
                      std::to_string(request.legend) + std::to_string(request.png_level) + "|" + params_key(request.params);
  return request;
}

ParamSet parse_sample_query(const QueryParams& query, const ParamSet& defaults) {
  for (const auto& [key, value] : query)
    if (key != "param" && key != "setting" && key.rfind("p.", 0) != 0)
      throw ApiError(400, "unknown query parameter '" + key + "' (p.NAME=VALUE, param=NAME%3DVALUE or setting)", key);
  ParamSet params = defaults;
  if (const auto setting = query_value(query, "setting")) apply_setting(params, *setting);
  apply_query_params(query, params);
  return params;
}

SceneListQuery parse_scene_list_query(const QueryParams& query) {
  SceneListQuery list;
  if (const auto offset = query_value(query, "offset")) list.offset = parse_count(*offset, "offset", 1u << 30);
  if (const auto limit = query_value(query, "limit")) list.limit = parse_count(*limit, "limit", 500);
  list.filter = query_value(query, "filter").value_or("");
  return list;
}

}  // namespace prime::web
