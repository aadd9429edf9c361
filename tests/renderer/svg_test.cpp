#include "support/xml_tree.h"
#include "renderer/svg.h"

#include <gtest/gtest.h>

#include <cmath>

namespace prime::render {
namespace {

Figure sample_figure() {
  Figure f;
  f.view = View::centred({100, 50}, 0.25, 400, 300);
  Layer& lines = f.layer("lines");
  PolylineShape l;
  l.points = {{100, 50}, {101.23456, 52}};
  l.stroke.color = Rgba::hex(0x2ca02c);
  l.stroke.width = 2.0;
  l.stroke.opacity = 0.5;
  l.stroke.dash = {1.0, 0.5};
  l.stroke.width_unit = Unit::Metres;
  l.data = {{"kind", "candidate"}, {"candidate", "7"}, {"score", "0.25"}};
  lines.primitives.push_back(l);
  PolygonShape p;
  p.points = {{90, 40}, {95, 40}, {95, 45}};
  p.fill = Rgba::hex(0xe1e1e1);
  p.data = {{"kind", "lane"}, {"reason", "a \"quoted\" <value> & more"}};
  f.layer("map").primitives.push_back(p);
  Layer& marks = f.layer("marks");
  for (MarkerShape shape : {MarkerShape::Circle, MarkerShape::Square, MarkerShape::Triangle}) {
    Marker m;
    m.at = {100, 50};
    m.shape = shape;
    m.data = {{"kind", "marker"}};
    marks.primitives.push_back(m);
  }
  Arrow a;
  a.from = {100, 50};
  a.to = {110, 50};
  a.data = {{"kind", "arrow"}};
  marks.primitives.push_back(a);
  TextLabel t;
  t.at = {100, 50};
  t.text = "speed < 3 & \"fast\"";
  t.data = {{"kind", "label"}};
  marks.primitives.push_back(t);
  f.legend = Legend{{{Rgba::hex(0xff0000), LegendStyle::Line, "off_road (3)"},
                     {Rgba::hex(0x00ff00), LegendStyle::Fill, "lanes"},
                     {Rgba::hex(0x0000ff), LegendStyle::Marker, "agents"}}};
  f.scale_bar.visible = true;
  f.title = "scene <1>";
  return f;
}

const prime::testing::XmlElement* group(const prime::testing::XmlElement& root, std::string_view layer) {
  for (const auto& g : root.children_named("g"))
    if (g->attribute("data-layer") == layer) return g;
  return nullptr;
}

TEST(Svg, IsWellFormedWithOneElementPerPrimitive) {
  const Figure f = sample_figure();
  const std::string svg = render_svg(f);
  const prime::testing::XmlElement root = prime::testing::parse_xml("figure.svg", svg);
  EXPECT_EQ(root.name, "svg");
  EXPECT_EQ(root.attribute("width"), "400");
  EXPECT_EQ(root.attribute("viewBox"), "0 0 400 300");
  for (const auto& layer : f.layers) {
    const prime::testing::XmlElement* g = group(root, layer.name);
    ASSERT_NE(g, nullptr) << layer.name;
    EXPECT_EQ(g->children.size(), layer.primitives.size()) << layer.name;
  }
  const prime::testing::XmlElement* marks = group(root, "marks");
  ASSERT_NE(marks, nullptr);
  std::vector<std::string> names;
  for (const auto& c : marks->children) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"circle", "rect", "polygon", "path", "text"}));
  EXPECT_EQ(marks->children[4].text, "speed < 3 & \"fast\"");
  for (const auto& c : marks->children) EXPECT_TRUE(c.attribute("data-kind")) << c.name;

  const prime::testing::XmlElement& polyline = group(root, "lines")->children.at(0);
  EXPECT_EQ(polyline.name, "polyline");
  EXPECT_EQ(polyline.attribute("data-kind"), "candidate");
  EXPECT_EQ(polyline.attribute("data-candidate"), "7");
  EXPECT_EQ(polyline.attribute("data-score"), "0.25");
  // (100, 50) is the centre: (200, 150); (101.23456, 52) is 4.93824 px right, 8 px up.
  EXPECT_EQ(polyline.attribute("points"), "200,150 204.9,142");
  EXPECT_EQ(polyline.attribute("stroke-width"), "8");  // 2 m at 0.25 m/px
  EXPECT_EQ(polyline.attribute("stroke-dasharray"), "4 2");
  EXPECT_EQ(polyline.attribute("stroke-opacity"), "0.502");
  EXPECT_EQ(polyline.attribute("stroke"), "#2ca02c");
  EXPECT_EQ(group(root, "map")->children.at(0).attribute("data-reason"), "a \"quoted\" <value> & more");

  const prime::testing::XmlElement* legend = group(root, "legend");
  ASSERT_NE(legend, nullptr);
  EXPECT_EQ(legend->children.size(), 1u + 2u * 3u);  // box, then swatch and label per entry
  ASSERT_NE(group(root, "scale-bar"), nullptr);
  const prime::testing::XmlElement* title = group(root, "title");
  ASSERT_NE(title, nullptr);
  EXPECT_EQ(title->children.at(1).text, "scene <1>");
}

TEST(Svg, CoordinatesFollowTheSharedMapping) {
  Figure f;
  f.view = View::centred({0, 0}, 0.5, 100, 60);
  Marker m;
  m.at = {-25, 15};  // the top-left corner
  f.layer("m").primitives.push_back(m);
  const prime::testing::XmlElement root = prime::testing::parse_xml("f.svg", render_svg(f));
  const prime::testing::XmlElement& circle = group(root, "m")->children.at(0);
  EXPECT_EQ(circle.attribute("cx"), "0");
  EXPECT_EQ(circle.attribute("cy"), "0");
  EXPECT_EQ(f.view.to_pixel(m.at).x, 0.0);
  EXPECT_EQ(f.view.to_pixel(m.at).y, 0.0);
  const WorldPoint back = f.view.to_world({37.5, 12.25});
  EXPECT_NEAR(f.view.to_pixel(back).x, 37.5, 1e-12);
  EXPECT_NEAR(f.view.to_pixel(back).y, 12.25, 1e-12);
}

TEST(Svg, ControlCharactersAreKeptOutOfTheDocument) {
  Figure f;
  f.view = View::centred({0, 0}, 1, 10, 10);
  TextLabel t;
  t.text = std::string("bell\x07here");
  f.layer("t").primitives.push_back(t);
  EXPECT_NO_THROW(prime::testing::parse_xml("f.svg", render_svg(f)));
  EXPECT_EQ(render_svg(f).find('\x07'), std::string::npos);
}

TEST(Svg, GridNestsOneSvgPerTile) {
  std::vector<Figure> tiles(3, sample_figure());
  const prime::testing::XmlElement root = prime::testing::parse_xml("grid.svg", render_svg_grid(tiles, 2));
  EXPECT_EQ(root.attribute("width"), "800");
  EXPECT_EQ(root.attribute("height"), "600");
  const auto nested = root.children_named("svg");
  ASSERT_EQ(nested.size(), 3u);
  EXPECT_EQ(nested[1]->attribute("x"), "400");
  EXPECT_EQ(nested[2]->attribute("y"), "300");
  EXPECT_THROW(render_svg_grid({}, 2), std::invalid_argument);
}

TEST(Svg, BadFiguresAreRefusedNamingTheField) {
  Figure f = sample_figure();
  std::get<PolylineShape>(f.layers[0].primitives[0]).points[1].y = std::nan("");
  try {
    render_svg(f);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("layers[0] 'lines' primitive 0.points[1].y"), std::string::npos) << e.what();
  }
  Figure bad_key = sample_figure();
  std::get<PolylineShape>(bad_key.layers[0].primitives[0]).data["Bad Key"] = "x";
  EXPECT_THROW(render_svg(bad_key), std::invalid_argument);
  Figure huge = sample_figure();
  huge.view.width_px = 100000;
  huge.view.height_px = 100000;
  EXPECT_THROW(render_svg(huge), std::invalid_argument);
  EXPECT_THROW(render_svg(Figure{}), std::invalid_argument);
}

TEST(Figure, RoundScaleLengths) {
  EXPECT_DOUBLE_EQ(round_scale_length(23.0), 20.0);
  EXPECT_DOUBLE_EQ(round_scale_length(7.0), 5.0);
  EXPECT_DOUBLE_EQ(round_scale_length(0.13), 0.1);
  EXPECT_DOUBLE_EQ(round_scale_length(150.0), 100.0);
}

}  // namespace
}  // namespace prime::render
