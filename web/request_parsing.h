#pragma once
// Reading requests into the workbench's plain request structs: JSON bodies and query
// strings, checked field by field. Every bad input throws ApiError naming the field, so
// nothing here runs the engine and all of it is cheap enough for the HTTP thread.
#include "params/param_spec.h"
#include "web/api_error.h"
#include "web/workbench.h"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace prime::web {

std::optional<std::string> query_value(const QueryParams& query, const std::string& name);
// A whole number in 0..max written in `text`, or ApiError(400, field).
std::size_t parse_count(const std::string& text, const std::string& field, std::size_t max);
// A finite number written in `text`, or ApiError(400, field).
double parse_number(const std::string& text, const std::string& field);
// params.set with the declared range (and wholeness for counts) checked as ApiError(400).
void set_param(ParamSet& params, const std::string& name, double value, const std::string& field);
// Tunables given in a query: "param=name%3Dvalue" (as `prime render --param`) or
// "p.name=value" (as the page's URL hash).
void apply_query_params(const QueryParams& query, ParamSet& params);
// A request body as a JSON object whose every field is one of `known` (ApiError 400 naming
// the body or the field otherwise). `shape` ends the not-an-object message (e.g. "{scene,
// t0?}"); with empty_is_object an empty body reads as {}.
nlohmann::json parse_body_object(const std::string& body_text, const std::vector<std::string>& known,
                                 const std::string& shape = "", bool empty_is_object = false);
// body.params, when there: {name: number or boolean}, each a declared tunable.
void read_params_object(const nlohmann::json& body, ParamSet& out);
// "av1", "av2"... applied as the pipeline applies a benchmark setting.
void apply_setting(ParamSet& params, const std::string& name);

// The parameters that differ from their defaults, in declaration order: the part of a
// cache key (and of an answer) that says which tuning produced it.
std::string params_key(const ParamSet& params);

// POST /api/predict's body; `defaults` are the served defaults. The scene id is not looked
// up here (the caller knows the index).
PredictRequest parse_predict_request(const std::string& body, const ParamSet& defaults);
// GET /api/figure.{svg,png}'s query; has_model decides the default layers.
FigureRequest parse_figure_request(const QueryParams& query, FigureFormat format, const ParamSet& defaults, bool has_model);
// GET /api/scenes/{id}/samples's query: only p.NAME / param / setting.
ParamSet parse_sample_query(const QueryParams& query, const ParamSet& defaults);

// GET /api/scenes's query: one page of the scene list, the scenes whose id or format holds
// filter (as given; matched ignoring case).
struct SceneListQuery {
  std::size_t offset = 0;
  std::size_t limit = 50;  // at most 500
  std::string filter;
};
SceneListQuery parse_scene_list_query(const QueryParams& query);

}  // namespace prime::web
