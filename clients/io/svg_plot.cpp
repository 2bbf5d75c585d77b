#include "clients/io/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "protocol/xml_text.hpp"

namespace pdr::io {

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over `span`.
double tick_step(double span, int count) {
  const double raw = span / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void include(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  double span() const { return hi - lo; }
};

}  // namespace

std::string series_color(std::size_t i) {
  static const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return palette[i % (sizeof palette / sizeof palette[0])];
}

std::string render_svg(const Plot& plot) {
  const double left = 60, right = 150, top = 30, bottom = 45;
  const double plot_w = plot.width_px - left - right, plot_h = plot.height_px - top - bottom;
  Range xr, yr;
  for (const auto& s : plot.series) {
    for (const auto& p : s.points) {
      if (!p.allFinite()) continue;
      xr.include(p.x());
      yr.include(p.y());
    }
  }
  if (!(xr.span() >= 0)) xr = {0, 1};
  if (!(yr.span() >= 0)) yr = {0, 1};
  if (xr.span() == 0) xr = {xr.lo - 1, xr.hi + 1};
  if (yr.span() == 0) yr = {yr.lo - 1, yr.hi + 1};
  double sx = plot_w / xr.span(), sy = plot_h / yr.span();
  if (plot.equal_aspect) {
    const double s = std::min(sx, sy);
    // Centre the data in the plot area at one scale for both axes.
    const double cx = (xr.lo + xr.hi) / 2, cy = (yr.lo + yr.hi) / 2;
    xr = {cx - plot_w / s / 2, cx + plot_w / s / 2};
    yr = {cy - plot_h / s / 2, cy + plot_h / s / 2};
    sx = sy = s;
  }
  auto px = [&](double x) { return left + (x - xr.lo) * sx; };
  auto py = [&](double y) { return top + plot_h - (y - yr.lo) * sy; };

  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(plot.width_px) +
                    "\" height=\"" + std::to_string(plot.height_px) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg += "<text x=\"" + number(left + plot_w / 2) + "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" +
         protocol::xml_text(plot.title) + "</text>\n";
  const double xstep = tick_step(xr.span(), 6), ystep = tick_step(yr.span(), 6);
  for (double x = std::ceil(xr.lo / xstep) * xstep; x <= xr.hi + 1e-9; x += xstep) {
    svg += "<line x1=\"" + number(px(x)) + "\" y1=\"" + number(top) + "\" x2=\"" + number(px(x)) + "\" y2=\"" +
           number(top + plot_h) + "\" stroke=\"#e0e0e0\"/>\n";
    svg += "<text x=\"" + number(px(x)) + "\" y=\"" + number(top + plot_h + 15) + "\" text-anchor=\"middle\">" +
           number(x) + "</text>\n";
  }
  for (double y = std::ceil(yr.lo / ystep) * ystep; y <= yr.hi + 1e-9; y += ystep) {
    svg += "<line x1=\"" + number(left) + "\" y1=\"" + number(py(y)) + "\" x2=\"" + number(left + plot_w) + "\" y2=\"" +
           number(py(y)) + "\" stroke=\"#e0e0e0\"/>\n";
    svg += "<text x=\"" + number(left - 5) + "\" y=\"" + number(py(y) + 4) + "\" text-anchor=\"end\">" + number(y) +
           "</text>\n";
  }
  svg += "<rect x=\"" + number(left) + "\" y=\"" + number(top) + "\" width=\"" + number(plot_w) + "\" height=\"" +
         number(plot_h) + "\" fill=\"none\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + number(left + plot_w / 2) + "\" y=\"" + number(plot.height_px - 8) +
         "\" text-anchor=\"middle\">" + protocol::xml_text(plot.x_label) + "</text>\n";
  svg += "<text transform=\"translate(15," + number(top + plot_h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         protocol::xml_text(plot.y_label) + "</text>\n";
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const auto& s = plot.series[i];
    std::string points;
    for (const auto& p : s.points) {
      if (p.allFinite()) points += number(px(p.x())) + "," + number(py(p.y())) + " ";
    }
    svg += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.5\"" +
           (s.dashed ? " stroke-dasharray=\"5,3\"" : "") + " points=\"" + points + "\"/>\n";
    const double ly = top + 10 + 18 * static_cast<double>(i);
    svg += "<line x1=\"" + number(left + plot_w + 10) + "\" y1=\"" + number(ly) + "\" x2=\"" +
           number(left + plot_w + 30) + "\" y2=\"" + number(ly) + "\" stroke=\"" + s.color + "\" stroke-width=\"2\"" +
           (s.dashed ? " stroke-dasharray=\"5,3\"" : "") + "/>\n";
    svg += "<text x=\"" + number(left + plot_w + 35) + "\" y=\"" + number(ly + 4) + "\">" + protocol::xml_text(s.name) +
           "</text>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace pdr::io
