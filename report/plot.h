#pragma once

// A small plotting model rendered to SVG: line, step and marker series on linear axes, box
// plots over categories, vertical reference lines and labelled points. Everything the report
// draws goes through it, so every plot has axes with units, a legend and the same look, and
// the same SVG becomes the PNG of `--png-dir`.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace idvo::report {

// Colour-blind-safe colours (Okabe and Ito): the ground truth is black, methods take these
// in order.
inline constexpr const char* kGroundTruthColor = "#000000";
const std::string& MethodColor(size_t index);
// Methods past the eighth reuse the colours with dashed lines.
bool MethodDashed(size_t index);
// Methods past the eighth reuse the colours with dashed lines.
bool MethodDashed(size_t index);

enum class SeriesStyle {
  kLine,         // polyline; NaN values break the line
  kLineMarkers,  // polyline with a dot on every point (few points: binned metrics)
  kStep,         // histogram outline: x holds the bin edges (n + 1), y the n heights
};

struct Series {
  std::string label;  // legend entry; empty: not in the legend
  std::string color = kGroundTruthColor;
  SeriesStyle style = SeriesStyle::kLine;
  std::vector<double> x, y;
  double width = 1.5;  // stroke width, px
  bool dashed = false;
};

// A vertical line across the plot (for example a typical value), labelled at the top.
struct VerticalLine {
  double x = 0;
  std::string label;
  std::string color = "#666666";
};

// A labelled point (trajectory start and end).
struct PointMark {
  double x = 0, y = 0;
  std::string label;
  std::string color = kGroundTruthColor;
  bool square = false;  // square instead of circle
};

// One box of a box plot: the 5th, 25th, 50th, 75th and 95th percentiles and the mean.
struct Box {
  size_t category = 0;  // index into Plot::categories
  std::string label;    // legend entry (one per distinct label)
  std::string color = kGroundTruthColor;
  double p05 = 0, q1 = 0, median = 0, q3 = 0, p95 = 0, mean = 0;
  size_t count = 0;
};

struct Plot {
  std::string title;
  std::string x_label;  // with the unit, e.g. "time (s)"
  std::string y_label;
  int width = 900;  // px (the SVG scales with the page)
  int height = 340;
  std::vector<Series> series;
  std::vector<VerticalLine> vertical_lines;
  std::vector<PointMark> points;
  std::vector<std::string> categories;  // box plots: one x slot per category
  std::vector<Box> boxes;
  std::optional<std::pair<double, double>> x_range;  // default: the data's extent
  std::optional<std::pair<double, double>> y_range;
  bool y_from_zero = false;   // include 0 in the y range
  bool equal_aspect = false;  // one metre is as long on both axes (trajectories)
  std::string note;           // small text under the plot (what was left out, and why)
};

// Tick positions at 1, 2 or 5 times a power of ten covering [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target);

// Indices of the points to keep so that the polyline stays within `tolerance` of the original
// (Ramer-Douglas-Peucker on the given coordinates, normally pixels). The first and last point
// are always kept.
std::vector<size_t> SimplifyPolyline(const std::vector<double>& x, const std::vector<double>& y,
                                     double tolerance);

// The SVG document of a plot (no external references; text uses the system sans-serif font).
std::string RenderSvg(const Plot& plot);

// Escapes &, <, >, " and ' for HTML and SVG text.
std::string EscapeXml(const std::string& text);

}  // namespace idvo::report
