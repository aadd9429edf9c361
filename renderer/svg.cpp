#include "svg.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace prime::render {

namespace {

class SvgWriter {
 public:
  explicit SvgWriter(std::string& out) : out_(out) {}

  // 0.1 px is below what any viewer shows at 1:1 and keeps dense figures small.
  void number(double v) {
    const double rounded = std::round(v * 10.0) / 10.0;
    char buf[32];
    auto [end, ec] = std::to_chars(buf, buf + sizeof buf, rounded == 0.0 ? 0.0 : rounded, std::chars_format::fixed, 1);
    if (end - buf >= 2 && end[-1] == '0' && end[-2] == '.') end -= 2;
    out_.append(buf, end);
  }
  void raw(std::string_view s) { out_.append(s); }
  void escaped(std::string_view s) {
    for (char c : s) {
      switch (c) {
        case '&': out_ += "&amp;"; break;
        case '<': out_ += "&lt;"; break;
        case '>': out_ += "&gt;"; break;
        case '"': out_ += "&quot;"; break;
        case '\'': out_ += "&apos;"; break;
        default:
          // XML 1.0 forbids most control characters even as references.
          if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r')
            out_ += ' ';
          else
            out_ += c;
      }
    }
  }
  void attribute(std::string_view name, std::string_view value) {
    out_ += ' ';
    out_.append(name);
    out_ += "=\"";
    escaped(value);
    out_ += '"';
  }
  void number_attribute(std::string_view name, double v) {
    out_ += ' ';
    out_.append(name);
    out_ += "=\"";
    number(v);
    out_ += '"';
  }
  void colour(std::string_view name, Rgba c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
    attribute(name, buf);
  }
  void opacity(std::string_view name, Rgba c) {
    if (c.a == 255) return;
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.3g", c.a / 255.0);
    attribute(name, buf);
  }
  void point_list(const std::vector<PixelPoint>& points) {
    out_ += " points=\"";
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (i) out_ += ' ';
      number(points[i].x);
      out_ += ',';
      number(points[i].y);
    }
    out_ += '"';
  }
  void data(const DataAttributes& attributes) {
    for (const auto& [key, value] : attributes) {
      out_ += " data-";
      out_ += key;
      out_ += "=\"";
      escaped(value);
      out_ += '"';
    }
  }
  void stroke(const Stroke& s, const View& view) {
    const Rgba c = with_opacity(s.color, s.opacity);
    colour("stroke", c);
    opacity("stroke-opacity", c);
    number_attribute("stroke-width", stroke_width_px(s, view));
    if (s.cap == LineCap::Round) attribute("stroke-linecap", "round");
    if (s.cap == LineCap::Square) attribute("stroke-linecap", "square");
    if (s.join == LineJoin::Round) attribute("stroke-linejoin", "round");
    if (s.join == LineJoin::Bevel) attribute("stroke-linejoin", "bevel");
    if (!s.dash.empty()) {
      out_ += " stroke-dasharray=\"";
      const auto dash = dash_px(s, view);
      for (std::size_t i = 0; i < dash.size(); ++i) {
        if (i) out_ += ' ';
        number(dash[i]);
      }
      out_ += '"';
    }
  }
  void fill(std::optional<Rgba> c, double fill_opacity) {
    if (!c) {
      attribute("fill", "none");
      return;
    }
    const Rgba f = with_opacity(*c, fill_opacity);
    colour("fill", f);
    opacity("fill-opacity", f);
  }

 private:
  std::string& out_;
};

std::vector<PixelPoint> to_pixels(const std::vector<WorldPoint>& points, const View& view) {
  std::vector<PixelPoint> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(view.to_pixel(p));
  return out;
}

struct PrimitiveWriter {
  SvgWriter& w;
  const View& view;

  void operator()(const PolylineShape& p) const {
    w.raw("<polyline");
    w.point_list(to_pixels(p.points, view));
    w.raw(" fill=\"none\"");
    w.stroke(p.stroke, view);
    w.data(p.data);
    w.raw("/>\n");
  }
  void operator()(const PolygonShape& p) const {
    w.raw("<polygon");
    w.point_list(to_pixels(p.points, view));
    w.fill(p.fill, p.fill_opacity);
    if (p.stroke) w.stroke(*p.stroke, view);
    w.data(p.data);
    w.raw("/>\n");
  }
  void operator()(const Marker& m) const {
    const PixelPoint c = view.to_pixel(m.at);
    if (m.shape == MarkerShape::Circle) {
      w.raw("<circle");
      w.number_attribute("cx", c.x);
      w.number_attribute("cy", c.y);
      w.number_attribute("r", 0.5 * m.size_px);
    } else if (m.shape == MarkerShape::Square) {
      w.raw("<rect");
      w.number_attribute("x", c.x - 0.5 * m.size_px);
      w.number_attribute("y", c.y - 0.5 * m.size_px);
      w.number_attribute("width", m.size_px);
      w.number_attribute("height", m.size_px);
    } else {
      w.raw("<polygon");
      w.point_list(marker_outline_px(m, view));
    }
    w.fill(m.fill, m.opacity);
    if (m.outline) w.stroke(*m.outline, view);
    w.data(m.data);
    w.raw("/>\n");
  }
  void operator()(const Arrow& a) const {
    const ArrowPixels g = arrow_pixels(a, view);
    w.raw("<path d=\"M");
    w.number(g.shaft_from.x);
    w.raw(" ");
    w.number(g.shaft_from.y);
    w.raw("L");
    w.number(g.shaft_to.x);
    w.raw(" ");
    w.number(g.shaft_to.y);
    for (int i = 0; i < 3; ++i) {
      w.raw(i == 0 ? "M" : "L");
      w.number(g.head[i].x);
      w.raw(" ");
      w.number(g.head[i].y);
    }
    w.raw("Z\"");
    w.fill(a.stroke.color, a.stroke.opacity);
    w.stroke(a.stroke, view);
    w.data(a.data);
    w.raw("/>\n");
  }
  void operator()(const TextLabel& t) const {
    const PixelPoint p = view.to_pixel(t.at);
    w.raw("<text");
    w.number_attribute("x", p.x);
    w.number_attribute("y", p.y);
    w.number_attribute("font-size", t.size_px);
    if (t.anchor == TextAnchor::Middle) w.attribute("text-anchor", "middle");
    if (t.anchor == TextAnchor::End) w.attribute("text-anchor", "end");
    w.fill(t.color, 1.0);
    w.data(t.data);
    w.raw(">");
    w.escaped(t.text);
    w.raw("</text>\n");
  }
};

void write_layer(SvgWriter& w, const Layer& layer, const View& view) {
  w.raw("<g");
  w.attribute("data-layer", layer.name);
  w.raw(">\n");
  const PrimitiveWriter writer{w, view};
  for (const auto& p : layer.primitives) std::visit(writer, p);
  w.raw("</g>\n");
}

// The figure's content inside an already opened <svg> element.
void write_body(SvgWriter& w, const Figure& figure) {
  const View& v = figure.view;
  if (figure.background.a > 0) {
    w.raw("<rect");
    w.attribute("data-kind", "background");
    w.number_attribute("width", v.width_px);
    w.number_attribute("height", v.height_px);
    w.fill(figure.background, 1.0);
    w.raw("/>\n");
  }
  for (const auto& layer : figure.layers) write_layer(w, layer, v);
  for (const auto& layer : overlay_layers(figure)) write_layer(w, layer, v);
}

void open_root_svg(SvgWriter& w, int width, int height) {
  w.raw("<svg");
  w.attribute("xmlns", "http://www.w3.org/2000/svg");
  w.number_attribute("width", width);
  w.number_attribute("height", height);
  char box[64];
  std::snprintf(box, sizeof box, "0 0 %d %d", width, height);
  w.attribute("viewBox", box);
  // The PNG back end draws DejaVu Sans through FreeType, unkerned: the same here, so both
  // lay labels out alike (text_width_px measures with that font).
  w.attribute("font-family", "DejaVu Sans,Verdana,sans-serif");
  w.attribute("style", "font-kerning:none");
}

void view_attributes(SvgWriter& w, const View& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.6g %.6g", v.centre_x, v.centre_y);
  w.attribute("data-centre", buf);
  std::snprintf(buf, sizeof buf, "%.6g", v.metres_per_pixel);
  w.attribute("data-metres-per-pixel", buf);
}

}  // namespace

std::string render_svg(const Figure& figure) {
  validate(figure);
  std::string out;
  out.reserve(256 + 160 * figure.primitive_count());
  SvgWriter w(out);
  w.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
  open_root_svg(w, figure.view.width_px, figure.view.height_px);
  view_attributes(w, figure.view);
  w.raw(">\n");
  write_body(w, figure);
  w.raw("</svg>\n");
  return out;
}

std::string render_svg_grid(const std::vector<Figure>& tiles, int columns) {
  if (tiles.empty()) throw std::invalid_argument("invalid figure grid: no tiles");
  if (columns <= 0) throw std::invalid_argument("invalid figure grid: columns must be positive");
  for (const auto& t : tiles) validate(t);
  const int tile_w = tiles[0].view.width_px, tile_h = tiles[0].view.height_px;
  for (std::size_t i = 1; i < tiles.size(); ++i)
    if (tiles[i].view.width_px != tile_w || tiles[i].view.height_px != tile_h)
      throw std::invalid_argument("invalid figure grid: tile " + std::to_string(i) + " differs in size from tile 0");
  const int rows = static_cast<int>((tiles.size() + static_cast<std::size_t>(columns) - 1) / static_cast<std::size_t>(columns));
  const long width = static_cast<long>(tile_w) * columns, height = static_cast<long>(tile_h) * rows;
  if (width > kMaxFigureSidePx || height > kMaxFigureSidePx)
    throw std::invalid_argument("invalid figure grid: " + std::to_string(width) + "x" + std::to_string(height) +
                                " exceeds " + std::to_string(kMaxFigureSidePx) + " px on a side");
  std::string out;
  SvgWriter w(out);
  w.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
  open_root_svg(w, static_cast<int>(width), static_cast<int>(height));
  w.raw(">\n");
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    w.raw("<svg");
    w.number_attribute("x", static_cast<double>(static_cast<int>(i) % columns * tile_w));
    w.number_attribute("y", static_cast<double>(static_cast<int>(i) / columns * tile_h));
    w.number_attribute("width", tile_w);
    w.number_attribute("height", tile_h);
    w.attribute("data-tile", std::to_string(i));
    view_attributes(w, tiles[i].view);
    w.raw(">\n");
    write_body(w, tiles[i]);
    w.raw("</svg>\n");
  }
  w.raw("</svg>\n");
  return out;
}

}  // namespace prime::render
