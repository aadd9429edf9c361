#include "figure.h"

#include "text_font.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::render {

namespace {

constexpr double kOverlayMarginPx = 10.0;
constexpr double kTitleTextPx = 14.0, kTitlePadPx = 5.0;
constexpr double kTitleBoxHeightPx = kTitleTextPx + 2 * kTitlePadPx;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument("invalid figure: " + where + " " + what);
}

void check_finite(double v, const std::string& where) {
  if (!std::isfinite(v)) fail(where, "is not finite");
}

void check_point(const WorldPoint& p, const std::string& where) {
  check_finite(p.x, where + ".x");
  check_finite(p.y, where + ".y");
}

void check_points(const std::vector<WorldPoint>& points, const std::string& where) {
  for (std::size_t i = 0; i < points.size(); ++i) check_point(points[i], where + ".points[" + std::to_string(i) + "]");
}

void check_opacity(double v, const std::string& where) {
  if (!(v >= 0.0 && v <= 1.0)) fail(where, "must lie in [0, 1]");
}

void check_stroke(const Stroke& s, const std::string& where) {
  if (!(std::isfinite(s.width) && s.width > 0.0)) fail(where + ".width", "must be positive and finite");
  check_opacity(s.opacity, where + ".opacity");
  double total = 0.0;
  for (std::size_t i = 0; i < s.dash.size(); ++i) {
    if (!(std::isfinite(s.dash[i]) && s.dash[i] >= 0.0))
      fail(where + ".dash[" + std::to_string(i) + "]", "must be non-negative and finite");
    total += s.dash[i];
  }
  if (!s.dash.empty() && total <= 0.0) fail(where + ".dash", "must have a positive total length");
}

void check_data(const DataAttributes& data, const std::string& where) {
  for (const auto& [key, value] : data) {
    if (key.empty()) fail(where + ".data", "has an empty key");
    for (char c : key)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_'))
        fail(where + ".data key '" + key + "'", "may hold only a-z, 0-9, '-' and '_'");
  }
}

void check_size(double v, const std::string& where) {
  if (!(std::isfinite(v) && v > 0.0)) fail(where, "must be positive and finite");
}

struct PrimitiveChecker {
  std::string where;
  void operator()(const PolylineShape& p) const {
    if (p.points.size() < 2)
      fail(where + ".points", "has " + std::to_string(p.points.size()) + " points; a polyline needs at least 2");
    check_points(p.points, where);
    check_stroke(p.stroke, where + ".stroke");
    check_data(p.data, where);
  }
  void operator()(const PolygonShape& p) const {
    if (p.points.size() < 3)
      fail(where + ".points", "has " + std::to_string(p.points.size()) + " points; a polygon needs at least 3");
    check_points(p.points, where);
    check_opacity(p.fill_opacity, where + ".fill_opacity");
    if (p.stroke) check_stroke(*p.stroke, where + ".stroke");
    check_data(p.data, where);
  }
  void operator()(const Marker& m) const {
    check_point(m.at, where + ".at");
    check_size(m.size_px, where + ".size_px");
    check_opacity(m.opacity, where + ".opacity");
    if (m.outline) check_stroke(*m.outline, where + ".outline");
    check_data(m.data, where);
  }
  void operator()(const Arrow& a) const {
    check_point(a.from, where + ".from");
    check_point(a.to, where + ".to");
    check_stroke(a.stroke, where + ".stroke");
    check_size(a.head_px, where + ".head_px");
    check_data(a.data, where);
  }
  void operator()(const TextLabel& t) const {
    check_point(t.at, where + ".at");
    check_size(t.size_px, where + ".size_px");
    check_data(t.data, where);
  }
};

std::string format_length(double metres) {
  char buf[32];
  if (metres >= 1000.0)
    std::snprintf(buf, sizeof buf, "%g km", metres / 1000.0);
  else
    std::snprintf(buf, sizeof buf, "%g m", metres);
  return buf;
}

// Builds overlay primitives in pixel coordinates and stores them in world coordinates.
class OverlayPen {
 public:
  explicit OverlayPen(const View& view) : view_(view) {}
  WorldPoint w(double px, double py) const { return view_.to_world({px, py}); }

  PolygonShape box(double x0, double y0, double x1, double y1, Rgba fill, std::optional<Stroke> outline) const {
    PolygonShape p;
    p.points = {w(x0, y0), w(x1, y0), w(x1, y1), w(x0, y1)};
    p.fill = fill;
    p.stroke = std::move(outline);
    return p;
  }
  PolylineShape line(std::vector<PixelPoint> pts, Stroke stroke) const {
    PolylineShape l;
    for (const auto& p : pts) l.points.push_back(w(p.x, p.y));
    l.stroke = std::move(stroke);
    return l;
  }
  TextLabel text(double px, double py, std::string s, double size, Rgba color, TextAnchor anchor) const {
    TextLabel t;
    t.at = w(px, py);
    t.text = std::move(s);
    t.size_px = size;
    t.color = color;
    t.anchor = anchor;
    return t;
  }

 private:
  View view_;
};

// Top-left corner of a box of this size placed in `corner`.
PixelPoint place(Corner corner, double box_w, double box_h, const View& view) {
  const bool right = corner == Corner::TopRight || corner == Corner::BottomRight;
  const bool bottom = corner == Corner::BottomLeft || corner == Corner::BottomRight;
  return {right ? view.width_px - kOverlayMarginPx - box_w : kOverlayMarginPx,
          bottom ? view.height_px - kOverlayMarginPx - box_h : kOverlayMarginPx};
}

const Rgba kOverlayInk = Rgba::hex(0x222222);
const Rgba kOverlayPaper = Rgba::hex(0xffffff, 225);

Stroke box_outline() {
  Stroke s;
  s.color = Rgba::hex(0x999999);
  s.width = 1.0;
  s.join = LineJoin::Miter;
  return s;
}

Layer legend_layer(const Legend& legend, const View& view, double title_width_px) {
  Layer layer{"legend", {}};
  if (legend.entries.empty()) return layer;
  const OverlayPen pen(view);
  const double text = legend.text_px;
  const double pad = 0.6 * text, row = 1.5 * text, swatch = 2.2 * text, gap = 0.5 * text;
  double label_w = 0.0;
  for (const auto& e : legend.entries) label_w = std::max(label_w, text_width_px(e.label, text));
  const double box_w = pad + swatch + gap + label_w + pad;
  const double box_h = 2 * pad + row * static_cast<double>(legend.entries.size());
  PixelPoint origin = place(legend.corner, box_w, box_h, view);
  // On a narrow figure (a grid tile) a top legend would cover the title: go below it.
  const bool top = legend.corner == Corner::TopLeft || legend.corner == Corner::TopRight;
  if (top && title_width_px > 0.0 && origin.x < kOverlayMarginPx + title_width_px + 4.0)
    origin.y += kTitleBoxHeightPx + 4.0;
  layer.primitives.push_back(pen.box(origin.x, origin.y, origin.x + box_w, origin.y + box_h, kOverlayPaper, box_outline()));
  for (std::size_t i = 0; i < legend.entries.size(); ++i) {
    const LegendEntry& e = legend.entries[i];
    const double mid_y = origin.y + pad + row * (static_cast<double>(i) + 0.5);
    const double x0 = origin.x + pad, x1 = x0 + swatch;
    Primitive sw;
    switch (e.style) {
      case LegendStyle::Line:
      case LegendStyle::DashedLine: {
        Stroke s;
        s.color = e.color;
        s.width = 3.0;
        s.cap = LineCap::Butt;
        if (e.style == LegendStyle::DashedLine) s.dash = {5.0, 3.0};
        sw = pen.line({{x0, mid_y}, {x1, mid_y}}, s);
        break;
      }
      case LegendStyle::Fill:
        sw = pen.box(x0, mid_y - 0.4 * text, x1, mid_y + 0.4 * text, e.color, box_outline());
        break;
      case LegendStyle::Marker: {
        Marker m;
        m.at = pen.w(0.5 * (x0 + x1), mid_y);
        m.size_px = 0.7 * text;
        m.fill = e.color;
        sw = m;
        break;
      }
    }
    std::visit([&](auto& p) { p.data = {{"kind", "legend-swatch"}, {"label", e.label}}; }, sw);
    layer.primitives.push_back(std::move(sw));
    TextLabel label = pen.text(x1 + gap, mid_y + 0.3 * text, e.label, text, kOverlayInk, TextAnchor::Start);
    label.data = {{"kind", "legend-label"}};
    layer.primitives.push_back(std::move(label));
  }
  return layer;
}

Layer scale_bar_layer(const ScaleBar& bar, const View& view) {
  Layer layer{"scale-bar", {}};
  const double length_m = bar.length_m > 0.0 ? bar.length_m : round_scale_length(view.width_m() / 5.0);
  const double length_px = length_m / view.metres_per_pixel;
  const OverlayPen pen(view);
  const double text = 12.0, pad = 6.0, tick = 5.0;
  const std::string label = format_length(length_m);
  const double box_w = std::max(length_px, text_width_px(label, text)) + 2 * pad;
  const double box_h = pad + text + 4.0 + tick + pad;
  const PixelPoint origin = place(bar.corner, box_w, box_h, view);
  layer.primitives.push_back(pen.box(origin.x, origin.y, origin.x + box_w, origin.y + box_h, kOverlayPaper, std::nullopt));
  const double x0 = origin.x + 0.5 * (box_w - length_px), x1 = x0 + length_px;
  const double y = origin.y + box_h - pad;
  Stroke s;
  s.color = kOverlayInk;
  s.width = 2.0;
  s.cap = LineCap::Butt;
  s.join = LineJoin::Miter;
  PolylineShape line = pen.line({{x0, y - tick}, {x0, y}, {x1, y}, {x1, y - tick}}, s);
  char metres[32];
  std::snprintf(metres, sizeof metres, "%g", length_m);
  line.data = {{"kind", "scale-bar"}, {"metres", metres}};
  layer.primitives.push_back(std::move(line));
  TextLabel t = pen.text(0.5 * (x0 + x1), origin.y + pad + 0.8 * text, label, text, kOverlayInk, TextAnchor::Middle);
  t.data = {{"kind", "scale-label"}};
  layer.primitives.push_back(std::move(t));
  return layer;
}

Layer title_layer(const std::string& title, const View& view) {
  Layer layer{"title", {}};
  const OverlayPen pen(view);
  const double text = kTitleTextPx, pad = kTitlePadPx;
  const double box_w = text_width_px(title, text) + 2 * pad, box_h = kTitleBoxHeightPx;
  const PixelPoint origin = place(Corner::TopLeft, box_w, box_h, view);
  layer.primitives.push_back(pen.box(origin.x, origin.y, origin.x + box_w, origin.y + box_h, kOverlayPaper, std::nullopt));
  TextLabel t = pen.text(origin.x + pad, origin.y + pad + 0.8 * text, title, text, kOverlayInk, TextAnchor::Start);
  t.data = {{"kind", "title"}};
  layer.primitives.push_back(std::move(t));
  return layer;
}

}  // namespace

View View::fit(WorldPoint min, WorldPoint max, int width_px, int height_px) {
  View v;
  v.width_px = width_px;
  v.height_px = height_px;
  v.centre_x = 0.5 * (min.x + max.x);
  v.centre_y = 0.5 * (min.y + max.y);
  const double w = std::max(max.x - min.x, 1e-6), h = std::max(max.y - min.y, 1e-6);
  v.metres_per_pixel = std::max(w / std::max(width_px, 1), h / std::max(height_px, 1));
  return v;
}

View View::centred(WorldPoint centre, double metres_per_pixel, int width_px, int height_px) {
  return {centre.x, centre.y, metres_per_pixel, width_px, height_px};
}

Layer& Figure::layer(const std::string& name) {
  for (auto& l : layers)
    if (l.name == name) return l;
  layers.push_back({name, {}});
  return layers.back();
}

std::size_t Figure::primitive_count() const {
  std::size_t n = 0;
  for (const auto& l : layers) n += l.primitives.size();
  return n;
}

void validate(const Figure& figure) {
  const View& v = figure.view;
  if (v.width_px <= 0 || v.width_px > kMaxFigureSidePx)
    fail("view.width_px", "is " + std::to_string(v.width_px) + "; it must lie in 1.." + std::to_string(kMaxFigureSidePx));
  if (v.height_px <= 0 || v.height_px > kMaxFigureSidePx)
    fail("view.height_px", "is " + std::to_string(v.height_px) + "; it must lie in 1.." + std::to_string(kMaxFigureSidePx));
  check_finite(v.centre_x, "view.centre_x");
  check_finite(v.centre_y, "view.centre_y");
  if (!(std::isfinite(v.metres_per_pixel) && v.metres_per_pixel > 0.0))
    fail("view.metres_per_pixel", "must be positive and finite");
  for (std::size_t l = 0; l < figure.layers.size(); ++l) {
    const Layer& layer = figure.layers[l];
    const std::string where = "layers[" + std::to_string(l) + "] '" + layer.name + "'";
    if (layer.name.empty()) fail(where, "has no name");
    for (std::size_t i = 0; i < layer.primitives.size(); ++i)
      std::visit(PrimitiveChecker{where + " primitive " + std::to_string(i)}, layer.primitives[i]);
  }
  if (figure.legend) {
    check_size(figure.legend->text_px, "legend.text_px");
  }
  if (!(std::isfinite(figure.scale_bar.length_m) && figure.scale_bar.length_m >= 0.0))
    fail("scale_bar.length_m", "must be non-negative and finite");
}

std::vector<Layer> overlay_layers(const Figure& figure) {
  std::vector<Layer> out;
  const double title_width = figure.title.empty() ? 0.0 : text_width_px(figure.title, kTitleTextPx) + 2 * kTitlePadPx;
  if (figure.legend && !figure.legend->entries.empty())
    out.push_back(legend_layer(*figure.legend, figure.view, title_width));
  if (figure.scale_bar.visible) out.push_back(scale_bar_layer(figure.scale_bar, figure.view));
  if (!figure.title.empty()) out.push_back(title_layer(figure.title, figure.view));
  return out;
}

double stroke_width_px(const Stroke& stroke, const View& view) {
  return stroke.width_unit == Unit::Metres ? stroke.width / view.metres_per_pixel : stroke.width;
}

std::vector<double> dash_px(const Stroke& stroke, const View& view) {
  std::vector<double> out = stroke.dash;
  if (stroke.width_unit == Unit::Metres)
    for (double& d : out) d /= view.metres_per_pixel;
  return out;
}

double text_width_px(std::string_view text, double size_px) { return FigureFont::instance().advance_px(text, size_px); }

double text_anchor_offset_px(const TextLabel& label) {
  switch (label.anchor) {
    case TextAnchor::Start: return 0.0;
    case TextAnchor::Middle: return -0.5 * text_width_px(label.text, label.size_px);
    case TextAnchor::End: return -text_width_px(label.text, label.size_px);
  }
  return 0.0;
}

Rgba with_opacity(Rgba color, double opacity) {
  color.a = static_cast<std::uint8_t>(std::lround(color.a * std::clamp(opacity, 0.0, 1.0)));
  return color;
}

ArrowPixels arrow_pixels(const Arrow& arrow, const View& view) {
  const PixelPoint a = view.to_pixel(arrow.from), b = view.to_pixel(arrow.to);
  const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
  const double ux = length > 0.0 ? dx / length : 1.0, uy = length > 0.0 ? dy / length : 0.0;
  const double head = arrow.head_px, half = 0.5 * arrow.head_px;
  const PixelPoint base{b.x - ux * head, b.y - uy * head};
  ArrowPixels out;
  out.shaft_from = length > head ? a : base;
  out.shaft_to = base;
  out.head[0] = b;
  out.head[1] = {base.x - uy * half, base.y + ux * half};
  out.head[2] = {base.x + uy * half, base.y - ux * half};
  return out;
}

std::vector<PixelPoint> marker_outline_px(const Marker& marker, const View& view) {
  const PixelPoint c = view.to_pixel(marker.at);
  const double s = marker.size_px;
  switch (marker.shape) {
    case MarkerShape::Circle: return {};
    case MarkerShape::Square:
      return {{c.x - 0.5 * s, c.y - 0.5 * s}, {c.x + 0.5 * s, c.y - 0.5 * s}, {c.x + 0.5 * s, c.y + 0.5 * s},
              {c.x - 0.5 * s, c.y + 0.5 * s}};
    case MarkerShape::Triangle: {
      const double half_base = s / std::sqrt(3.0);  // equilateral with height s
      return {{c.x, c.y - 2.0 * s / 3.0}, {c.x + half_base, c.y + s / 3.0}, {c.x - half_base, c.y + s / 3.0}};
    }
  }
  return {};
}

double round_scale_length(double target_m) {
  if (!(target_m > 0.0)) return 1.0;
  const double power = std::pow(10.0, std::floor(std::log10(target_m)));
  for (double step : {5.0, 2.0, 1.0})
    if (step * power <= target_m) return step * power;
  return power;
}

}  // namespace prime::render
