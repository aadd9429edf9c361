#include "engine/generator/test_scenes.h"
#include "io/dataset.h"
#include "support/xml_tree.h"
#include "pipeline/param_catalog.h"
#include "renderer/figure_builder.h"
#include "renderer/png_decode.h"
#include "renderer/svg.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

namespace prime::figures {
namespace {

using prime::testing::lane_along;
using prime::testing::sample_at_19;
using prime::testing::scene_on_path;
using prime::testing::straight_line;

Scene hand_made_scene() {
  const Polyline line = straight_line({0, 0}, {200, 0});
  auto map = std::make_shared<const LaneMap>(
      std::vector<LaneSegment>{lane_along(1, line), lane_along(2, straight_line({0, 3.5}, {200, 3.5}))},
      std::vector<DrivableArea>{{1, {{-10, -20}, {250, -20}, {250, 20}, {-10, 20}}}});
  Scene scene = scene_on_path(map, line, 10.0, 30.0);
  Track other = scene.tracks[0];
  other.id = "other";
  for (auto& p : other.position) p += Vec2(5.0, 3.5);
  scene.tracks.push_back(other);
  return scene;
}

render::PngRenderer& renderer() {
  static render::PngRenderer r;
  return r;
}

bool is_yellow(render::Rgba c) { return c.r > 200 && c.g > 150 && c.b < 90; }

TEST(FigureBuilder, TargetHistoryIsYellowAtItsPixels) {
  const Scene scene = hand_made_scene();
  FigureOptions options;
  options.width_px = 600;
  options.height_px = 400;
  options.layers = {"drivable", "map", "agents", "history"};
  const render::Figure figure = build_figure(scene, sample_at_19(), nullptr, {}, options);
  const render::RgbaImage img = prime::testing::decode_png(renderer().render_png(figure));
  const Track& target = scene.tracks[0];
  for (std::size_t k = 2; k + 3 <= 19; ++k) {  // along the line, clear of the end markers
    const render::PixelPoint p = figure.view.to_pixel({target.position[k].x(), target.position[k].y()});
    EXPECT_TRUE(is_yellow(img.at(static_cast<int>(p.x), static_cast<int>(p.y)))) << "step " << k;
  }
  // The other agent, 3.5 m to the left, is steel blue.
  const Vec2 o = scene.tracks[1].position[10];
  const render::PixelPoint po = figure.view.to_pixel({o.x(), o.y()});
  const render::Rgba c = img.at(static_cast<int>(po.x), static_cast<int>(po.y));
  EXPECT_GT(c.b, c.r + 40) << int(c.r) << "," << int(c.g) << "," << int(c.b);
  std::vector<std::string> names;
  for (const auto& l : figure.layers) names.push_back(l.name);
  EXPECT_EQ(names, (std::vector<std::string>{"drivable", "map", "agents", "history"}));
}

TEST(FigureBuilder, CandidateLayersCarryTheirData) {
  const Scene scene = hand_made_scene();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), GeneratorSettings::from(default_params()));
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  ASSERT_FALSE(set.rejected.empty());
  FigureOptions options;
  options.width_px = 800;
  options.height_px = 600;
  std::vector<SelectedTrajectory> selected;
  for (std::size_t i = 0; i < 3; ++i) {
    SelectedTrajectory s;
    for (const auto& st : set.feasible[i * 7].states) s.positions.push_back(st.position);
    s.probability = 0.5 / static_cast<double>(i + 1);
    selected.push_back(s);
  }
  options.layers = layer_names();
  const render::Figure figure = build_figure(scene, sample_at_19(), &set, selected, options);
  std::vector<std::string> names;
  for (const auto& l : figure.layers) names.push_back(l.name);
  EXPECT_EQ(names, layer_names());
  const auto layer = [&](const std::string& n) -> const render::Layer& {
    for (const auto& l : figure.layers)
      if (l.name == n) return l;
    throw std::runtime_error("no layer " + n);
  };
  EXPECT_EQ(layer("candidates").primitives.size(), set.feasible.size());
  EXPECT_EQ(layer("paths").primitives.size(), set.references.size());
  // Per mode: its line, its end marker, and its probability (a label on a paper patch).
  EXPECT_EQ(layer("selected").primitives.size(), 4 * selected.size());
  for (const auto& l : figure.layers) EXPECT_EQ(l.keep_clear, l.name == "history" || l.name == "selected" || l.name == "gt") << l.name;
  for (const auto& p : layer("rejected").primitives) {
    const auto& line = std::get<render::PolylineShape>(p);
    const std::string reason = line.data.at("reason");
    bool known = false;
    for (RejectReason r : kRejectReasons) known |= reason == to_string(r) && line.stroke.color == reject_colour(r);
    EXPECT_TRUE(known) << reason;
  }
  ASSERT_TRUE(figure.legend);
  // The auto view frames the subject: every selected mode's end is inside the image;
  // candidates may leave it, and the legend says how many do.
  for (const auto& s : selected) {
    const render::PixelPoint p = figure.view.to_pixel({s.positions.back().x(), s.positions.back().y()});
    EXPECT_GE(p.x, 0.0);
    EXPECT_LT(p.x, 800.0);
    EXPECT_GE(p.y, 0.0);
    EXPECT_LT(p.y, 600.0);
  }
  std::size_t leaving = 0;
  for (const auto& c : set.feasible)
    for (const auto& st : c.states) {
      const render::PixelPoint p = figure.view.to_pixel({st.position.x(), st.position.y()});
      if (p.x < 0 || p.x > 800 || p.y < 0 || p.y > 600) {
        ++leaving;
        break;
      }
    }
  const auto note = std::find_if(figure.legend->entries.begin(), figure.legend->entries.end(),
                                 [](const auto& e) { return e.style == render::LegendStyle::Note; });
  if (leaving) {
    ASSERT_NE(note, figure.legend->entries.end());
    EXPECT_EQ(note->label.rfind(std::to_string(leaving) + " of " + std::to_string(set.feasible.size()), 0), 0u) << note->label;
  } else {
    EXPECT_EQ(note, figure.legend->entries.end());
  }
  const std::string svg = render::render_svg(figure);
  const prime::testing::XmlElement root = prime::testing::parse_xml("f.svg", svg);
  std::size_t candidates = 0;
  for (const auto* g : root.children_named("g"))
    if (g->attribute("data-layer") == "candidates")
      for (const auto& e : g->children) candidates += e.attribute("data-kind") == "candidate";
  EXPECT_EQ(candidates, set.feasible.size());
  EXPECT_NO_THROW(renderer().render_png(figure));
}

TEST(FigureBuilder, ExplicitViewAndFixedScale) {
  const Scene scene = hand_made_scene();
  FigureOptions options;
  options.width_px = 500;
  options.height_px = 250;
  options.view = ExplicitView{{50.0, 0.0}, 100.0};
  const render::Figure a = build_figure(scene, sample_at_19(), nullptr, {}, options);
  EXPECT_DOUBLE_EQ(a.view.metres_per_pixel, 0.2);
  EXPECT_DOUBLE_EQ(a.view.centre_x, 50.0);
  options.view.reset();
  options.metres_per_pixel = 0.15;
  const render::Figure b = build_figure(scene, sample_at_19(), nullptr, {}, options);
  EXPECT_DOUBLE_EQ(b.view.metres_per_pixel, 0.15);
}

TEST(FigureBuilder, LayerListsAreChecked) {
  EXPECT_EQ(parse_layer_list("map,history,gt"), (std::vector<std::string>{"map", "history", "gt"}));
  try {
    parse_layer_list("map,roads");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'roads'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("candidates"), std::string::npos);
  }
  EXPECT_THROW(parse_layer_list(","), std::invalid_argument);
  const Scene scene = hand_made_scene();
  PredictionSample missing = sample_at_19();
  missing.target_id = "nobody";
  EXPECT_THROW(build_figure(scene, missing, nullptr, {}, {}), std::invalid_argument);
}

TEST(FigureBuilder, RealSceneRendersEveryLayer) {
  PRIME_REQUIRE_SHARED_DATA(data);
  const io::DatasetIndex index = io::index_dataset(data.string());
  ASSERT_FALSE(index.scenes.empty());
  const ParamSet params = default_params();
  for (const auto& entry : index.scenes) {
    const Scene scene = io::load_scene(entry);
    const SampleSelection selection = select_samples(scene, SampleSettings::from(params));
    if (selection.samples.empty()) continue;
    const PredictionSample& sample = selection.samples.front();
    const CandidateSet set = generate_candidates(scene, sample, GeneratorSettings::from(params));
    if (set.feasible.empty()) continue;
    FigureOptions options;
    options.title = scene.id;
    const render::Figure figure = build_figure(scene, sample, &set, {}, options);
    std::size_t map_primitives = 0;
    for (const auto& l : figure.layers)
      if (l.name == "map") map_primitives = l.primitives.size();
    EXPECT_GT(map_primitives, 0u) << scene.id;
    const auto png = renderer().render_png(figure);
    const render::RgbaImage img = prime::testing::decode_png(png);
    EXPECT_EQ(img.width, 1024);
    const Track* target = scene.find_track(sample.target_id);
    ASSERT_NE(target, nullptr);
    const Vec2 at = target->position[sample.t0 - 5];
    const render::PixelPoint p = figure.view.to_pixel({at.x(), at.y()});
    EXPECT_TRUE(is_yellow(img.at(static_cast<int>(p.x), static_cast<int>(p.y)))) << scene.id;
    const std::string svg = render::render_svg(figure);
    EXPECT_NO_THROW(prime::testing::parse_xml(scene.id + ".svg", svg));
    prime::testing::write_file(prime::testing::scratch_dir("render-real") / "figure.svg", svg);
    return;  // one real scene is enough
  }
  GTEST_SKIP() << "no real sample with feasible candidates";
}

}  // namespace
}  // namespace prime::figures

namespace prime::figures {
namespace {

TEST(FigureBuilder, LegendNeverCoversTheSubjectAtAnySize) {
  const Scene scene = hand_made_scene();
  const CandidateSet set = generate_candidates(scene, sample_at_19(), GeneratorSettings::from(default_params()));
  ASSERT_FALSE(set.feasible.empty()) << set.failure;
  std::vector<SelectedTrajectory> selected;
  for (std::size_t i = 0; i < 6; ++i) {
    SelectedTrajectory s;
    for (const auto& st : set.feasible[i * set.feasible.size() / 6].states) s.positions.push_back(st.position);
    s.probability = 0.3 / static_cast<double>(i + 1);
    selected.push_back(s);
  }
  std::size_t refitted = 0;
  // A wide, low figure: the subject runs across the middle, so no corner has room.
  for (auto [side, height] : {std::pair{160, 160}, {300, 150}, {512, 512}, {1024, 1024}}) {
    FigureOptions options;
    options.width_px = side;
    options.height_px = height;
    options.title = "hand-made  minFDE6 12.34 m  oracle FDE 0.50 m";
    const render::Figure figure = build_figure(scene, sample_at_19(), &set, selected, options);
    // Too small for a legend anywhere off the subject: none rather than one that hides it.
    if (side < 200 && !figure.legend) continue;
    ASSERT_TRUE(figure.legend) << side;
    const auto placement = render::legend_placement(figure);
    ASSERT_TRUE(placement);
    EXPECT_TRUE(placement->clear) << side;
    for (const auto& layer : figure.layers)
      if (layer.keep_clear)
        for (const auto& p : layer.primitives) EXPECT_FALSE(render::primitive_meets(p, placement->box, figure.view)) << side;
    // Text scales with the figure.
    EXPECT_LE(figure.legend->text_px, side <= 512 ? 8.5 : 12.0);
    const render::View first_fit = figure_view(scene, sample_at_19(), &set, selected, options);
    refitted += figure.view.metres_per_pixel != first_fit.metres_per_pixel || figure.view.centre_x != first_fit.centre_x ||
                figure.view.centre_y != first_fit.centre_y;
  }
  // The smallest figures leave no free corner: they were fitted beside a legend strip.
  EXPECT_GT(refitted, 0u);
}

}  // namespace
}  // namespace prime::figures
