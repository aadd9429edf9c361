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

struct LegendMetrics {
  double text, pad, row, swatch, gap, width, height;
};

LegendMetrics legend_metrics(const Legend& legend) {
  LegendMetrics m;
  m.text = legend.text_px;
  m.pad = 0.6 * m.text;
  m.row = 1.5 * m.text;
  m.swatch = 2.2 * m.text;
  m.gap = 0.5 * m.text;
  double inner = 0.0;
  for (const auto& e : legend.entries)
    inner = std::max(inner, e.style == LegendStyle::Note ? text_width_px(e.label, 0.9 * m.text)
                                                         : m.swatch + m.gap + text_width_px(e.label, m.text));
  m.width = m.pad + inner + m.pad;
  m.height = 2 * m.pad + m.row * static_cast<double>(legend.entries.size());
  return m;
}

Layer legend_layer(const Legend& legend, const View& view, PixelPoint origin) {
  Layer layer{"legend", {}};
  if (legend.entries.empty()) return layer;
  const OverlayPen pen(view);
  const LegendMetrics lm = legend_metrics(legend);
  const double text = lm.text, pad = lm.pad, row = lm.row, swatch = lm.swatch, gap = lm.gap;
  PolygonShape box = pen.box(origin.x, origin.y, origin.x + lm.width, origin.y + lm.height, kOverlayPaper, box_outline());
  box.data = {{"kind", "legend-box"}};
  layer.primitives.push_back(std::move(box));
  for (std::size_t i = 0; i < legend.entries.size(); ++i) {
    const LegendEntry& e = legend.entries[i];
    const double mid_y = origin.y + pad + row * (static_cast<double>(i) + 0.5);
    const double x0 = origin.x + pad, x1 = x0 + swatch;
    if (e.style == LegendStyle::Note) {
      TextLabel note = pen.text(x0, mid_y + 0.3 * text, e.label, 0.9 * text, Rgba::hex(0x555555), TextAnchor::Start);
      note.data = {{"kind", "legend-note"}};
      layer.primitives.push_back(std::move(note));
      continue;
    }
    std::vector<Primitive> swatches;
    switch (e.style) {
      case LegendStyle::Line:
      case LegendStyle::DashedLine: {
        Stroke s;
        s.color = e.color;
        s.width = std::max(1.5, 0.25 * text);
        s.cap = LineCap::Butt;
        if (e.style == LegendStyle::DashedLine) s.dash = {0.42 * text, 0.25 * text};
        swatches.push_back(pen.line({{x0, mid_y}, {x1, mid_y}}, s));
        break;
      }
      case LegendStyle::Fill:
        swatches.push_back(pen.box(x0, mid_y - 0.4 * text, x1, mid_y + 0.4 * text, e.color, box_outline()));
        break;
      case LegendStyle::Marker: {
        Marker m;
        m.at = pen.w(0.5 * (x0 + x1), mid_y);
        m.size_px = 0.7 * text;
        m.fill = e.color;
        swatches.push_back(m);
        break;
      }
      case LegendStyle::ColourBar: {
        const std::size_t n = std::max<std::size_t>(e.ramp.size(), 1);
        for (std::size_t k = 0; k < n; ++k) {
          const double a = x0 + swatch * static_cast<double>(k) / n, b = x0 + swatch * static_cast<double>(k + 1) / n;
          swatches.push_back(pen.box(a, mid_y - 0.4 * text, b + (k + 1 < n ? 0.3 : 0.0), mid_y + 0.4 * text,
                                     e.ramp.empty() ? e.color : e.ramp[k], std::nullopt));
        }
        break;
      }
      case LegendStyle::Note: break;
    }
    for (auto& sw : swatches) {
      std::visit([&](auto& p) { p.data = {{"kind", "legend-swatch"}, {"label", e.label}}; }, sw);
      layer.primitives.push_back(std::move(sw));
    }
    TextLabel label = pen.text(x1 + gap, mid_y + 0.3 * text, e.label, text, kOverlayInk, TextAnchor::Start);
    label.data = {{"kind", "legend-label"}};
    layer.primitives.push_back(std::move(label));
  }
  return layer;
}

struct ScaleBarMetrics {
  double length_m, length_px, box_w, box_h;
  std::string label;
};

ScaleBarMetrics scale_bar_metrics(const ScaleBar& bar, const View& view) {
  ScaleBarMetrics m;
  m.length_m = bar.length_m > 0.0 ? bar.length_m : round_scale_length(view.width_m() / 5.0);
  m.length_px = m.length_m / view.metres_per_pixel;
  m.label = format_length(m.length_m);
  const double text = 12.0, pad = 6.0, tick = 5.0;
  m.box_w = std::max(m.length_px, text_width_px(m.label, text)) + 2 * pad;
  m.box_h = pad + text + 4.0 + tick + pad;
  return m;
}

Layer scale_bar_layer(const ScaleBar& bar, const View& view) {
  Layer layer{"scale-bar", {}};
  const ScaleBarMetrics sm = scale_bar_metrics(bar, view);
  const double length_m = sm.length_m, length_px = sm.length_px, box_w = sm.box_w, box_h = sm.box_h;
  const std::string& label = sm.label;
  const OverlayPen pen(view);
  const double text = 12.0, pad = 6.0, tick = 5.0;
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

Layer title_layer(const std::string& title, double text, const View& view) {
  Layer layer{"title", {}};
  const OverlayPen pen(view);
  const double pad = kTitlePadPx * text / kTitleTextPx;
  const double box_w = text_width_px(title, text) + 2 * pad, box_h = text + 2 * pad;
  const PixelPoint origin = place(Corner::TopLeft, box_w, box_h, view);
  layer.primitives.push_back(pen.box(origin.x, origin.y, origin.x + box_w, origin.y + box_h, kOverlayPaper, std::nullopt));
  TextLabel t = pen.text(origin.x + pad, origin.y + pad + 0.8 * text, title, text, kOverlayInk, TextAnchor::Start);
  t.data = {{"kind", "title"}};
  layer.primitives.front() = [&] {
    PolygonShape box = std::get<PolygonShape>(layer.primitives.front());
    box.data = {{"kind", "title-box"}};
    return box;
  }();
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
  if (const auto placement = legend_placement(figure))
    out.push_back(legend_layer(*figure.legend, figure.view, {placement->box.x0, placement->box.y0}));
  if (figure.scale_bar.visible) out.push_back(scale_bar_layer(figure.scale_bar, figure.view));
  if (!figure.title.empty()) out.push_back(title_layer(figure.title, figure.title_px, figure.view));
  return out;
}

PixelRect legend_size_px(const Legend& legend) {
  const LegendMetrics m = legend_metrics(legend);
  return {0.0, 0.0, m.width, m.height};
}

PixelRect title_box_px(const Figure& figure) {
  if (figure.title.empty()) return {};
  const double text = figure.title_px, pad = kTitlePadPx * text / kTitleTextPx;
  const double w = text_width_px(figure.title, text) + 2 * pad, h = text + 2 * pad;
  const PixelPoint o = place(Corner::TopLeft, w, h, figure.view);
  return {o.x, o.y, o.x + w, o.y + h};
}

std::optional<LegendPlacement> legend_placement(const Figure& figure) {
  if (!figure.legend || figure.legend->entries.empty()) return std::nullopt;
  const Legend& legend = *figure.legend;
  const PixelRect size = legend_size_px(legend);
  const View& view = figure.view;
  const PixelRect title = title_box_px(figure);
  const auto at = [&](Corner corner, double dy) {
    const PixelPoint o = place(corner, size.x1, size.y1, view);
    return PixelRect{o.x, o.y + dy, o.x + size.x1, o.y + dy + size.y1};
  };
  if (!legend.auto_place) {
    PixelRect box = at(legend.corner, 0.0);
    // On a narrow figure (a grid tile) a top legend would cover the title: go below it.
    const bool top = legend.corner == Corner::TopLeft || legend.corner == Corner::TopRight;
    if (top && !figure.title.empty() && box.overlaps(title)) box = at(legend.corner, title.y1 + 4.0 - box.y0);
    return LegendPlacement{box, true};
  }
  std::vector<PixelRect> obstacles;
  if (!figure.title.empty()) obstacles.push_back(title);
  if (figure.scale_bar.visible) {
    const ScaleBarMetrics sm = scale_bar_metrics(figure.scale_bar, view);
    const PixelPoint o = place(figure.scale_bar.corner, sm.box_w, sm.box_h, view);
    obstacles.push_back({o.x, o.y, o.x + sm.box_w, o.y + sm.box_h});
  }
  std::vector<PixelRect> options;
  for (Corner c : {Corner::TopRight, Corner::TopLeft, Corner::BottomRight, Corner::BottomLeft}) {
    options.push_back(at(c, 0.0));
    const bool top = c == Corner::TopLeft || c == Corner::TopRight;
    if (top && !figure.title.empty() && options.back().overlaps(title)) options.push_back(at(c, title.y1 + 4.0 - options.back().y0));
  }
  LegendPlacement best;
  double best_cost = 1e300;
  for (const PixelRect& box : options) {
    if (box.x0 < 0.0 || box.y0 < 0.0 || box.x1 > view.width_px || box.y1 > view.height_px) continue;
    std::size_t blocked = 0, covered = 0;
    for (const auto& o : obstacles) blocked += box.overlaps(o);
    for (const auto& layer : figure.layers)
      for (const auto& p : layer.primitives)
        if (primitive_meets(p, box, view)) (layer.keep_clear ? blocked : covered) += 1;
    const double cost = 1e9 * static_cast<double>(blocked) + static_cast<double>(covered);
    if (cost < best_cost) {
      best_cost = cost;
      best = {box, blocked == 0};
    }
  }
  if (best_cost == 1e300) best = {at(legend.corner, 0.0), false};  // larger than the figure
  return best;
}

namespace {

bool point_in(const PixelRect& r, PixelPoint p) { return p.x >= r.x0 && p.x <= r.x1 && p.y >= r.y0 && p.y <= r.y1; }

// Liang-Barsky: does segment a-b meet the rectangle?
bool segment_meets(PixelPoint a, PixelPoint b, const PixelRect& r) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {a.x - r.x0, r.x1 - a.x, a.y - r.y0, r.y1 - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

PixelRect grown(const PixelRect& r, double by) { return {r.x0 - by, r.y0 - by, r.x1 + by, r.y1 + by}; }

bool polyline_meets(const std::vector<WorldPoint>& points, const PixelRect& r, const View& view, bool closed) {
  if (points.empty()) return false;
  PixelPoint prev = view.to_pixel(points.front());
  if (point_in(r, prev)) return true;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const PixelPoint next = view.to_pixel(points[i]);
    if (segment_meets(prev, next, r)) return true;
    prev = next;
  }
  return closed && points.size() > 2 && segment_meets(prev, view.to_pixel(points.front()), r);
}

bool polygon_contains(const std::vector<WorldPoint>& points, PixelPoint q, const View& view) {
  bool inside = false;
  for (std::size_t i = 0, j = points.size() - 1; i < points.size(); j = i++) {
    const PixelPoint a = view.to_pixel(points[i]), b = view.to_pixel(points[j]);
    if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

struct MeetsRect {
  const PixelRect& rect;
  const View& view;
  bool operator()(const PolylineShape& p) const {
    return polyline_meets(p.points, grown(rect, 0.5 * stroke_width_px(p.stroke, view)), view, false);
  }
  bool operator()(const PolygonShape& p) const {
    const double half = p.stroke ? 0.5 * stroke_width_px(*p.stroke, view) : 0.0;
    if (polyline_meets(p.points, grown(rect, half), view, true)) return true;
    return p.fill && p.points.size() >= 3 && polygon_contains(p.points, {0.5 * (rect.x0 + rect.x1), 0.5 * (rect.y0 + rect.y1)}, view);
  }
  bool operator()(const Marker& m) const {
    const PixelPoint c = view.to_pixel(m.at);
    const double h = 0.5 * m.size_px;
    return PixelRect{c.x - h, c.y - h, c.x + h, c.y + h}.overlaps(rect);
  }
  bool operator()(const Arrow& a) const {
    const ArrowPixels g = arrow_pixels(a, view);
    const PixelRect r = grown(rect, 0.5 * stroke_width_px(a.stroke, view) + 0.5 * a.head_px);
    return segment_meets(g.shaft_from, g.head[0], r);
  }
  bool operator()(const TextLabel& t) const {
    const PixelPoint p = view.to_pixel(t.at);
    const double x0 = p.x + text_anchor_offset_px(t);
    const FigureFont& font = FigureFont::instance();
    return PixelRect{x0, p.y - font.ascent_px(t.size_px), x0 + text_width_px(t.text, t.size_px),
                     p.y + font.descent_px(t.size_px)}
        .overlaps(rect);
  }
};

}  // namespace

bool primitive_meets(const Primitive& primitive, const PixelRect& rect, const View& view) {
  return std::visit(MeetsRect{rect, view}, primitive);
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
