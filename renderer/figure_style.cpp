#include "figure_style.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace prime::render {

namespace detail {
extern const char* const kFigureStyleJson;
}

namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument("figure style: " + where + " " + what);
}

Rgba parse_colour(const json& v, const std::string& where) {
  if (!v.is_string()) bad(where, "must be a colour \"#rrggbb\"");
  const std::string s = v.get<std::string>();
  if (s.size() != 7 || s[0] != '#') bad(where, "must be a colour \"#rrggbb\", got \"" + s + "\"");
  std::uint32_t rgb = 0;
  for (std::size_t i = 1; i < 7; ++i) {
    const char c = s[i];
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) bad(where, "must be a colour \"#rrggbb\", got \"" + s + "\"");
    rgb = rgb * 16 + static_cast<std::uint32_t>(d);
  }
  return Rgba::hex(rgb);
}

double number(const json& object, const char* key, double fallback, const std::string& where) {
  if (!object.contains(key)) return fallback;
  const json& v = object[key];
  if (!v.is_number() || !std::isfinite(v.get<double>())) bad(where + "." + key, "must be a number");
  return v.get<double>();
}

}  // namespace

Rgba ScoreColourMap::colour(double t) const {
  if (stops.empty()) return Rgba::hex(0x000000);
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * static_cast<double>(stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(t), stops.size() - 1);
  const std::size_t j = std::min(i + 1, stops.size() - 1);
  const double f = t - static_cast<double>(i);
  const auto mix = [f](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + f * (static_cast<double>(b) - a)));
  };
  return {mix(stops[i].r, stops[j].r), mix(stops[i].g, stops[j].g), mix(stops[i].b, stops[j].b), 255};
}

double ScoreColourMap::opacity(double t) const {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  return min_opacity + t * (max_opacity - min_opacity);
}

const LayerStyle& FigureStyle::layer(const std::string& name) const {
  for (const auto& l : layers)
    if (l.name == name) return l;
  throw std::out_of_range("figure style: no layer '" + name + "'");
}

FigureStyle parse_figure_style(const std::string& text) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    bad("document", std::string("is not JSON: ") + e.what());
  }
  FigureStyle style;
  if (!doc.contains("layers") || !doc["layers"].is_array()) bad("layers", "must be an array");
  for (std::size_t i = 0; i < doc["layers"].size(); ++i) {
    const json& l = doc["layers"][i];
    const std::string where = "layers[" + std::to_string(i) + "]";
    if (!l.is_object() || !l.contains("name") || !l["name"].is_string()) bad(where + ".name", "must be a string");
    LayerStyle s;
    s.name = l["name"].get<std::string>();
    s.label = l.value("label", s.name);
    if (!l.contains("colour")) bad(where + ".colour", "is missing");
    s.colour = parse_colour(l["colour"], where + ".colour");
    if (l.contains("fill")) s.fill = parse_colour(l["fill"], where + ".fill");
    if (l.contains("marker_outline")) s.marker_outline = parse_colour(l["marker_outline"], where + ".marker_outline");
    s.width_px = number(l, "width", 1.0, where);
    s.opacity = number(l, "opacity", 1.0, where);
    s.fill_opacity = number(l, "fill_opacity", 1.0, where);
    s.marker_px = number(l, "marker_px", 6.0, where);
    if (l.contains("dash"))
      for (const auto& d : l["dash"]) s.dash.push_back(d.get<double>());
    s.optional = l.value("optional", false);
    style.layers.push_back(std::move(s));
  }
  style.outline = parse_colour(doc.value("outline", json("#333333")), "outline");
  if (doc.contains("reasons"))
    for (const auto& [name, colour] : doc["reasons"].items())
      style.reasons[name] = parse_colour(colour, "reasons." + name);
  if (!doc.contains("score_map") || !doc["score_map"].is_object()) bad("score_map", "must be an object");
  const json& m = doc["score_map"];
  style.score_map.name = m.value("name", "viridis");
  if (!m.contains("stops") || !m["stops"].is_array() || m["stops"].size() < 2)
    bad("score_map.stops", "must list at least two colours");
  for (std::size_t i = 0; i < m["stops"].size(); ++i)
    style.score_map.stops.push_back(parse_colour(m["stops"][i], "score_map.stops[" + std::to_string(i) + "]"));
  style.score_map.decades = number(m, "decades", 3.0, "score_map");
  style.score_map.min_opacity = number(m, "min_opacity", 0.1, "score_map");
  style.score_map.max_opacity = number(m, "max_opacity", 1.0, "score_map");
  if (!(style.score_map.decades > 0.0)) bad("score_map.decades", "must be positive");
  return style;
}

const std::string& figure_style_json() {
  static const std::string text = detail::kFigureStyleJson;
  return text;
}

const FigureStyle& figure_style() {
  static const FigureStyle style = parse_figure_style(figure_style_json());
  return style;
}

}  // namespace prime::render
