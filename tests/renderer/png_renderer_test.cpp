#include "renderer/png_renderer.h"
#include "renderer/png_decode.h"
#include "renderer/tessellation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace prime::render {
namespace {

using prime::testing::decode_png;
using prime::testing::is_green;
using prime::testing::is_white;

// One renderer for the whole test program, as a worker would keep one.
PngRenderer& renderer() {
  static PngRenderer r;
  return r;
}

Figure blank(int w, int h, double mpp = 0.1, WorldPoint centre = {0, 0}) {
  Figure f;
  f.view = View::centred(centre, mpp, w, h);
  return f;
}

PolylineShape line(std::vector<WorldPoint> pts, Rgba colour, double width_px, double opacity = 1.0) {
  PolylineShape p;
  p.points = std::move(pts);
  p.stroke.color = colour;
  p.stroke.width = width_px;
  p.stroke.opacity = opacity;
  return p;
}

TEST(PngRenderer, GreenPolylineLandsOnItsProjectedPixels) {
  Figure f = blank(200, 100);
  f.layer("lines").primitives.push_back(line({{-6, 1}, {6, 1}}, Rgba::hex(0x00b000), 4.0));
  const RgbaImage img = decode_png(renderer().render_png(f));
  ASSERT_EQ(img.width, 200);
  ASSERT_EQ(img.height, 100);
  for (double x = -5.0; x <= 5.0; x += 0.5) {
    const PixelPoint p = f.view.to_pixel({x, 1.0});
    EXPECT_TRUE(is_green(img.at(static_cast<int>(p.x), static_cast<int>(p.y)))) << "x=" << x;
  }
  // y = 1 m is 10 px above the centre row: row 40; 5 px away the image is background.
  EXPECT_DOUBLE_EQ(f.view.to_pixel({0.0, 1.0}).y, 40.0);
  EXPECT_TRUE(is_white(img.at(100, 34)));
  EXPECT_TRUE(is_white(img.at(100, 46)));
  EXPECT_TRUE(is_white(img.at(10, 40)));  // left of the line's end (x = -9 m)
  EXPECT_TRUE(is_white(img.at(190, 40)));
}

TEST(PngRenderer, OnePixelShiftOfTheViewMovesTheDrawingOnePixel) {
  const auto draw = [](double centre_x) {
    Figure f = blank(120, 80, 0.1, {centre_x, 0.0});
    f.layer("lines").primitives.push_back(line({{0.0123, -3}, {1.7123, 2.5}}, Rgba::hex(0x00a000), 3.0));
    return renderer().render_rgba(f);
  };
  const RgbaImage a = draw(0.0), b = draw(0.1);  // the view moves one pixel right
  int differing = 0, coloured = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 1; x < a.width; ++x) {
      const Rgba pa = a.at(x, y), pb = b.at(x - 1, y);
      coloured += !is_white(pa);
      differing += std::abs(pa.r - pb.r) > 2 || std::abs(pa.g - pb.g) > 2 || std::abs(pa.b - pb.b) > 2;
    }
  EXPECT_GT(coloured, 100);
  EXPECT_EQ(differing, 0);
}

TEST(PngRenderer, MultisamplingGivesIntermediateValuesAtLineEdges) {
  Figure f = blank(100, 100, 1.0);
  // Vertical line 3 px wide centred on pixel column boundary x = 50: edges at 48.5 and 51.5.
  PolylineShape vertical = line({{0.0, -40}, {0.0, 40}}, Rgba::hex(0x000000), 3.0);
  vertical.stroke.cap = LineCap::Butt;
  f.layer("lines").primitives.push_back(vertical);
  const RgbaImage img = renderer().render_rgba(f);
  EXPECT_LT(img.at(49, 50).r, 10);
  EXPECT_LT(img.at(50, 50).r, 10);
  const int edge_left = img.at(48, 50).r, edge_right = img.at(51, 50).r;
  EXPECT_GT(edge_left, 60);
  EXPECT_LT(edge_left, 200);
  EXPECT_GT(edge_right, 60);
  EXPECT_LT(edge_right, 200);
  EXPECT_EQ(img.at(47, 50).r, 255);
  // A diagonal line has a graded edge all along.
  Figure d = blank(100, 100, 1.0);
  d.layer("lines").primitives.push_back(line({{-40, -30}, {40, 25}}, Rgba::hex(0x000000), 2.0));
  const RgbaImage di = renderer().render_rgba(d);
  int intermediate = 0;
  for (std::size_t i = 0; i < di.pixels.size(); i += 4) intermediate += di.pixels[i] > 30 && di.pixels[i] < 225;
  EXPECT_GT(intermediate, 60);
}

TEST(PngRenderer, TranslucentStrokeBlendsOnceWhereItOverlapsItself) {
  Figure f = blank(100, 100, 1.0);
  // A tight zigzag: its joins and the inner sides of its turns overlap.
  f.layer("lines").primitives.push_back(
      line({{-30, -20}, {30, -15}, {-30, -10}, {30, -5}, {-30, 0}, {30, 5}}, Rgba::hex(0x0000ff), 8.0, 0.5));
  const RgbaImage img = renderer().render_rgba(f);
  int darkest = 255;
  for (std::size_t i = 0; i < img.pixels.size(); i += 4) darkest = std::min<int>(darkest, img.pixels[i]);
  // One layer of 50 % blue over white leaves red at 127 or 128; two would leave 64.
  EXPECT_GE(darkest, 125);
  EXPECT_LE(darkest, 130);
}

TEST(PngRenderer, ConcavePolygonLeavesItsNotchEmpty) {
  Figure f = blank(100, 100, 1.0);
  PolygonShape l;  // an L: the square [-30, 30]^2 without its top-right quarter
  l.points = {{-30, -30}, {30, -30}, {30, 0}, {0, 0}, {0, 30}, {-30, 30}};
  l.fill = Rgba::hex(0xff0000);
  f.layer("shapes").primitives.push_back(l);
  const RgbaImage img = renderer().render_rgba(f);
  const auto at = [&](double x, double y) {
    const PixelPoint p = f.view.to_pixel({x, y});
    return img.at(static_cast<int>(p.x), static_cast<int>(p.y));
  };
  EXPECT_EQ(at(-15, 15), Rgba::hex(0xff0000));
  EXPECT_EQ(at(15, -15), Rgba::hex(0xff0000));
  EXPECT_EQ(at(-15, -15), Rgba::hex(0xff0000));
  EXPECT_EQ(at(15, 15), Rgba::hex(0xffffff));
}

TEST(PngRenderer, MarkersArrowsAndTextDraw) {
  Figure f = blank(200, 100, 1.0);
  Layer& layer = f.layer("things");
  for (auto [shape, x] : {std::pair{MarkerShape::Circle, -60.0}, {MarkerShape::Square, -40.0}, {MarkerShape::Triangle, -20.0}}) {
    Marker m;
    m.at = {x, 20};
    m.shape = shape;
    m.size_px = 12;
    m.fill = Rgba::hex(0x00ff00);
    m.outline = Stroke{};
    layer.primitives.push_back(m);
  }
  Arrow a;
  a.from = {0, 20};
  a.to = {40, 20};
  a.stroke.color = Rgba::hex(0x0000ff);
  a.stroke.width = 2;
  layer.primitives.push_back(a);
  TextLabel t;
  t.at = {-80, -20};
  t.text = "Scale 20 m, off_road (12)";
  t.size_px = 14;
  layer.primitives.push_back(t);
  const RgbaImage img = renderer().render_rgba(f);
  for (double x : {-60.0, -40.0, -20.0}) {
    const PixelPoint p = f.view.to_pixel({x, 20});
    EXPECT_TRUE(is_green(img.at(static_cast<int>(p.x), static_cast<int>(p.y)))) << x;
  }
  const PixelPoint tip = f.view.to_pixel({38, 20});
  EXPECT_GT(img.at(static_cast<int>(tip.x), static_cast<int>(tip.y)).b, 200);
  EXPECT_LT(img.at(static_cast<int>(tip.x), static_cast<int>(tip.y)).r, 100);
  // Text: dark ink between baseline and cap height, nothing below the descenders.
  int ink = 0;
  const PixelPoint base = f.view.to_pixel(t.at);
  for (int y = static_cast<int>(base.y) - 9; y <= static_cast<int>(base.y); ++y)
    for (int x = static_cast<int>(base.x); x < static_cast<int>(base.x + text_width_px(t.text, 14)); ++x)
      ink += img.at(x, y).r < 128;
  EXPECT_GT(ink, 100);
  for (int x = 0; x < img.width; ++x) EXPECT_TRUE(is_white(img.at(x, static_cast<int>(base.y) + 6)));
}

TEST(PngRenderer, LegendAndScaleBarAreDrawn) {
  Figure f = blank(300, 200, 0.5);
  f.legend = Legend{{{Rgba::hex(0xff0000), LegendStyle::Line, "red"}, {Rgba::hex(0x0000ff), LegendStyle::DashedLine, "blue"}}};
  f.scale_bar.visible = true;
  f.title = "scene 42";
  const RgbaImage img = renderer().render_rgba(f);
  int red = 0, dark = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 200; x < 300; ++x) red += img.at(x, y).r > 200 && img.at(x, y).g < 60;
  for (int y = 160; y < 200; ++y)
    for (int x = 0; x < 100; ++x) dark += img.at(x, y).r < 80;
  EXPECT_GT(red, 20);
  EXPECT_GT(dark, 20);
}

TEST(PngRenderer, GridPlacesTilesSideBySide) {
  std::vector<Figure> tiles;
  for (Rgba c : {Rgba::hex(0xff0000), Rgba::hex(0x00ff00), Rgba::hex(0x0000ff)}) {
    Figure f = blank(40, 30, 1.0);
    f.background = c;
    tiles.push_back(f);
  }
  const RgbaImage grid = decode_png(renderer().render_grid_png(tiles, 2));
  ASSERT_EQ(grid.width, 80);
  ASSERT_EQ(grid.height, 60);
  EXPECT_EQ(grid.at(10, 10), Rgba::hex(0xff0000));
  EXPECT_EQ(grid.at(50, 10), Rgba::hex(0x00ff00));
  EXPECT_EQ(grid.at(10, 40), Rgba::hex(0x0000ff));
  EXPECT_EQ(grid.at(50, 40), Rgba::hex(0xff0000));  // empty cell: the first tile's background
  tiles[1].view.width_px = 41;
  EXPECT_THROW(renderer().render_grid_rgba(tiles, 2), std::invalid_argument);
  std::vector<Figure> huge(9, blank(4000, 10));
  EXPECT_THROW(renderer().render_grid_rgba(huge, 9), std::invalid_argument);
}

TEST(PngRenderer, BadFiguresGiveClearErrorsAndNoCrash) {
  const auto message = [](const Figure& f) {
    try {
      renderer().render_png(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(Figure{}).find("view.width_px"), std::string::npos) << message(Figure{});
  EXPECT_NE(message(blank(0, 10)).find("view.width_px"), std::string::npos);
  EXPECT_NE(message(blank(10, -3)).find("view.height_px"), std::string::npos);
  const std::string huge = message(blank(100000, 100000));
  EXPECT_NE(huge.find("8192"), std::string::npos) << huge;
  Figure nan = blank(50, 50);
  nan.layer("lines").primitives.push_back(line({{0, 0}, {std::nan(""), 1}}, Rgba{}, 1.0));
  const std::string nan_message = message(nan);
  EXPECT_NE(nan_message.find("points[1].x"), std::string::npos) << nan_message;
  EXPECT_NE(nan_message.find("'lines'"), std::string::npos) << nan_message;
  Figure inf = blank(50, 50);
  Marker m;
  m.at = {0, std::numeric_limits<double>::infinity()};
  inf.layer("markers").primitives.push_back(m);
  EXPECT_NE(message(inf).find("at.y"), std::string::npos);
  Figure empty_line = blank(50, 50);
  empty_line.layer("lines").primitives.push_back(PolylineShape{});
  EXPECT_NE(message(empty_line).find("at least 2"), std::string::npos);
  Figure zero_scale = blank(50, 50, 0.0);
  EXPECT_NE(message(zero_scale).find("metres_per_pixel"), std::string::npos);
  // The renderer still works after refusing bad input.
  EXPECT_EQ(renderer().render_rgba(blank(8, 8)).at(3, 3), Rgba::hex(0xffffff));
}

TEST(PngRenderer, DegenerateGeometryDoesNotCrash) {
  Figure f = blank(64, 64, 1.0);
  Layer& layer = f.layer("odd");
  layer.primitives.push_back(line({{1, 1}, {1, 1}, {1, 1}}, Rgba{}, 3.0));  // zero length: a dot
  layer.primitives.push_back(line({{-10, 0}, {10, 0}, {-10, 0}}, Rgba{}, 3.0));  // reversal
  PolygonShape collinear;
  collinear.points = {{0, 0}, {5, 0}, {10, 0}};
  collinear.fill = Rgba{};
  layer.primitives.push_back(collinear);
  PolygonShape bowtie;
  bowtie.points = {{-20, -20}, {20, 20}, {20, -20}, {-20, 20}};
  bowtie.fill = Rgba::hex(0x808080);
  layer.primitives.push_back(bowtie);
  PolygonShape repeated;
  repeated.points = {{0, 0}, {0, 0}, {5, 0}, {5, 0}, {5, 5}, {0, 0}};
  repeated.fill = Rgba{};
  layer.primitives.push_back(repeated);
  PolylineShape dashed = line({{-30, 10}, {30, 10}}, Rgba{}, 1.0);
  dashed.stroke.dash = {0.0001, 0.0001};  // absurdly fine: drawn solid rather than as 10^6 dashes
  layer.primitives.push_back(dashed);
  EXPECT_NO_THROW(renderer().render_rgba(f));
  EXPECT_LT(renderer().last_triangle_count(), 100000u);
}

TEST(Tessellation, EarClippingCoversConcaveAreaExactly) {
  // A comb with three teeth: area 5 * 1 (spine) + 3 * (1 * 2) (teeth) = 11.
  const std::vector<PixelPoint> comb = {{0, 0}, {5, 0}, {5, 3}, {4, 3}, {4, 1}, {3, 1},
                                        {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
  for (bool reversed : {false, true}) {
    std::vector<PixelPoint> pts = comb;
    if (reversed) std::reverse(pts.begin(), pts.end());
    const auto tris = triangulate(pts);
    // n - 2 triangles, less one for each vertex that clipping leaves collinear.
    EXPECT_LE(tris.size(), pts.size() - 2);
    EXPECT_GE(tris.size(), pts.size() - 4);
    double area = 0.0;
    for (const auto& t : tris) {
      const PixelPoint a = pts[t[0]], b = pts[t[1]], c = pts[t[2]];
      area += 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    }
    EXPECT_NEAR(area, 11.0, 1e-9);
  }
  EXPECT_TRUE(triangulate({}).empty());
  EXPECT_TRUE(triangulate({{0, 0}, {1, 1}}).empty());
  EXPECT_TRUE(triangulate({{0, 0}, {1, 1}, {2, 2}}).empty());
}

TEST(PngRenderer, MemoryStaysFlatOverManyFigures) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "under ASan resident memory holds its quarantine of freed blocks, not the renderer's";
#endif
  const auto figure = [](int i) {
    Figure f = blank(256, 256, 0.4);
    Layer& layer = f.layer("many");
    for (int k = 0; k < 100; ++k) {
      std::vector<WorldPoint> pts;
      for (int s = 0; s < 30; ++s) pts.push_back({-40.0 + s * 2.5, -40.0 + k * 0.8 + std::sin(s * 0.3 + i) * 3});
      layer.primitives.push_back(line(pts, Rgba::hex(0x1f5fd6), 1.0, 0.35));
    }
    f.legend = Legend{{{Rgba::hex(0x1f5fd6), LegendStyle::Line, "figure " + std::to_string(i)}}};
    f.scale_bar.visible = true;
    return f;
  };
  for (int i = 0; i < 20; ++i) renderer().render_png(figure(i));
  const std::size_t before = prime::testing::resident_bytes();
  for (int i = 0; i < 200; ++i) renderer().render_png(figure(i));
  const std::size_t after = prime::testing::resident_bytes();
  EXPECT_LT(static_cast<double>(after) - static_cast<double>(before), 16.0 * 1024 * 1024)
      << "RSS grew from " << before / 1024 << " KiB to " << after / 1024 << " KiB";
}

TEST(PngRenderer, ContextsAreFreedOnDestruction) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "under ASan resident memory holds its quarantine of freed blocks, not the renderer's";
#endif
  { PngRenderer warm; warm.render_rgba(blank(256, 256)); }
  const std::size_t before = prime::testing::resident_bytes();
  for (int i = 0; i < 8; ++i) {
    PngRenderer r;
    r.render_rgba(blank(256, 256));
    EXPECT_NE(r.description().find("OpenGL"), std::string::npos);
  }
  const std::size_t after = prime::testing::resident_bytes();
  EXPECT_LT(static_cast<double>(after) - static_cast<double>(before), 32.0 * 1024 * 1024)
      << "RSS grew from " << before / 1024 << " KiB to " << after / 1024 << " KiB";
}

TEST(EncodePng, RoundTripsAtEveryLevel) {
  RgbaImage img;
  img.width = 37;
  img.height = 11;
  for (int i = 0; i < img.width * img.height; ++i)
    for (int c = 0; c < 4; ++c) img.pixels.push_back(static_cast<std::uint8_t>(i * (c + 3) + c * 50));
  for (int level = 0; level <= 9; ++level) {
    const RgbaImage back = decode_png(encode_png(img, level));
    EXPECT_EQ(back.pixels, img.pixels) << "level " << level;
  }
  EXPECT_THROW(encode_png(img, 10), std::invalid_argument);
  EXPECT_THROW(encode_png(img.pixels.data(), 0, 5), std::invalid_argument);
}

}  // namespace
}  // namespace prime::render
