#pragma once
// A figure as plain values: a view onto the world plane, an ordered stack of named layers
// of styled primitives in world coordinates (metres), a legend and a scale bar. The SVG
// and PNG back ends draw the same Figure to the same pixel places; neither knows about
// scenes or candidates (renderer/figure_builder.h turns those into figures).
//
// World -> pixel mapping, shared by both back ends (View::to_pixel):
//   px = (x - centre_x) / metres_per_pixel + width_px / 2
//   py = height_px / 2 - (y - centre_y) / metres_per_pixel
// Pixel coordinates are continuous, origin at the top-left corner of the image, y down;
// pixel (i, j) covers [i, i + 1) x [j, j + 1), so a world point lands in pixel
// (floor(px), floor(py)). World y points up, image y points down.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace prime::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;

  // 0xRRGGBB.
  static constexpr Rgba hex(std::uint32_t rgb, std::uint8_t alpha = 255) {
    return {static_cast<std::uint8_t>(rgb >> 16), static_cast<std::uint8_t>(rgb >> 8), static_cast<std::uint8_t>(rgb),
            alpha};
  }
  friend bool operator==(const Rgba&, const Rgba&) = default;
};

struct WorldPoint {
  double x = 0.0, y = 0.0;  // metres
};

struct PixelPoint {
  double x = 0.0, y = 0.0;  // pixels, see the mapping above
};

inline constexpr int kMaxFigureSidePx = 8192;

// The world rectangle shown and the image size. Stored as centre + scale so that a fixed
// metres-per-pixel makes figures of different scenes comparable.
struct View {
  double centre_x = 0.0, centre_y = 0.0;
  double metres_per_pixel = 0.0;
  int width_px = 0, height_px = 0;

  // The smallest scale that shows [min, max] whole (aspect ratio kept), centred on it.
  static View fit(WorldPoint min, WorldPoint max, int width_px, int height_px);
  static View centred(WorldPoint centre, double metres_per_pixel, int width_px, int height_px);

  PixelPoint to_pixel(WorldPoint p) const {
    return {(p.x - centre_x) / metres_per_pixel + 0.5 * width_px, 0.5 * height_px - (p.y - centre_y) / metres_per_pixel};
  }
  WorldPoint to_world(PixelPoint p) const {
    return {centre_x + (p.x - 0.5 * width_px) * metres_per_pixel, centre_y + (0.5 * height_px - p.y) * metres_per_pixel};
  }
  double width_m() const { return width_px * metres_per_pixel; }
  double height_m() const { return height_px * metres_per_pixel; }
};

enum class Unit { Pixels, Metres };
enum class LineJoin { Round, Miter, Bevel };
enum class LineCap { Butt, Round, Square };

struct Stroke {
  Rgba color;
  double width = 1.0;
  Unit width_unit = Unit::Pixels;
  double opacity = 1.0;       // multiplies color.a
  std::vector<double> dash;   // on, off, on, off... lengths in width_unit; empty: solid
  LineJoin join = LineJoin::Round;
  LineCap cap = LineCap::Round;
};

// Written to SVG as data-KEY="value"; keys are lower-case letters, digits, '-' and '_'.
using DataAttributes = std::map<std::string, std::string>;

struct PolylineShape {
  std::vector<WorldPoint> points;  // at least two
  Stroke stroke;
  DataAttributes data;
};

// Simple polygon (concave allowed), implicitly closed, first vertex not repeated.
struct PolygonShape {
  std::vector<WorldPoint> points;  // at least three
  std::optional<Rgba> fill;
  double fill_opacity = 1.0;
  std::optional<Stroke> stroke;
  DataAttributes data;
};

enum class MarkerShape { Circle, Square, Triangle };

struct Marker {
  WorldPoint at;
  MarkerShape shape = MarkerShape::Circle;
  double size_px = 6.0;  // diameter, side, or triangle height
  Rgba fill;
  double opacity = 1.0;
  std::optional<Stroke> outline;  // width in pixels only
  DataAttributes data;
};

struct Arrow {
  WorldPoint from, to;  // the head sits at `to`
  Stroke stroke;
  double head_px = 8.0;  // head length; its width is the same
  DataAttributes data;
};

enum class TextAnchor { Start, Middle, End };

struct TextLabel {
  WorldPoint at;  // left end, middle or right end of the baseline, by anchor
  std::string text;
  double size_px = 12.0;  // em size of DejaVu Sans (capitals are 0.73 em tall)
  Rgba color;
  TextAnchor anchor = TextAnchor::Start;
  DataAttributes data;
};

using Primitive = std::variant<PolylineShape, PolygonShape, Marker, Arrow, TextLabel>;

struct Layer {
  std::string name;
  std::vector<Primitive> primitives;  // drawn in order
  // The figure's subject (target, truth, chosen modes): an auto-placed legend never
  // covers any of these primitives.
  bool keep_clear = false;
};

// Colour bar: `ramp` drawn left to right as equal boxes, labelled `label` (its ends' values
// are part of the label). Note: `label` alone, no swatch.
enum class LegendStyle { Line, DashedLine, Fill, Marker, ColourBar, Note };
enum class Corner { TopLeft, TopRight, BottomLeft, BottomRight };

struct LegendEntry {
  Rgba color;
  LegendStyle style = LegendStyle::Line;
  std::string label;
  std::vector<Rgba> ramp = {};  // ColourBar only, low to high
};

struct Legend {
  std::vector<LegendEntry> entries;
  Corner corner = Corner::TopRight;
  double text_px = 12.0;
  // Placed by legend_placement's rule instead of at `corner`.
  bool auto_place = false;
};

// Pixel rectangle [x0, x1] x [y0, y1], y down.
struct PixelRect {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  bool overlaps(const PixelRect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

struct ScaleBar {
  bool visible = false;
  double length_m = 0.0;  // 0: a round length near a fifth of the view width
  Corner corner = Corner::BottomLeft;
};

struct Figure {
  View view;
  Rgba background = Rgba::hex(0xffffff);
  std::vector<Layer> layers;  // drawn bottom to top
  std::optional<Legend> legend;
  ScaleBar scale_bar;
  std::string title;  // caption in the top-left corner; empty: none
  double title_px = 14.0;

  // The layer with this name, appended at the top when absent.
  Layer& layer(const std::string& name);
  std::size_t primitive_count() const;
};

// Throws std::invalid_argument naming the offending field ("view.width_px",
// "layers[2] 'map' primitive 5: points[3].x"...): sizes outside 1..8192, a scale that is
// not positive and finite, non-finite coordinates or widths, polylines with fewer than two
// points, polygons with fewer than three, bad data-attribute keys.
void validate(const Figure& figure);

// The legend, the scale bar and the title as ordinary layers ("legend", "scale-bar",
// "title"), laid out in pixels and mapped back to world coordinates, so that both back
// ends draw them like any other layer. Drawn after figure.layers.
std::vector<Layer> overlay_layers(const Figure& figure);

// Where the legend goes. With auto_place: the corner (top corners also just below the
// title) that overlaps neither the title nor the scale bar nor any primitive of a
// keep_clear layer and, among those, covers the fewest other primitives; `clear` says
// one was found (otherwise the corner with the fewest conflicts, and a builder that
// fits its own view should make room, see legend_size_px). Without auto_place: `corner`.
struct LegendPlacement {
  PixelRect box;
  bool clear = true;
};
std::optional<LegendPlacement> legend_placement(const Figure& figure);
// Width and height the legend's box takes, in pixels (x1, y1 of a box at the origin).
PixelRect legend_size_px(const Legend& legend);
// The title's box (empty rectangle without a title).
PixelRect title_box_px(const Figure& figure);
// Whether the primitive's ink (stroke width and marker size included) meets the rectangle.
bool primitive_meets(const Primitive& primitive, const PixelRect& rect, const View& view);

double stroke_width_px(const Stroke& stroke, const View& view);
// Dash lengths in pixels.
std::vector<double> dash_px(const Stroke& stroke, const View& view);
// Width of a label in the figure font (DejaVu Sans, renderer/text_font.h), unkerned.
double text_width_px(std::string_view text, double size_px);
// Horizontal offset of the label's left end from its anchor point, in pixels.
double text_anchor_offset_px(const TextLabel& label);
// Colour with `opacity` folded into its alpha.
Rgba with_opacity(Rgba color, double opacity);

// Shapes whose pixel geometry both back ends must agree on.
struct ArrowPixels {
  PixelPoint shaft_from, shaft_to;  // shaft_to is the middle of the head's base
  PixelPoint head[3];               // tip, then the two base corners
};
ArrowPixels arrow_pixels(const Arrow& arrow, const View& view);
// Square and triangle outlines (triangle pointing up, centroid at the marker's place);
// empty for circles, which are drawn from centre and radius.
std::vector<PixelPoint> marker_outline_px(const Marker& marker, const View& view);

// A round length (1, 2 or 5 times a power of ten) near `target_m`.
double round_scale_length(double target_m);

}  // namespace prime::render
