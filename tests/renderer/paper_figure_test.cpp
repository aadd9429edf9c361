// The figures `prime render` makes with no option but the scene, on real NGSIM scenes:
// what the paper's qualitative figure shows (candidates, the K modes with probabilities,
// the truth on top) and failure grids whose legend leaves the subject visible.
#include "cli/cli_runner.h"
#include "io/dataset.h"
#include "pipeline/param_catalog.h"
#include "renderer/png_decode.h"
#include "scene/samples.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <pugixml.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace prime {
namespace {

namespace fs = std::filesystem;
using prime::testing::CliRun;
using prime::testing::run_prime;
using prime::testing::scratch_dir;

// A real NGSIM scene with samples (Lankershim, an urban intersection).
constexpr const char* kScene = "USA_Lanker-1_2_T-1";

std::optional<fs::path> ngsim_dir() {
  const auto data = prime::testing::shared_data_dir();
  if (!data || !fs::exists(*data / "commonroad" / "ngsim")) return std::nullopt;
  return *data / "commonroad" / "ngsim";
}

#define REQUIRE_NGSIM(var)                                                              \
  const auto var##_opt = ngsim_dir();                                                   \
  if (!var##_opt) GTEST_SKIP() << "../shared/data/commonroad/ngsim not found (set PRIME_SHARED_DATA)"; \
  const fs::path var = *var##_opt

struct Point {
  double x = 0, y = 0;
};

std::vector<Point> points_of(const pugi::xml_node& node) {
  std::vector<Point> out;
  std::istringstream in(node.attribute("points").as_string());
  std::string pair;
  while (in >> pair) {
    Point p;
    if (std::sscanf(pair.c_str(), "%lf,%lf", &p.x, &p.y) == 2) out.push_back(p);
  }
  return out;
}

struct Rect {
  double x0, y0, x1, y1;
  bool contains(Point p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};

Rect bounding_rect(const std::vector<Point>& pts) {
  Rect r{1e300, 1e300, -1e300, -1e300};
  for (const auto& p : pts) r = {std::min(r.x0, p.x), std::min(r.y0, p.y), std::max(r.x1, p.x), std::max(r.y1, p.y)};
  return r;
}

// Segment a-b against an axis-aligned rectangle (Liang-Barsky), independent of the
// renderer's own test.
bool segment_hits(Point a, Point b, const Rect& r) {
  double t0 = 0, t1 = 1;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {a.x - r.x0, r.x1 - a.x, a.y - r.y0, r.y1 - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

bool polyline_hits(const std::vector<Point>& pts, const Rect& r, bool closed) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    if (segment_hits(pts[i], pts[i + 1], r)) return true;
  if (closed && pts.size() > 2 && segment_hits(pts.back(), pts.front(), r)) return true;
  return pts.size() == 1 && r.contains(pts[0]);
}

bool polygon_contains(const std::vector<Point>& pts, Point q) {
  bool inside = false;
  for (std::size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++)
    if ((pts[i].y > q.y) != (pts[j].y > q.y) &&
        q.x < (pts[j].x - pts[i].x) * (q.y - pts[i].y) / (pts[j].y - pts[i].y) + pts[i].x)
      inside = !inside;
  return inside;
}

pugi::xml_node layer(const pugi::xml_node& svg, const char* name) {
  return svg.find_child_by_attribute("g", "data-layer", name);
}

std::vector<pugi::xml_node> of_kind(const pugi::xml_node& root, const char* kind) {
  std::vector<pugi::xml_node> out;
  for (const auto& x : root.select_nodes((std::string(".//*[@data-kind='") + kind + "']").c_str())) out.push_back(x.node());
  return out;
}

TEST(PaperFigure, DefaultSvgDrawsTheModesWithProbabilitiesUnderTheTruth) {
  REQUIRE_NGSIM(ngsim);
  const fs::path out = scratch_dir("paper_figure_svg") / "f.svg";
  const CliRun r = run_prime("render --data " + ngsim.string() + " --scene " + kScene + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(out.c_str()));
  const pugi::xml_node svg = doc.child("svg");
  // Drawing order is document order: gt after selected and after the candidates, and
  // only the overlays (legend, scale bar, title) after the truth.
  std::vector<std::string> order;
  for (const auto& g : svg.children("g")) order.push_back(g.attribute("data-layer").as_string());
  const auto index = [&](const std::string& name) {
    return static_cast<long>(std::find(order.begin(), order.end(), name) - order.begin());
  };
  ASSERT_LT(index("gt"), static_cast<long>(order.size()));
  ASSERT_LT(index("selected"), static_cast<long>(order.size())) << "the default figure draws the selected modes";
  ASSERT_LT(index("candidates"), static_cast<long>(order.size()));
  EXPECT_GT(index("gt"), index("selected"));
  EXPECT_GT(index("gt"), index("candidates"));
  for (std::size_t i = static_cast<std::size_t>(index("gt")) + 1; i < order.size(); ++i)
    EXPECT_TRUE(order[i] == "legend" || order[i] == "scale-bar" || order[i] == "title") << order[i];

  // K = 6 modes, each with its probability written as text; together they sum to at most 1.
  const auto modes = of_kind(layer(svg, "selected"), "selected");
  const auto labels = of_kind(layer(svg, "selected"), "probability");
  EXPECT_EQ(modes.size(), 6u);
  ASSERT_EQ(labels.size(), modes.size());
  double total = 0.0;
  for (const auto& t : labels) {
    const std::string text = t.child_value();
    double p = -1.0;
    ASSERT_EQ(std::sscanf(text.c_str(), "%lf", &p), 1) << text;
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    total += p;
  }
  EXPECT_LE(total, 1.0 + 0.03);  // rounded to two decimals each
  // The truth starts at the target: its first point is the target's marker.
  const auto truth = of_kind(layer(svg, "gt"), "ground-truth");
  const auto target = of_kind(layer(svg, "history"), "target-position");
  ASSERT_EQ(truth.size(), 1u);
  ASSERT_EQ(target.size(), 1u);
  const Point start = points_of(truth[0]).front();
  EXPECT_NEAR(start.x, target[0].attribute("cx").as_double(), 0.11);
  EXPECT_NEAR(start.y, target[0].attribute("cy").as_double(), 0.11);

  // --no-probs leaves the numbers out.
  const CliRun bare = run_prime("render --data " + ngsim.string() + " --scene " + kScene + " --no-probs --out " + out.string());
  ASSERT_EQ(bare.status, 0) << bare.err;
  pugi::xml_document doc2;
  ASSERT_TRUE(doc2.load_file(out.c_str()));
  EXPECT_TRUE(of_kind(doc2, "probability").empty());
  EXPECT_EQ(of_kind(doc2, "selected").size(), 6u);
}

TEST(PaperFigure, PngShowsTheTruthsEndMarkerAtItsProjectedPixel) {
  REQUIRE_NGSIM(ngsim);
  const fs::path dir = scratch_dir("paper_figure_png");
  const std::string base = "render --data " + ngsim.string() + " --scene " + kScene + " --out ";
  ASSERT_EQ(run_prime(base + (dir / "f.svg").string()).status, 0);
  const CliRun r = run_prime(base + (dir / "f.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  // Where the truth ends, from the scene itself, projected with the figure's view (the
  // SVG of the same command states it).
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir / "f.svg").c_str()));
  const pugi::xml_node svg = doc.child("svg");
  double cx = 0, cy = 0;
  ASSERT_EQ(std::sscanf(svg.attribute("data-centre").as_string(), "%lf %lf", &cx, &cy), 2);
  const double mpp = svg.attribute("data-metres-per-pixel").as_double();
  const int width = svg.attribute("width").as_int(), height = svg.attribute("height").as_int();
  const io::DatasetIndex index = io::index_dataset(ngsim.string());
  const auto entry = std::find_if(index.scenes.begin(), index.scenes.end(), [](const auto& e) { return e.id == kScene; });
  ASSERT_NE(entry, index.scenes.end());
  const Scene scene = io::load_scene(*entry);
  const SampleSelection selection = select_samples(scene, SampleSettings::from(default_params()));
  ASSERT_FALSE(selection.samples.empty());
  const PredictionSample& sample = selection.samples.front();  // the scene's default sample
  const std::string title = of_kind(svg, "title").at(0).child_value();
  ASSERT_NE(title.find("target " + sample.target_id + " "), std::string::npos) << title;
  const Track* target = scene.find_track(sample.target_id);
  ASSERT_NE(target, nullptr);
  std::size_t last = sample.last_step();
  while (last > sample.t0 && !target->valid[last]) --last;
  const Vec2 end = target->position[last];
  const double px = (end.x() - cx) / mpp + 0.5 * width, py = 0.5 * height - (end.y() - cy) / mpp;

  const std::string bytes = prime::testing::read_file(dir / "f.png");
  const render::RgbaImage img = prime::testing::decode_png(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
  ASSERT_EQ(img.width, width);
  // The marker is the truth's green (#2ca02c), opaque, on top of any mode ending there.
  const render::Rgba c = img.at(static_cast<int>(px), static_cast<int>(py));
  EXPECT_NEAR(c.r, 0x2c, 12) << "pixel " << px << "," << py;
  EXPECT_NEAR(c.g, 0xa0, 12);
  EXPECT_NEAR(c.b, 0x2c, 12);
}

TEST(PaperFigure, FailureGridLegendsNeverCoverTheSubject) {
  REQUIRE_NGSIM(ngsim);
  const fs::path out = scratch_dir("paper_figure_failures") / "failures.svg";
  const CliRun r = run_prime("render --data " + ngsim.string() + " --grid 2x2 --failures --limit 60 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(out.c_str()));
  std::size_t tiles = 0;
  for (const auto& tile : doc.child("svg").children("svg")) {
    ++tiles;
    const std::string id = tile.attribute("data-tile").as_string();
    // The caption says how far off PRIME was, what the best candidate could do, and which
    // stage missed.
    const auto titles = of_kind(tile, "title");
    ASSERT_EQ(titles.size(), 1u) << "tile " << id;
    const std::string caption = titles[0].child_value();
    EXPECT_NE(caption.find("minFDE6 "), std::string::npos) << caption;
    EXPECT_NE(caption.find(" oracle "), std::string::npos) << caption;
    EXPECT_TRUE(caption.find("evaluator miss") != std::string::npos || caption.find("generator miss") != std::string::npos)
        << caption;
    const auto boxes = of_kind(tile, "legend-box");
    ASSERT_EQ(boxes.size(), 1u) << "tile " << id;
    const Rect legend = bounding_rect(points_of(boxes[0]));
    const double tile_w = tile.attribute("width").as_double();
    // It scales with the tile: well under half its width.
    EXPECT_LT(legend.x1 - legend.x0, 0.45 * tile_w) << "tile " << id;

    const auto target = of_kind(tile, "target-box");
    ASSERT_EQ(target.size(), 1u) << "tile " << id;
    const auto target_pts = points_of(target[0]);
    EXPECT_FALSE(polyline_hits(target_pts, legend, true)) << "tile " << id << ": legend over the target";
    EXPECT_FALSE(polygon_contains(target_pts, {0.5 * (legend.x0 + legend.x1), 0.5 * (legend.y0 + legend.y1)}));
    for (const auto& truth : of_kind(tile, "ground-truth"))
      EXPECT_FALSE(polyline_hits(points_of(truth), legend, false)) << "tile " << id << ": legend over the truth";
    const auto modes = of_kind(tile, "selected");
    EXPECT_EQ(modes.size(), 6u) << "tile " << id;
    for (const auto& mode : modes)
      EXPECT_FALSE(polyline_hits(points_of(mode), legend, false))
          << "tile " << id << ": legend over mode " << mode.attribute("data-rank").as_string();
    // The subject is in view: the target box and the truth lie inside the tile.
    const Rect inside{0, 0, tile_w, tile.attribute("height").as_double()};
    for (const auto& p : target_pts) EXPECT_TRUE(inside.contains(p)) << "tile " << id;
  }
  EXPECT_EQ(tiles, 4u);
}

}  // namespace
}  // namespace prime
