#include "renderer/chart.h"
#include "renderer/svg.h"

#include <gtest/gtest.h>

#include <cmath>

namespace prime::render {
namespace {

ChartSpec two_series() {
  ChartSpec c;
  c.title = "MR6 vs drop rate";
  c.categories = {"0", "0.3", "0.6"};
  c.series = {{"prime", series_colour(0), {0.10, 0.11, 0.12}}, {"cv", series_colour(1), {0.40, 0.50, 0.60}}};
  return c;
}

// The primitives of one kind that a series drew, in order.
template <class Primitive>
std::vector<const Primitive*> drawn_by(const Figure& f, const std::string& series) {
  std::vector<const Primitive*> out;
  for (const auto& layer : f.layers)
    for (const auto& p : layer.primitives)
      if (const auto* m = std::get_if<Primitive>(&p); m && m->data.count("series") && m->data.at("series") == series)
        out.push_back(m);
  return out;
}

std::vector<const Marker*> markers_of(const Figure& f, const std::string& series) { return drawn_by<Marker>(f, series); }

TEST(Chart, LineMarkersRiseWithTheirValuesAndGoLeftToRight) {
  const Figure f = line_chart(two_series());
  const auto cv = markers_of(f, "cv"), prime = markers_of(f, "prime");
  ASSERT_EQ(cv.size(), 3u);
  ASSERT_EQ(prime.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_GT(cv[i]->at.x, cv[i - 1]->at.x);
    EXPECT_GT(cv[i]->at.y, cv[i - 1]->at.y);  // world y up: a larger value sits higher
  }
  // One linear scale through zero for both series: the zero line follows from cv's 0.4 -> 0.6
  // step (0.2 = twice prime's 0.1), and 0.4 must then sit four times as high as 0.1.
  const double zero = prime[0]->at.y - (cv[2]->at.y - cv[0]->at.y) / 2.0;
  EXPECT_NEAR((cv[0]->at.y - zero) / (prime[0]->at.y - zero), 4.0, 1e-9);
  EXPECT_EQ(cv[2]->data.at("value"), "0.6");
  validate(f);
  const std::string svg = render_svg(f);
  EXPECT_NE(svg.find("data-series=\"cv\""), std::string::npos);
}

TEST(Chart, BarsHaveHeightsProportionalToTheirValues) {
  const Figure f = bar_chart(two_series());
  std::vector<double> heights;
  for (const auto& layer : f.layers)
    for (const auto& p : layer.primitives)
      if (const auto* bar = std::get_if<PolygonShape>(&p); bar && bar->data.count("series"))
        heights.push_back(bar->points[2].y - bar->points[0].y);
  ASSERT_EQ(heights.size(), 6u);  // category-major: prime, cv per category
  EXPECT_NEAR(heights[1] / heights[0], 4.0, 1e-9);
  EXPECT_NEAR(heights[5] / heights[4], 5.0, 1e-9);
}

TEST(Chart, ASeriesOfTheWrongLengthOrANonFiniteValueIsRejected) {
  ChartSpec c = two_series();
  c.series[1].values.pop_back();
  EXPECT_THROW(line_chart(c), std::invalid_argument);
  c = two_series();
  c.series[0].values[1] = std::nan("");
  EXPECT_THROW(bar_chart(c), std::invalid_argument);
  c = two_series();
  c.series[0].values[1] = INFINITY;
  EXPECT_THROW(line_chart(c), std::invalid_argument);
}

// Validation every other epoch: the values between are not measured, not zero.
TEST(Chart, ANaNIsNotMeasuredNoMarkerAndTheLineJoinsItsNeighbours) {
  ChartSpec c;
  c.categories = {"1", "2", "3", "4", "5", "6"};
  const double gap = std::nan("");
  c.series = {{"val", series_colour(0), {gap, 5.0, 4.0, gap, 3.5, 3.0}}};
  const Figure f = line_chart(c);
  const auto markers = markers_of(f, "val");
  ASSERT_EQ(markers.size(), 4u);
  EXPECT_EQ(markers[0]->data.at("category"), "2");
  EXPECT_EQ(markers[2]->data.at("category"), "5");
  const auto lines = drawn_by<PolylineShape>(f, "val");
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0]->points.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(lines[0]->points[i].x, markers[i]->at.x);
    EXPECT_DOUBLE_EQ(lines[0]->points[i].y, markers[i]->at.y);
  }
  // The gap does not pull the axis to zero or NaN: the top tick is above the largest value.
  EXPECT_GT(markers[0]->at.y, markers[1]->at.y);
}

}  // namespace
}  // namespace prime::render
