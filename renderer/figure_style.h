#pragma once
// The one style table of the figures (static/figure_style.json): colours, widths, markers
// and drawing order of every layer, the rejection reasons' colours and the score colour
// map. The SVG and PNG back ends draw what figure_builder makes from it; the page fetches
// the same file. It is compiled in, so a figure never depends on the working directory.
#include "figure.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace prime::render {

struct LayerStyle {
  std::string name, label;
  Rgba colour;
  std::optional<Rgba> fill;            // polygons' fill where it differs from colour
  double width_px = 1.0, opacity = 1.0, fill_opacity = 1.0, marker_px = 6.0;
  std::vector<double> dash;            // pixels
  std::optional<Rgba> marker_outline;  // the truth's end marker ring
  bool optional = false;               // not among the default layers
};

struct ScoreColourMap {
  std::string name;
  std::vector<Rgba> stops;  // low to high, evenly spaced
  double decades = 3.0;
  double min_opacity = 0.1, max_opacity = 1.0;
  // t in [0, 1]: the map's colour (stops interpolated linearly) and its opacity.
  Rgba colour(double t) const;
  double opacity(double t) const;
};

struct FigureStyle {
  std::vector<LayerStyle> layers;  // drawing order, bottom first
  Rgba outline;
  std::map<std::string, Rgba> reasons;  // by rejection reason name
  ScoreColourMap score_map;

  // Throws std::out_of_range naming the layer.
  const LayerStyle& layer(const std::string& name) const;
};

// The compiled-in table, parsed once.
const FigureStyle& figure_style();
// The table's JSON text, as the page receives it.
const std::string& figure_style_json();
// Parses a table; std::invalid_argument naming the field that is missing or wrong.
FigureStyle parse_figure_style(const std::string& json_text);

}  // namespace prime::render
