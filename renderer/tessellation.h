#pragma once
// Turns strokes, fills and markers into triangles in pixel coordinates, for the GL back
// end. Every primitive gets one depth value and the depth test (GL_LESS) rejects a second
// hit on the same sample, so the overlapping parts of a stroke (joins, caps, the inner
// side of tight turns) blend once, as an SVG stroke does.
#include "figure.h"

#include <array>
#include <cstdint>
#include <vector>

namespace prime::render {

struct GlVertex {
  float x, y, z;  // pixels; z in [0, 1], smaller is nearer
  std::uint8_t rgba[4];
  float u = -1.0f, v = -1.0f;  // texel in the text atlas; negative: solid colour
};

// Indexed triangles: strips of a stroke share their vertices.
class TriangleMesh {
 public:
  // Subsequent triangles belong to one primitive of this colour and depth.
  void begin_primitive(Rgba colour, float depth) {
    colour_ = colour;
    depth_ = depth;
  }
  void set_colour(Rgba colour) { colour_ = colour; }
  Rgba colour() const { return colour_; }
  void triangle(PixelPoint a, PixelPoint b, PixelPoint c);
  std::uint32_t vertex(PixelPoint p);
  // A vertex whose alpha is multiplied by the text atlas's coverage at texel (u, v).
  std::uint32_t textured_vertex(PixelPoint p, float u, float v);
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) { indices_.insert(indices_.end(), {a, b, c}); }
  const std::vector<GlVertex>& vertices() const { return vertices_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }
  std::size_t triangle_count() const { return indices_.size() / 3; }
  void clear() {
    vertices_.clear();
    indices_.clear();
  }

 private:
  std::vector<GlVertex> vertices_;
  std::vector<std::uint32_t> indices_;
  Rgba colour_;
  float depth_ = 0.5f;
};

// Runs of gentle turns (under 30 degrees) become one strip with mitred offsets, which at
// those angles stays within a few hundredths of the width of a round join; sharper turns
// get the join asked for. Vertices closer than a tenth of a pixel to the simplified line
// are dropped first (Douglas-Peucker): dense trajectories cost far fewer triangles.
// Strokes below one pixel are drawn one pixel wide with the alpha scaled by their width,
// which is about what a coverage-based rasteriser (an SVG viewer) shows for them.
void stroke_polyline(TriangleMesh& mesh, const std::vector<PixelPoint>& points, double width_px, LineJoin join,
                     LineCap cap, bool closed);
// Splits into dashes (on/off lengths in pixels, repeated; odd lists are doubled as in SVG)
// and strokes each.
void stroke_dashed(TriangleMesh& mesh, const std::vector<PixelPoint>& points, double width_px,
                   const std::vector<double>& dash_px, LineJoin join, LineCap cap, bool closed);
void fill_polygon(TriangleMesh& mesh, const std::vector<PixelPoint>& points);
void fill_circle(TriangleMesh& mesh, PixelPoint centre, double radius_px);

// Ear clipping of a simple polygon (either orientation, concave allowed). Repeated and
// collinear vertices are tolerated; self-intersecting or zero-area input gives some
// triangles or none, never a crash or a hang. Indices into `points`.
std::vector<std::array<std::size_t, 3>> triangulate(const std::vector<PixelPoint>& points);

// Douglas-Peucker: the fewest vertices (ends kept) within `tolerance` of the input.
std::vector<PixelPoint> simplify(const std::vector<PixelPoint>& points, double tolerance);

}  // namespace prime::render
