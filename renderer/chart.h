#pragma once
// Plots of experiment results (metric against drop rate, metric per ablation variant) as
// ordinary Figures, so the same SVG and PNG back ends draw them. World units are pixels
// here (one world unit per pixel, y up); nothing about scenes is involved.
#include "renderer/figure.h"

#include <optional>
#include <string>
#include <vector>

namespace prime::render {

struct ChartSeries {
  std::string name;
  Rgba color;
  std::vector<double> values;  // one per category / x position
};

struct ChartSpec {
  std::string title;
  std::string x_label, y_label;
  std::vector<std::string> categories;  // x tick labels; lines: positions 0..n-1 evenly spaced
  std::vector<ChartSeries> series;
  int width_px = 720, height_px = 440;
  std::optional<double> y_min, y_max;  // default: 0 (or the data's minimum if negative) .. a round value above the maximum
  std::string y_format = "%.2f";       // printf format of the y tick labels
};

// Colours for series, in order (colour-blind friendly).
Rgba series_colour(std::size_t i);

// Lines with markers, one per series; a NaN value is a position not measured (no marker; the
// line joins the values on either side: validation every other epoch). Throws
// std::invalid_argument when a series has not one value per category, a value is infinite,
// or there is no category.
Figure line_chart(const ChartSpec& spec);
// Grouped bars: per category, one bar per series (every value finite).
Figure bar_chart(const ChartSpec& spec);

}  // namespace prime::render
