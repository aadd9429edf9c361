#include "renderer/chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::render {

Rgba series_colour(std::size_t i) {
  static constexpr std::uint32_t palette[] = {0x0072b2, 0xd55e00, 0x009e73, 0xcc79a7, 0xe69f00, 0x56b4e9, 0x000000, 0xf0e442};
  return Rgba::hex(palette[i % (sizeof palette / sizeof palette[0])]);
}

namespace {

Stroke solid(Rgba color, double width) {
  Stroke s;
  s.color = color;
  s.width = width;
  return s;
}

struct PlotArea {
  double left, right, bottom, top;  // world (= pixel) coordinates, y up
  double y_min, y_max;
  double y_to_world(double v) const { return bottom + (v - y_min) / (y_max - y_min) * (top - bottom); }
};

double round_up(double v) {
  if (!(v > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= v) return m * p;
  return 10 * p;
}

void check(const ChartSpec& spec, bool gaps) {
  if (spec.categories.empty()) throw std::invalid_argument("chart: no category");
  for (const auto& s : spec.series) {
    if (s.values.size() != spec.categories.size())
      throw std::invalid_argument("chart: series '" + s.name + "' has " + std::to_string(s.values.size()) + " values for " +
                                  std::to_string(spec.categories.size()) + " categories");
    for (double v : s.values)
      if (std::isinf(v) || (std::isnan(v) && !gaps))
        throw std::invalid_argument("chart: series '" + s.name + "' has a non-finite value");
  }
}

// Frame, axes, y grid and tick labels, axis labels, legend; returns the plot area.
PlotArea frame(Figure& fig, const ChartSpec& spec, LegendStyle legend_style) {
  fig.view = View::centred({spec.width_px / 2.0, spec.height_px / 2.0}, 1.0, spec.width_px, spec.height_px);
  fig.title = spec.title;
  double lo = 0.0, hi = 0.0;
  for (const auto& s : spec.series)
    for (double v : s.values)
      if (!std::isnan(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  PlotArea a{72.0, spec.width_px - 170.0, 56.0, spec.height_px - 64.0, spec.y_min.value_or(lo), 0.0};
  a.y_max = spec.y_max.value_or(round_up(hi * 1.05));
  if (!(a.y_max > a.y_min)) a.y_max = a.y_min + 1.0;
  Layer& axes = fig.layer("axes");
  const Rgba ink = Rgba::hex(0x222222), grid = Rgba::hex(0xdddddd);
  const int ticks = 5;
  for (int i = 0; i <= ticks; ++i) {
    const double v = a.y_min + (a.y_max - a.y_min) * i / ticks;
    const double y = a.y_to_world(v);
    axes.primitives.push_back(PolylineShape{{{a.left, y}, {a.right, y}}, solid(i == 0 ? ink : grid, 1.0), {}});
    char buf[32];
    std::snprintf(buf, sizeof buf, spec.y_format.c_str(), v);
    axes.primitives.push_back(TextLabel{{a.left - 6, y - 4}, buf, 11.0, ink, TextAnchor::End, {}});
  }
  axes.primitives.push_back(PolylineShape{{{a.left, a.bottom}, {a.left, a.top}}, solid(ink, 1.0), {}});
  axes.primitives.push_back(TextLabel{{(a.left + a.right) / 2, 14}, spec.x_label, 12.0, ink, TextAnchor::Middle, {}});
  axes.primitives.push_back(TextLabel{{8, a.top + 16}, spec.y_label, 12.0, ink, TextAnchor::Start, {}});
  Legend legend;
  legend.corner = Corner::TopRight;
  for (const auto& s : spec.series) legend.entries.push_back({s.color, legend_style, s.name});
  fig.legend = legend;
  return a;
}

void category_label(Figure& fig, double x, const PlotArea& a, const std::string& text) {
  fig.layer("axes").primitives.push_back(TextLabel{{x, a.bottom - 18}, text, 11.0, Rgba::hex(0x222222), TextAnchor::Middle, {}});
}

}  // namespace

Figure line_chart(const ChartSpec& spec) {
  check(spec, true);
  Figure fig;
  const PlotArea a = frame(fig, spec, LegendStyle::Line);
  const std::size_t n = spec.categories.size();
  const auto x_of = [&](std::size_t i) {
    return n == 1 ? (a.left + a.right) / 2 : a.left + 20 + (a.right - a.left - 40) * static_cast<double>(i) / (n - 1);
  };
  for (std::size_t i = 0; i < n; ++i) category_label(fig, x_of(i), a, spec.categories[i]);
  Layer& lines = fig.layer("series");
  for (const auto& s : spec.series) {
    // NaN: not measured there; the line joins the measured values on either side.
    PolylineShape line{{}, solid(s.color, 2.0), {{"series", s.name}}};
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isnan(s.values[i])) line.points.push_back({x_of(i), a.y_to_world(s.values[i])});
    if (line.points.size() >= 2) lines.primitives.push_back(line);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(s.values[i])) continue;
      char value[32];
      std::snprintf(value, sizeof value, "%.4g", s.values[i]);
      lines.primitives.push_back(Marker{{x_of(i), a.y_to_world(s.values[i])}, MarkerShape::Circle, 6.0, s.color, 1.0,
                                        std::nullopt, {{"series", s.name}, {"category", spec.categories[i]}, {"value", value}}});
    }
  }
  return fig;
}

Figure bar_chart(const ChartSpec& spec) {
  check(spec, false);
  Figure fig;
  const PlotArea a = frame(fig, spec, LegendStyle::Fill);
  const std::size_t n = spec.categories.size(), m = std::max<std::size_t>(1, spec.series.size());
  const double slot = (a.right - a.left) / static_cast<double>(n);
  const double bar = slot * 0.8 / static_cast<double>(m);
  Layer& bars = fig.layer("series");
  for (std::size_t i = 0; i < n; ++i) {
    const double x0 = a.left + slot * static_cast<double>(i) + slot * 0.1;
    category_label(fig, x0 + slot * 0.4, a, spec.categories[i]);
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const auto& s = spec.series[k];
      const double l = x0 + bar * static_cast<double>(k), r = l + bar * 0.9;
      const double y0 = a.y_to_world(std::max(a.y_min, 0.0)), y1 = a.y_to_world(s.values[i]);
      if (std::abs(y1 - y0) < 0.5) continue;
      char value[32];
      std::snprintf(value, sizeof value, "%.4g", s.values[i]);
      bars.primitives.push_back(PolygonShape{{{l, y0}, {r, y0}, {r, y1}, {l, y1}}, s.color, 1.0, std::nullopt,
                                             {{"series", s.name}, {"category", spec.categories[i]}, {"value", value}}});
    }
  }
  return fig;
}

}  // namespace prime::render
