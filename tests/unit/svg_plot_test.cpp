#include "clients/io/svg_plot.hpp"

#include <gtest/gtest.h>

using namespace pdr::io;

TEST(SvgPlotTest, DrawsEverySeriesWithLegendAndEscapedText) {
  Plot plot;
  plot.title = "Track <A & B>";
  plot.series.push_back({"estimated", {{0, 0}, {1, 1}, {2, 0}}, series_color(0), false});
  plot.series.push_back({"true", {{0, 0}, {1, 1.2}}, series_color(1), true});
  const std::string svg = render_svg(plot);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("Track &lt;A &amp; B&gt;"), std::string::npos);
  std::size_t polylines = 0;
  for (auto pos = svg.find("<polyline"); pos != std::string::npos; pos = svg.find("<polyline", pos + 1)) ++polylines;
  EXPECT_EQ(polylines, 2u);
  EXPECT_NE(svg.find(">estimated</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(SvgPlotTest, EqualAspectUsesOneScaleForBothAxes) {
  Plot plot;
  plot.equal_aspect = true;
  plot.width_px = 600;
  plot.height_px = 400;
  plot.series.push_back({"square", {{0, 0}, {10, 0}, {10, 10}, {0, 10}}, "#000", false});
  const std::string svg = render_svg(plot);
  // A 10 m x 10 m square must render as a square: its pixel width equals its pixel height.
  const auto pts = svg.substr(svg.find("points=\"") + 8);
  double x0, y0, x1, y1, x2, y2;
  ASSERT_EQ(std::sscanf(pts.c_str(), "%lf,%lf %lf,%lf %lf,%lf", &x0, &y0, &x1, &y1, &x2, &y2), 6);
  EXPECT_NEAR(x1 - x0, y1 - y2, 1e-3);
  EXPECT_GT(x1 - x0, 100);
}
