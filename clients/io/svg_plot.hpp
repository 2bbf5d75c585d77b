#pragma once
// A small line-plot writer (SVG text) for evaluation figures: tracks, cumulative error curves.
// No dependency; the caller writes the string to a file.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace pdr::io {

struct PlotSeries {
  std::string name;
  std::vector<Eigen::Vector2d> points;
  std::string color = "#1f77b4";  // any SVG colour
  bool dashed = false;
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  bool equal_aspect = false;  // metres on both axes: one unit is as long on x as on y
  int width_px = 640;
  int height_px = 480;
};

/// The plot as a standalone SVG document, with axes, ticks, grid and a legend.
std::string render_svg(const Plot& plot);

/// A fixed palette for the i-th series.
std::string series_color(std::size_t i);

}  // namespace pdr::io
