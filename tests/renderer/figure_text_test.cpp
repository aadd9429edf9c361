// Figure text: DejaVu Sans through FreeType in the PNG, the same font and metrics named
// in the SVG, and the legend placement rule both back ends share.
#include "renderer/figure_style.h"
#include "renderer/png_renderer.h"
#include "renderer/svg.h"
#include "renderer/text_font.h"

#include <gtest/gtest.h>

#include <set>

namespace prime::render {
namespace {

PngRenderer& renderer() {
  static PngRenderer r;
  return r;
}

Figure blank(int w, int h, double mpp = 0.1) {
  Figure f;
  f.view = View::centred({0, 0}, mpp, w, h);
  return f;
}

TEST(FigureText, GlyphPixelsAreAntiAliased) {
  Figure f = blank(240, 60);
  TextLabel t;
  t.at = f.view.to_world({10.3, 40.6});  // off the pixel grid on purpose
  t.text = "minFDE6 3.52 m (off_road)";
  t.size_px = 14;
  t.color = Rgba::hex(0x000000);
  f.layer("text").primitives.push_back(t);
  const RgbaImage img = renderer().render_rgba(f);
  // The label's box: from the cap height to the descenders, its measured width.
  const FigureFont& font = FigureFont::instance();
  const int x0 = 10, x1 = static_cast<int>(10.3 + text_width_px(t.text, 14)) + 1;
  const int y0 = static_cast<int>(40.6 - font.ascent_px(14)), y1 = static_cast<int>(40.6 + font.descent_px(14)) + 1;
  int ink = 0, partial = 0;
  std::set<int> levels;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const int v = img.at(x, y).r;  // black on white: 0 full ink, 255 none
      ink += v < 40;
      if (v > 30 && v < 225) {
        ++partial;
        levels.insert(v / 16);
      }
    }
  EXPECT_GT(ink, 60) << "solid glyph cores";
  EXPECT_GT(partial, 100) << "anti-aliased edges: intermediate values";
  EXPECT_GE(levels.size(), 8u) << "many coverage levels, not one blurred grey";
  // Nothing outside the box.
  for (int x = 0; x < img.width; ++x) EXPECT_EQ(img.at(x, 3).r, 255);
  for (int x = x1 + 6; x < img.width; ++x) EXPECT_EQ(img.at(x, 35).r, 255);
}

TEST(FigureText, WidthsAreTheFontsAdvancesNotAMonospaceGuess) {
  // DejaVu Sans: 'i' is far narrower than 'W'; a space is 651/2048 em.
  EXPECT_LT(text_width_px("iiii", 12), 0.5 * text_width_px("WWWW", 12));
  EXPECT_NEAR(text_width_px(" ", 2048), 651, 1);
  EXPECT_DOUBLE_EQ(text_width_px("ab", 12), text_width_px("a", 12) + text_width_px("b", 12));
  EXPECT_GT(text_width_px("\xC3\xA9t\xC3\xA9", 12), 0.0);  // UTF-8 "été": one advance per code point
  EXPECT_NEAR(text_width_px("\xC3\xA9", 12), text_width_px("e", 12), 0.01);
}

TEST(FigureText, SvgNamesTheSameFontUnkerned) {
  const std::string svg = render_svg(blank(10, 10));
  EXPECT_NE(svg.find("font-family=\"DejaVu Sans"), std::string::npos);
  EXPECT_NE(svg.find("font-kerning:none"), std::string::npos);
}

TEST(FigureText, AnchoredLabelsLandWhereTheSvgPutsThem) {
  // Middle-anchored: the ink is centred on the anchor in the PNG as it is in the SVG.
  Figure f = blank(200, 40);
  TextLabel t;
  t.at = {0, 0};
  t.text = "WWWWiiii";
  t.size_px = 16;
  t.anchor = TextAnchor::Middle;
  f.layer("text").primitives.push_back(t);
  const RgbaImage img = renderer().render_rgba(f);
  int left = 1000, right = -1;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y).r < 128) left = std::min(left, x), right = std::max(right, x);
  const double w = text_width_px(t.text, 16);
  // Within the side bearings (a glyph's ink stops short of its advance box).
  EXPECT_NEAR(left, 100 - 0.5 * w, 3.5);
  EXPECT_NEAR(right, 100 + 0.5 * w, 3.5);
}

PolylineShape segment(const View& v, PixelPoint a, PixelPoint b) {
  PolylineShape p;
  p.points = {v.to_world(a), v.to_world(b)};
  p.stroke.width = 2;
  return p;
}

Legend two_entries() {
  Legend l{{{Rgba::hex(0xff0000), LegendStyle::Line, "selected (K=6)"}, {Rgba::hex(0x00ff00), LegendStyle::Line, "truth"}}};
  l.auto_place = true;
  return l;
}

TEST(LegendPlacement, AvoidsTheSubjectAndPrefersTheEmptiestCorner) {
  Figure f = blank(400, 300);
  f.legend = two_entries();
  // The subject crosses the top-right corner; clutter fills the top-left one.
  Layer& subject = f.layer("gt");
  subject.keep_clear = true;
  subject.primitives.push_back(segment(f.view, {250, 5}, {395, 60}));
  Layer& clutter = f.layer("candidates");
  for (int i = 0; i < 10; ++i) clutter.primitives.push_back(segment(f.view, {5.0 + 10 * i, 5}, {5.0 + 10 * i, 60}));
  clutter.primitives.push_back(segment(f.view, {390, 290}, {395, 295}));
  const auto placement = legend_placement(f);
  ASSERT_TRUE(placement);
  EXPECT_TRUE(placement->clear);
  // Bottom-left: the only corner with neither subject nor clutter.
  EXPECT_LT(placement->box.x0, 50);
  EXPECT_GT(placement->box.y1, 250);
  // Looked up again: adding "candidates" may have moved the layers `subject` referred to (ASan).
  for (const auto& p : f.layer("gt").primitives) EXPECT_FALSE(primitive_meets(p, placement->box, f.view));
  // The SVG draws it there.
  const std::string svg = render_svg(f);
  EXPECT_NE(svg.find("data-kind=\"legend-box\""), std::string::npos);
}

TEST(LegendPlacement, SaysSoWhenNoCornerIsFree) {
  Figure f = blank(300, 200);
  f.legend = two_entries();
  Layer& subject = f.layer("selected");
  subject.keep_clear = true;
  subject.primitives.push_back(segment(f.view, {0, 20}, {300, 20}));
  subject.primitives.push_back(segment(f.view, {0, 180}, {300, 180}));
  const auto placement = legend_placement(f);
  ASSERT_TRUE(placement);
  EXPECT_FALSE(placement->clear);
  // Without auto placement the corner asked for is kept.
  f.legend->auto_place = false;
  f.legend->corner = Corner::BottomLeft;
  EXPECT_GT(legend_placement(f)->box.y0, 100);
}

TEST(FigureStyle, OneTableGivesOrderColoursAndTheScoreMap) {
  const FigureStyle& style = figure_style();
  std::vector<std::string> names;
  for (const auto& l : style.layers) names.push_back(l.name);
  // The truth is the last data layer: above the selected modes and the candidates.
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.back(), "gt");
  const auto at = [&](const char* n) { return std::find(names.begin(), names.end(), n) - names.begin(); };
  EXPECT_LT(at("candidates"), at("selected"));
  EXPECT_LT(at("scores"), at("selected"));
  // Viridis: dark purple at the low end, yellow at the high end, faint to opaque.
  const ScoreColourMap& m = style.score_map;
  EXPECT_EQ(m.colour(0.0), Rgba::hex(0x440154));
  EXPECT_EQ(m.colour(1.0), Rgba::hex(0xfde725));
  EXPECT_LT(m.opacity(0.0), 0.3);
  EXPECT_GT(m.opacity(1.0), 0.8);
  // Perceived lightness rises monotonically along the map.
  double last = -1.0;
  for (int i = 0; i <= 20; ++i) {
    const Rgba c = m.colour(i / 20.0);
    const double luma = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GT(luma, last - 0.5) << i;
    last = luma;
  }
}

TEST(FigureStyle, BadTablesNameTheField) {
  EXPECT_THROW(parse_figure_style("{"), std::invalid_argument);
  try {
    parse_figure_style(R"({"layers": [{"name": "gt", "colour": "green"}], "score_map": {"stops": ["#000000", "#ffffff"]}})");
    FAIL() << "a colour name is not #rrggbb";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("layers[0].colour"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace prime::render
