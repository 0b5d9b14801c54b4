#include "report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace idvo::report {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = kInf, hi = -kInf;
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool Empty() const { return !(lo <= hi); }
};

std::string Num(double v) {
  if (!std::isfinite(v)) v = 0.0;  // never "nan" in an attribute (callers skip such points)
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// Tick labels: as many decimals as the step needs, so neighbouring labels always differ.
std::string TickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-9) v = 0.0;
  char buf[32];
  const double magnitude = std::max(std::abs(v), step);
  if (magnitude >= 1e6 || magnitude < 1e-4) {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

double TextWidth(const std::string& text, double font_px) {
  // DejaVu Sans averages ~0.62 em per character; UTF-8 continuation bytes take no width.
  double chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) == 0x80 ? 0.0 : 1.0;
  return chars * font_px * 0.62;
}

struct Frame {
  double left = 0, top = 0, width = 0, height = 0;
  Range x, y;
  double X(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double Y(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
};

struct LegendEntry {
  std::string label, color;
  bool dashed = false;
};

// The legend entries in order of first appearance.
std::vector<LegendEntry> LegendEntries(const Plot& plot) {
  std::vector<LegendEntry> entries;
  auto add = [&](const std::string& label, const std::string& color, bool dashed) {
    if (label.empty()) return;
    for (const auto& e : entries) {
      if (e.label == label) return;
    }
    entries.push_back({label, color, dashed});
  };
  for (const Series& s : plot.series) add(s.label, s.color, s.dashed);
  for (const Box& b : plot.boxes) add(b.label, b.color, false);
  return entries;
}

void Pad(Range* r, double fraction) {
  if (r->Empty()) {
    r->lo = 0;
    r->hi = 1;
    return;
  }
  if (!(r->hi - r->lo >= 1e-12 * std::max(1.0, std::abs(r->hi)))) {
    const double d = std::max(std::abs(r->hi) * 0.05, 0.5);
    r->lo -= d;
    r->hi += d;
    return;
  }
  const double d = (r->hi - r->lo) * fraction;
  r->lo -= d;
  r->hi += d;
}

}  // namespace

bool MethodDashed(size_t index) { return index >= 8; }

const std::string& MethodColor(size_t index) {
  static const std::vector<std::string> kColors = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                   "#E69F00", "#56B4E9", "#7F3C8D", "#8C6D31"};
  return kColors[index % kColors.size()];
}

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= 0.7 * raw) break;
  }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int k = 0;; ++k) {
    const double v = first + k * step;
    if (v > hi + step * 1e-9) break;
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::vector<size_t> SimplifyPolyline(const std::vector<double>& x, const std::vector<double>& y,
                                     double tolerance) {
  const size_t n = std::min(x.size(), y.size());
  if (n <= 2) {
    std::vector<size_t> all(n);
    for (size_t i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[n - 1] = true;
  std::vector<std::pair<size_t, size_t>> stack = {{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const double dx = x[b] - x[a], dy = y[b] - y[a];
    const double length = std::hypot(dx, dy);
    double worst = -1;
    size_t at = a;
    for (size_t i = a + 1; i < b; ++i) {
      const double d = length > 0 ? std::abs(dy * (x[i] - x[a]) - dx * (y[i] - y[a])) / length
                                  : std::hypot(x[i] - x[a], y[i] - y[a]);
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = true;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  std::vector<size_t> kept;
  for (size_t i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return kept;
}

namespace {

// The legend's entries wrapped into rows that fit the figure's width.
std::vector<std::vector<size_t>> LegendRows(const std::vector<LegendEntry>& legend, double w) {
  std::vector<std::vector<size_t>> rows(1);
  double row_width = 0;
  for (size_t i = 0; i < legend.size(); ++i) {
    const double item = 28 + TextWidth(legend[i].label, 12) + 16;
    if (row_width + item > w - 80 && !rows.back().empty()) {
      rows.emplace_back();
      row_width = 0;
    }
    rows.back().push_back(i);
    row_width += item;
  }
  return rows;
}

// The data ranges of the plot area: the data, padded, or the plot's fixed ranges; with
// equal_aspect, one unit as many pixels on both axes.
void FitRanges(const Plot& plot, Frame* frame) {
  Frame& f = *frame;
  const bool boxes = !plot.categories.empty();
  for (const Series& s : plot.series) {
    for (double v : s.x) f.x.Add(v);
    for (double v : s.y) f.y.Add(v);
  }
  for (const PointMark& p : plot.points) {
    f.x.Add(p.x);
    f.y.Add(p.y);
  }
  for (const VerticalLine& l : plot.vertical_lines) f.x.Add(l.x);
  for (const Box& b : plot.boxes) {
    for (double v : {b.p05, b.p95, b.mean}) f.y.Add(v);
  }
  if (plot.y_from_zero) f.y.Add(0.0);
  if (boxes) {
    f.x.lo = -0.5;
    f.x.hi = static_cast<double>(plot.categories.size()) - 0.5;
  } else {
    Pad(&f.x, plot.equal_aspect ? 0.04 : 0.0);
  }
  const bool y_zero_floor = plot.y_from_zero && f.y.lo >= 0;
  Pad(&f.y, 0.05);
  if (y_zero_floor) f.y.lo = 0.0;
  if (plot.x_range) {
    f.x.lo = plot.x_range->first;
    f.x.hi = plot.x_range->second;
    if (!(f.x.hi > f.x.lo)) Pad(&f.x, 0.0);
  }
  if (plot.y_range) {
    f.y.lo = plot.y_range->first;
    f.y.hi = plot.y_range->second;
    if (!(f.y.hi > f.y.lo)) Pad(&f.y, 0.0);
  }
  if (plot.equal_aspect) {
    // Widen the tighter axis so one unit is as many pixels on both.
    const double per_px = std::max((f.x.hi - f.x.lo) / f.width, (f.y.hi - f.y.lo) / f.height);
    const double cx = 0.5 * (f.x.lo + f.x.hi), cy = 0.5 * (f.y.lo + f.y.hi);
    f.x.lo = cx - 0.5 * per_px * f.width;
    f.x.hi = cx + 0.5 * per_px * f.width;
    f.y.lo = cy - 0.5 * per_px * f.height;
    f.y.hi = cy + 0.5 * per_px * f.height;
  }
}

void DrawLegend(const std::vector<LegendEntry>& legend,
                const std::vector<std::vector<size_t>>& rows, const Frame& f, std::string* out) {
  std::string& svg = *out;
  for (size_t r = 0; r < rows.size(); ++r) {
    double x = f.left;
    const double y = 30 + 18.0 * static_cast<double>(r) + 9;
    for (size_t i : rows[r]) {
      const std::string& label = legend[i].label;
      svg += "<line x1=\"" + Num(x) + "\" y1=\"" + Num(y) + "\" x2=\"" + Num(x + 22) + "\" y2=\"" +
             Num(y) + "\" stroke=\"" + legend[i].color + "\" stroke-width=\"3\"" +
             (legend[i].dashed ? " stroke-dasharray=\"6 4\"" : "") + "/>";
      svg += "<text x=\"" + Num(x + 28) + "\" y=\"" + Num(y + 4) + "\">" + EscapeXml(label) +
             "</text>\n";
      x += 28 + TextWidth(label, 12) + 16;
    }
  }
}

// The grid, the ticks and their labels, the axis labels and the note.
void DrawAxes(const Plot& plot, const Frame& f, double h, std::string* out) {
  std::string& svg = *out;
  const bool boxes = !plot.categories.empty();
  svg += "<g stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  const std::vector<double> yticks =
      NiceTicks(f.y.lo, f.y.hi, std::max(3, static_cast<int>(f.height / 45)));
  const std::vector<double> xticks =
      boxes ? std::vector<double>{}
            : NiceTicks(f.x.lo, f.x.hi, std::max(3, static_cast<int>(f.width / 90)));
  for (double t : yticks) {
    svg += "<line x1=\"" + Num(f.left) + "\" y1=\"" + Num(f.Y(t)) + "\" x2=\"" +
           Num(f.left + f.width) + "\" y2=\"" + Num(f.Y(t)) + "\"/>\n";
  }
  for (double t : xticks) {
    svg += "<line x1=\"" + Num(f.X(t)) + "\" y1=\"" + Num(f.top) + "\" x2=\"" + Num(f.X(t)) +
           "\" y2=\"" + Num(f.top + f.height) + "\"/>\n";
  }
  svg += "</g>\n<g fill=\"#333333\">\n";
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  for (double t : yticks) {
    svg += "<text x=\"" + Num(f.left - 6) + "\" y=\"" + Num(f.Y(t) + 4) +
           "\" text-anchor=\"end\">" + TickLabel(t, ystep) + "</text>\n";
  }
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  for (double t : xticks) {
    svg += "<text x=\"" + Num(f.X(t)) + "\" y=\"" + Num(f.top + f.height + 16) +
           "\" text-anchor=\"middle\">" + TickLabel(t, xstep) + "</text>\n";
  }
  for (size_t c = 0; c < plot.categories.size(); ++c) {
    svg += "<text x=\"" + Num(f.X(static_cast<double>(c))) + "\" y=\"" +
           Num(f.top + f.height + 16) + "\" text-anchor=\"middle\">" +
           EscapeXml(plot.categories[c]) + "</text>\n";
  }
  svg += "</g>\n";
  svg += "<text x=\"" + Num(f.left + f.width / 2) + "\" y=\"" + Num(f.top + f.height + 36) +
         "\" text-anchor=\"middle\">" + EscapeXml(plot.x_label) + "</text>\n";
  svg += "<text transform=\"translate(16 " + Num(f.top + f.height / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + EscapeXml(plot.y_label) + "</text>\n";
  if (!plot.note.empty()) {
    svg += "<text x=\"" + Num(f.left) + "\" y=\"" + Num(h - 6) +
           "\" font-size=\"11\" fill=\"#555555\">" + EscapeXml(plot.note) + "</text>\n";
  }
}

void DrawVerticalLines(const Plot& plot, const Frame& f, std::string* out) {
  std::string& svg = *out;
  for (const VerticalLine& l : plot.vertical_lines) {
    if (!std::isfinite(l.x)) continue;
    const double x = f.X(l.x);
    svg += "<line x1=\"" + Num(x) + "\" y1=\"" + Num(f.top) + "\" x2=\"" + Num(x) + "\" y2=\"" +
           Num(f.top + f.height) + "\" stroke=\"" + l.color +
           "\" stroke-width=\"1.2\" stroke-dasharray=\"5 4\"/>\n";
    if (!l.label.empty()) {
      const bool right_half = x > f.left + f.width * 0.75;
      svg += "<text x=\"" + Num(x + (right_half ? -4 : 4)) + "\" y=\"" + Num(f.top + 13) +
             "\" font-size=\"11\" fill=\"" + l.color + "\" text-anchor=\"" +
             (right_half ? "end" : "start") + "\">" + EscapeXml(l.label) + "</text>\n";
    }
  }
}

// Each series: a step outline, or runs of finite points (markers, and a polyline simplified to
// within a third of a pixel).
void DrawSeries(const Plot& plot, const Frame& f, std::string* out) {
  std::string& svg = *out;
  for (const Series& s : plot.series) {
    const std::string stroke = "fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"" +
                               Num(s.width) + "\" stroke-linejoin=\"round\"" +
                               (s.dashed ? " stroke-dasharray=\"6 4\"" : "");
    std::vector<double> px, py;
    if (s.style == SeriesStyle::kStep) {
      // Bin edges x[0..n], heights y[0..n-1]: a closed outline from the axis up and down.
      const size_t n = std::min(s.y.size(), s.x.empty() ? 0 : s.x.size() - 1);
      if (n == 0) continue;
      px.push_back(f.X(s.x[0]));
      py.push_back(f.Y(std::max(f.y.lo, 0.0)));
      for (size_t i = 0; i < n; ++i) {
        const double v = std::isfinite(s.y[i]) ? s.y[i] : 0.0;
        px.push_back(f.X(s.x[i]));
        py.push_back(f.Y(v));
        px.push_back(f.X(s.x[i + 1]));
        py.push_back(f.Y(v));
      }
      px.push_back(f.X(s.x[n]));
      py.push_back(f.Y(std::max(f.y.lo, 0.0)));
      svg += "<polyline " + stroke + " points=\"";
      for (size_t i = 0; i < px.size(); ++i) svg += Num(px[i]) + "," + Num(py[i]) + " ";
      svg += "\"/>\n";
      continue;
    }
    // Runs of finite points, each simplified to within a third of a pixel.
    const size_t n = std::min(s.x.size(), s.y.size());
    size_t i = 0;
    while (i < n) {
      while (i < n && !(std::isfinite(s.x[i]) && std::isfinite(s.y[i]))) ++i;
      px.clear();
      py.clear();
      while (i < n && std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        px.push_back(f.X(s.x[i]));
        py.push_back(f.Y(s.y[i]));
        ++i;
      }
      if (px.empty()) continue;
      if (px.size() == 1 || s.style == SeriesStyle::kLineMarkers) {
        for (size_t k = 0; k < px.size(); ++k) {
          svg += "<circle cx=\"" + Num(px[k]) + "\" cy=\"" + Num(py[k]) + "\" r=\"3\" fill=\"" +
                 s.color + "\"/>";
        }
        svg += "\n";
      }
      if (px.size() > 1) {
        svg += "<polyline " + stroke + " points=\"";
        for (size_t k : SimplifyPolyline(px, py, 0.33)) svg += Num(px[k]) + "," + Num(py[k]) + " ";
        svg += "\"/>\n";
      }
    }
  }
}

// Box plots: the boxes of one category side by side, in legend order.
void DrawBoxes(const Plot& plot, const std::vector<LegendEntry>& legend, const Frame& f,
               std::string* out) {
  std::string& svg = *out;
  std::map<std::string, size_t> slot;
  for (const auto& e : legend) slot.emplace(e.label, slot.size());
  const double slots = std::max<double>(1.0, static_cast<double>(slot.size()));
  const double category_px = f.width / static_cast<double>(plot.categories.size());
  const double box_px = std::min(48.0, 0.8 * category_px / slots);
  for (const Box& b : plot.boxes) {
    const double k = static_cast<double>(slot.count(b.label) ? slot.at(b.label) : 0);
    const double cx = f.X(static_cast<double>(b.category)) + (k - (slots - 1) / 2) * box_px;
    const double half = box_px * 0.38;
    svg += "<g stroke=\"" + b.color + "\" stroke-width=\"1.5\" fill=\"none\">";
    svg += "<line x1=\"" + Num(cx) + "\" y1=\"" + Num(f.Y(b.p05)) + "\" x2=\"" + Num(cx) +
           "\" y2=\"" + Num(f.Y(b.q1)) + "\"/>";
    svg += "<line x1=\"" + Num(cx) + "\" y1=\"" + Num(f.Y(b.q3)) + "\" x2=\"" + Num(cx) +
           "\" y2=\"" + Num(f.Y(b.p95)) + "\"/>";
    for (double v : {b.p05, b.p95}) {
      svg += "<line x1=\"" + Num(cx - half / 2) + "\" y1=\"" + Num(f.Y(v)) + "\" x2=\"" +
             Num(cx + half / 2) + "\" y2=\"" + Num(f.Y(v)) + "\"/>";
    }
    svg += "<rect x=\"" + Num(cx - half) + "\" y=\"" + Num(f.Y(b.q3)) + "\" width=\"" +
           Num(2 * half) + "\" height=\"" + Num(std::max(1.0, f.Y(b.q1) - f.Y(b.q3))) +
           "\" fill=\"" + b.color + "\" fill-opacity=\"0.18\"/>";
    svg += "<line x1=\"" + Num(cx - half) + "\" y1=\"" + Num(f.Y(b.median)) + "\" x2=\"" +
           Num(cx + half) + "\" y2=\"" + Num(f.Y(b.median)) + "\" stroke-width=\"2.5\"/>";
    svg += "<circle cx=\"" + Num(cx) + "\" cy=\"" + Num(f.Y(b.mean)) + "\" r=\"3\" fill=\"" +
           b.color + "\"/>";
    svg += "</g>\n";
  }
}

void DrawPoints(const Plot& plot, const Frame& f, std::string* out) {
  std::string& svg = *out;
  for (const PointMark& p : plot.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const double x = f.X(p.x), y = f.Y(p.y);
    if (p.square) {
      svg += "<rect x=\"" + Num(x - 5) + "\" y=\"" + Num(y - 5) +
             "\" width=\"10\" height=\"10\" fill=\"#ffffff\" stroke=\"" + p.color +
             "\" stroke-width=\"2\"/>";
    } else {
      svg += "<circle cx=\"" + Num(x) + "\" cy=\"" + Num(y) + "\" r=\"5\" fill=\"" + p.color +
             "\" stroke=\"#ffffff\" stroke-width=\"1.5\"/>";
    }
    if (!p.label.empty()) {
      svg += "<text x=\"" + Num(x + 8) + "\" y=\"" + Num(y - 7) + "\" font-size=\"11\" fill=\"" +
             p.color + "\">" + EscapeXml(p.label) + "</text>";
    }
    svg += "\n";
  }
}

}  // namespace

std::string RenderSvg(const Plot& plot) {
  const double w = plot.width;
  double h = plot.height;
  const auto legend = LegendEntries(plot);
  const std::vector<std::vector<size_t>> rows = LegendRows(legend, w);
  const double legend_height = legend.empty() ? 0 : 18.0 * static_cast<double>(rows.size()) + 4;
  // A long legend makes the figure taller instead of squeezing the plot area.
  const double below = 46 + (plot.note.empty() ? 0 : 16);
  h = std::max(h, 30 + legend_height + below + 120);

  Frame f;
  f.left = 74;
  f.top = 30 + legend_height;
  f.width = w - f.left - 20;
  f.height = h - f.top - below;
  FitRanges(plot, &f);

  std::string svg;
  svg.reserve(16384);
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + Num(w) + " " + Num(h) +
         "\" width=\"" + Num(w) + "\" height=\"" + Num(h) +
         "\" font-family=\"DejaVu Sans, Arial, Helvetica, sans-serif\" font-size=\"12\">\n";
  svg += "<title>" + EscapeXml(plot.title) + "</title>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += "<text x=\"" + Num(w / 2) + "\" y=\"19\" text-anchor=\"middle\" font-size=\"14\" " +
         "font-weight=\"bold\">" + EscapeXml(plot.title) + "</text>\n";
  DrawLegend(legend, rows, f, &svg);
  DrawAxes(plot, f, h, &svg);
  // Data, clipped to the plot area: a nested <svg> clips without an id (several plots share
  // one page, so ids would have to be unique).
  svg += "<svg x=\"" + Num(f.left) + "\" y=\"" + Num(f.top) + "\" width=\"" + Num(f.width) +
         "\" height=\"" + Num(f.height) + "\" viewBox=\"" + Num(f.left) + " " + Num(f.top) + " " +
         Num(f.width) + " " + Num(f.height) + "\" overflow=\"hidden\">\n";
  DrawVerticalLines(plot, f, &svg);
  DrawSeries(plot, f, &svg);
  if (!plot.categories.empty()) DrawBoxes(plot, legend, f, &svg);
  DrawPoints(plot, f, &svg);
  svg += "</svg>\n";
  svg += "<rect x=\"" + Num(f.left) + "\" y=\"" + Num(f.top) + "\" width=\"" + Num(f.width) +
         "\" height=\"" + Num(f.height) + "\" fill=\"none\" stroke=\"#888888\"/>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace idvo::report
