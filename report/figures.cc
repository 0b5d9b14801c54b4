#include "report/figures.h"

#include "common/text_parse.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>

namespace idvo::report {

using nlohmann::json;

namespace {

std::vector<double> Finite(const std::vector<double>& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (double v : values) {
    if (std::isfinite(v)) out.push_back(v);
  }
  return out;
}

std::vector<double> Abs(std::vector<double> values) {
  for (double& v : values) v = std::abs(v);
  return values;
}

// Linear interpolation between sorted order statistics (NumPy's "linear").
double SortedPercentile(const std::vector<double>& sorted, double percent) {
  if (sorted.empty()) return std::nan("");
  const double pos = percent / 100.0 * static_cast<double>(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::string IdPart(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

std::vector<double> Slice(const std::vector<double>& v, std::pair<size_t, size_t> range) {
  return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(range.first),
                             v.begin() + static_cast<std::ptrdiff_t>(range.second));
}

const char* kAxisNames[] = {"x", "y", "z"};

// A method's curves for one sequence, with its colour and its typical values.
struct MethodCurves {
  std::string method;
  std::string color;
  bool dashed = false;
  double a_typ = 0, j_typ = 0;  // the method's own smoothness settings
  SequenceCurves curves;
};

bool AnyFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (std::isfinite(x)) return true;
  }
  return false;
}

// Empty when neither the ground truth nor any method has a value.
std::optional<Figure> HistogramFigure(const std::string& id, const std::string& title,
                                      const std::string& quantity, const std::string& unit,
                                      const std::vector<double>& gt,
                                      const std::vector<MethodCurves>& methods,
                                      std::vector<double> SequenceCurves::*pred_member,
                                      double MethodCurves::*typical_member, size_t ref,
                                      const std::string& typical_name) {
  bool any = AnyFinite(gt);
  for (const MethodCurves& m : methods) any = any || AnyFinite(m.curves.*pred_member);
  if (!any) return std::nullopt;
  const double typical = methods[ref].*typical_member;
  // The range covers the ground truth's spread and the typical value; larger predicted values
  // pile up in the last bin, which is what a saw-tooth looks like here.
  const std::vector<double> gt_abs = Abs(Finite(gt));
  const double p99 = Percentile(gt_abs, 99.0);
  const double hi = std::max({3.0 * typical, std::isfinite(p99) ? 1.25 * p99 : 0.0, 1e-6});
  const int bins = 40;
  Figure fig;
  fig.id = id;
  Plot& p = fig.plot;
  p.title = title;
  p.x_label = "|" + quantity + "| (" + unit + ")";
  p.y_label = "share of frames (%)";
  p.y_from_zero = true;
  p.height = 300;
  auto add = [&](const std::string& label, const std::string& color, bool dashed,
                 const std::vector<double>& values, double limit) {
    const Histogram h = MakeHistogram(Abs(values), 0.0, hi, bins);
    size_t above_typical = 0;
    for (double v : values) above_typical += std::isfinite(v) && std::abs(v) > limit;
    Series s;
    s.label = label + (h.count ? " (" +
                                     FormatNumber(100.0 * static_cast<double>(above_typical) /
                                                      static_cast<double>(h.count),
                                                  3) +
                                     "% above " + typical_name + ")"
                               : std::string());
    s.color = color;
    s.dashed = dashed;
    s.style = SeriesStyle::kStep;
    s.x = h.edges;
    s.y = h.percent;
    s.width = 1.8;
    p.series.push_back(std::move(s));
  };
  add("ground truth", kGroundTruthColor, false, gt, typical);
  for (const MethodCurves& m : methods) {
    add(m.method, m.color, m.dashed, m.curves.*pred_member, m.*typical_member);
  }
  // One line per distinct typical value (methods evaluated with other --a-typ/--j-typ).
  std::vector<double> values;
  for (const MethodCurves& m : methods) {
    if (std::find(values.begin(), values.end(), m.*typical_member) == values.end()) {
      values.push_back(m.*typical_member);
    }
  }
  for (double v : values) {
    std::string who;
    if (values.size() > 1) {
      for (const MethodCurves& m : methods) {
        if (m.*typical_member == v) who += (who.empty() ? " (" : ", ") + m.method;
      }
      who += ")";
    }
    p.vertical_lines.push_back(
        {v, typical_name + " = " + FormatNumber(v) + " " + unit + who, "#444444"});
  }
  p.note = "values above " + FormatNumber(hi, 3) + " " + unit + " are counted in the last bin";
  fig.caption = "Distribution of |" + quantity +
                "| per frame; the dashed line is the paper's typical value " + typical_name +
                " (the legend gives the share of frames above it).";
  return fig;
}

}  // namespace

double Percentile(std::vector<double> values, double percent) {
  values = Finite(values);
  std::sort(values.begin(), values.end());
  return SortedPercentile(values, percent);
}

Quantiles ComputeQuantiles(std::vector<double> values) {
  values = Finite(values);
  std::sort(values.begin(), values.end());
  Quantiles q;
  q.count = values.size();
  if (values.empty()) return q;
  q.p05 = SortedPercentile(values, 5);
  q.q1 = SortedPercentile(values, 25);
  q.median = SortedPercentile(values, 50);
  q.q3 = SortedPercentile(values, 75);
  q.p95 = SortedPercentile(values, 95);
  double sum = 0;
  for (double v : values) sum += v;
  q.mean = sum / static_cast<double>(values.size());
  return q;
}

Histogram MakeHistogram(const std::vector<double>& values, double lo, double hi, int bins) {
  Histogram h;
  bins = std::max(1, bins);
  const double width = (hi - lo) / bins;
  for (int i = 0; i <= bins; ++i) h.edges.push_back(lo + width * i);
  std::vector<size_t> counts(static_cast<size_t>(bins), 0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++h.count;
    int bin;
    if (v > hi) {
      ++h.above;
      bin = bins - 1;
    } else if (v < lo) {
      ++h.below;
      bin = 0;
    } else {
      bin = std::min(bins - 1, static_cast<int>((v - lo) / width));
    }
    ++counts[static_cast<size_t>(bin)];
  }
  for (size_t c : counts) {
    h.percent.push_back(h.count ? 100.0 * static_cast<double>(c) / static_cast<double>(h.count)
                                : 0.0);
  }
  return h;
}

std::pair<int, int> TopViewAxes(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& z) {
  double extent[3];
  const std::vector<double>* axes[3] = {&x, &y, &z};
  for (int a = 0; a < 3; ++a) {
    const std::vector<double> v = Finite(*axes[a]);
    extent[a] = v.empty()
                    ? 0.0
                    : *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end());
  }
  // Drop the axis of the smallest extent (KITTI: y, the vertical).
  int drop = 0;
  for (int a = 1; a < 3; ++a) {
    if (extent[a] < extent[drop]) drop = a;
  }
  const int first = drop == 0 ? 1 : 0;
  const int second = drop == 2 ? 1 : 2;
  return {first, second};
}

std::pair<size_t, size_t> CentredWindow(const std::vector<double>& times_s, double seconds) {
  if (times_s.empty()) return {0, 0};
  const double t0 = times_s.front(), t1 = times_s.back();
  if (t1 - t0 <= seconds) return {0, times_s.size()};
  const double start = 0.5 * (t0 + t1) - 0.5 * seconds;
  const auto a = std::lower_bound(times_s.begin(), times_s.end(), start);
  const auto b = std::upper_bound(times_s.begin(), times_s.end(), start + seconds);
  return {static_cast<size_t>(a - times_s.begin()), static_cast<size_t>(b - times_s.begin())};
}

SequenceCurves ReadSequenceCurves(const CsvTable& frames) {
  SequenceCurves c;
  c.time_s = frames.Numbers("time_s");
  c.speed_gt = frames.Numbers("speed_gt_mps");
  c.speed_pred = frames.Numbers("speed_pred_mps");
  c.yaw_rate_gt = frames.Numbers("yaw_rate_gt_dps");
  c.yaw_rate_pred = frames.Numbers("yaw_rate_pred_dps");
  c.accel_gt = frames.Numbers("accel_gt_mps2");
  c.accel_pred = frames.Numbers("accel_pred_mps2");
  c.jerk_gt = frames.Numbers("jerk_gt_mps3");
  c.jerk_pred = frames.Numbers("jerk_pred_mps3");
  for (int a = 0; a < 3; ++a) {
    c.gt[a] = frames.Numbers(std::string("gt_") + kAxisNames[a] + "_m");
    c.pred[a] = frames.Numbers(std::string("pred_") + kAxisNames[a] + "_m");
  }
  return c;
}

namespace {

// The sequences of all inputs, in order of first appearance.
std::vector<std::string> SequencesOf(const std::vector<PoseInput>& inputs) {
  std::vector<std::string> sequences;
  for (const PoseInput& in : inputs) {
    for (const json& s : in.doc["sequences"]) {
      const std::string name = s["name"].get<std::string>();
      if (std::find(sequences.begin(), sequences.end(), name) == sequences.end()) {
        sequences.push_back(name);
      }
    }
  }
  return sequences;
}

// The per-frame curves of `seq` of every method that has them (each method's typical values
// are its own settings').
std::vector<MethodCurves> MethodCurvesOf(const std::vector<PoseInput>& inputs,
                                         const std::string& seq) {
  std::vector<MethodCurves> methods;
  for (size_t m = 0; m < inputs.size(); ++m) {
    for (const json& s : inputs[m].doc["sequences"]) {
      if (s["name"] != seq || !s["csv_files"].contains("frames")) continue;
      const json& limits = inputs[m].doc["settings"]["smoothness"];
      methods.push_back({inputs[m].name, MethodColor(m), MethodDashed(m),
                         limits.value("accel_limit_mps2", 1.0),
                         limits.value("jerk_limit_mps3", 1.0),
                         ReadSequenceCurves(inputs[m].csv.at(s["csv_files"]["frames"]))});
    }
  }
  return methods;
}

// The trajectory top view: the ground truth of `g` and every method's aligned estimate.
Figure TrajectoryFigure(const std::string& seq, const std::string& sid, const SequenceCurves& g,
                        const std::vector<MethodCurves>& methods) {
  const auto [ax, ay] = TopViewAxes(g.gt[0], g.gt[1], g.gt[2]);
  Figure fig;
  fig.id = "trajectory_" + sid;
  Plot& p = fig.plot;
  p.title = "Trajectory, sequence " + seq + " (top view)";
  p.x_label = std::string(kAxisNames[ax]) + " (m)";
  p.y_label = std::string(kAxisNames[ay]) + " (m)";
  p.height = 560;
  p.equal_aspect = true;
  auto add_path = [&](const std::string& label, const std::string& color,
                      const std::vector<double>& x, const std::vector<double>& y, double width) {
    Series s;
    s.label = label;
    s.color = color;
    s.x = x;
    s.y = y;
    s.width = width;
    p.series.push_back(s);
    // Start and end of the path.
    size_t first = 0, last = x.size();
    while (first < x.size() && !(std::isfinite(x[first]) && std::isfinite(y[first]))) ++first;
    while (last > first && !(std::isfinite(x[last - 1]) && std::isfinite(y[last - 1]))) --last;
    if (first < last) {
      if (color == kGroundTruthColor) p.points.push_back({x[first], y[first], "start", color});
      p.points.push_back(
          {x[last - 1], y[last - 1], color == kGroundTruthColor ? "end" : "", color, true});
    }
  };
  add_path("ground truth", kGroundTruthColor, g.gt[ax], g.gt[ay], 2.0);
  for (const MethodCurves& m : methods) {
    add_path(m.method + " (aligned)", m.color, m.curves.pred[ax], m.curves.pred[ay], 1.5);
    p.series.back().dashed = m.dashed;
  }
  fig.caption =
      "Ground truth and each estimate after its alignment (as for the APE), seen "
      "from above; the dot is the start, squares are the ends.";
  return fig;
}

// Speed and yaw rate over time, the whole sequence and a zoom on its middle.
void AddCurveFigures(const std::string& seq, const std::string& sid, const SequenceCurves& g,
                     const std::vector<MethodCurves>& methods, double zoom_s,
                     std::vector<Figure>* figures) {
  const double t0 = g.time_s.empty() ? 0.0 : g.time_s.front();
  auto shifted = [t0](std::vector<double> t) {
    for (double& v : t) v -= t0;
    return t;
  };
  struct Curve {
    const char* key;
    const char* title;
    const char* unit;
    std::vector<double> SequenceCurves::*gt;
    std::vector<double> SequenceCurves::*pred;
  };
  const Curve curves[] = {
      {"speed", "Speed", "m/s", &SequenceCurves::speed_gt, &SequenceCurves::speed_pred},
      {"yaw_rate", "Yaw rate", "deg/s", &SequenceCurves::yaw_rate_gt,
       &SequenceCurves::yaw_rate_pred}};
  for (const Curve& c : curves) {
    for (bool zoom : {false, true}) {
      Figure fig;
      fig.id = std::string(c.key) + (zoom ? "_zoom_" : "_") + sid;
      Plot& p = fig.plot;
      const std::pair<size_t, size_t> all = {0, g.time_s.size()};
      const std::pair<size_t, size_t> window = zoom ? CentredWindow(g.time_s, zoom_s) : all;
      if (zoom && window == all) continue;             // the sequence is no longer than the zoom
      if (window.second < window.first + 2) continue;  // fewer than two samples to draw
      bool any = AnyFinite(Slice(g.*(c.gt), window));
      for (const MethodCurves& m : methods) any = any || AnyFinite(m.curves.*(c.pred));
      if (!any) continue;  // no smoothness curves (too few pairs, or stamps paired twice)
      const std::vector<double> t = shifted(g.time_s);
      const double lo = t[window.first];
      const double hi = t[window.second - 1];
      if (!(hi > lo)) continue;
      p.title =
          std::string(c.title) + ", sequence " + seq +
          (zoom ? " (zoom on " + FormatNumber(lo, 4) + "-" + FormatNumber(hi, 4) + " s)" : "");
      p.x_label = "time (s)";
      p.y_label = std::string(c.title) + " (" + c.unit + ")";
      p.height = 300;
      if (zoom) p.x_range = std::make_pair(lo, hi);
      Series gs;
      gs.label = "ground truth";
      gs.x = Slice(t, window);
      gs.y = Slice(g.*(c.gt), window);
      gs.width = 2.0;
      p.series.push_back(gs);
      for (const MethodCurves& m : methods) {
        // The method's own pairs, cut to the window's time span.
        const std::vector<double> mt = shifted(m.curves.time_s);
        Series s;
        s.label = m.method;
        s.color = m.color;
        s.dashed = m.dashed;
        for (size_t k = 0; k < mt.size(); ++k) {
          if (zoom && (mt[k] < lo || mt[k] > hi)) continue;
          s.x.push_back(mt[k]);
          s.y.push_back((m.curves.*(c.pred))[k]);
        }
        p.series.push_back(std::move(s));
      }
      fig.caption = zoom ? std::string(c.title) +
                               " over a window in the middle of the sequence: frame-to-frame "
                               "jumps (the saw-tooth of snippet-wise estimates) show here."
                         : std::string(c.title) +
                               " of the ground truth and of each estimate "
                               "(scaled as for the APE).";
      figures->push_back(std::move(fig));
    }
  }
}

// KITTI t_rel / r_rel against segment length and speed, pooled per method.
void AddKittiBinnedFigures(const std::vector<PoseInput>& inputs, std::vector<Figure>* figures) {
  struct Binned {
    const char* id;
    const char* title;
    const char* bins;
    const char* key;
    const char* x_label;
    const char* value;
    const char* y_label;
  };
  const Binned binned[] = {
      {"t_rel_length", "Translation error against segment length", "by_length", "length_m",
       "segment length (m)", "t_rel_pct", "t_rel (%)"},
      {"r_rel_length", "Rotation error against segment length", "by_length", "length_m",
       "segment length (m)", "r_rel_deg_per_100m", "r_rel (deg/100 m)"},
      {"t_rel_speed", "Translation error against speed", "by_speed", "speed_kmh", "speed (km/h)",
       "t_rel_pct", "t_rel (%)"},
      {"r_rel_speed", "Rotation error against speed", "by_speed", "speed_kmh", "speed (km/h)",
       "r_rel_deg_per_100m", "r_rel (deg/100 m)"}};
  // Which sequences each method's pooled figures cover; named in the legend when they differ.
  std::vector<std::string> pooled_over(inputs.size());
  for (size_t m = 0; m < inputs.size(); ++m) {
    for (const json& s : inputs[m].doc["sequences"]) {
      if (!s.contains("kitti")) continue;
      pooled_over[m] += (pooled_over[m].empty() ? "" : ", ") + s["name"].get<std::string>();
    }
  }
  bool same_sequences = true;
  for (size_t m = 1; m < inputs.size(); ++m) {
    same_sequences = same_sequences && pooled_over[m] == pooled_over[0];
  }
  for (const Binned& b : binned) {
    Figure fig;
    fig.id = b.id;
    Plot& p = fig.plot;
    p.title = std::string(b.title) + " (KITTI devkit)";
    p.x_label = b.x_label;
    p.y_label = b.y_label;
    p.height = 300;
    p.width = 440;
    p.y_from_zero = true;
    for (size_t m = 0; m < inputs.size(); ++m) {
      const json& pooled = inputs[m].doc["pooled"];
      if (!pooled.contains("kitti")) continue;
      Series s;
      s.label = inputs[m].name + (same_sequences ? "" : " (" + pooled_over[m] + ")");
      s.color = MethodColor(m);
      s.dashed = MethodDashed(m);
      s.style = SeriesStyle::kLineMarkers;
      for (const json& bin : pooled["kitti"][b.bins]) {
        if (bin["segments"].get<size_t>() < 3 || bin[b.value].is_null()) continue;
        s.x.push_back(bin[b.key].get<double>());
        s.y.push_back(bin[b.value].get<double>());
      }
      if (!s.x.empty()) p.series.push_back(std::move(s));
    }
    if (p.series.empty()) continue;
    p.note = "sequences pooled; bins of 3 or more segments (as the devkit)";
    fig.caption = std::string(b.title) + ", the devkit's segments of all sequences pooled.";
    figures->push_back(std::move(fig));
  }
}

// The snippet ATE per sequence, as box plots; none without snippet CSVs.
std::optional<Figure> SnippetAteFigure(const std::vector<PoseInput>& inputs,
                                       const std::vector<std::string>& sequences) {
  Figure fig;
  fig.id = "snippet_ate";
  Plot& p = fig.plot;
  p.title = "Snippet ATE per sequence";
  p.x_label = "sequence";
  p.y_label = "ATE (m)";
  p.height = 320;
  p.y_from_zero = true;
  p.categories = sequences;
  for (size_t m = 0; m < inputs.size(); ++m) {
    for (const json& s : inputs[m].doc["sequences"]) {
      if (!s["csv_files"].contains("snippets")) continue;
      const Quantiles q =
          ComputeQuantiles(inputs[m].csv.at(s["csv_files"]["snippets"]).Numbers("ate"));
      if (q.count == 0) continue;
      const size_t category = static_cast<size_t>(
          std::find(sequences.begin(), sequences.end(), s["name"].get<std::string>()) -
          sequences.begin());
      p.boxes.push_back({category, inputs[m].name, MethodColor(m), q.p05, q.q1, q.median, q.q3,
                         q.p95, q.mean, q.count});
    }
  }
  if (!p.boxes.empty()) {
    const json& first = inputs[0].doc["settings"];
    p.note = "boxes: 25th-75th percentile and median; whiskers: 5th-95th; dot: mean; " +
             std::to_string(first.value("window", 5)) + "-frame windows";
    fig.caption =
        "Distribution of the snippet ATE (SfMLearner's scale-aligned windows) per "
        "sequence and method.";
    return fig;
  }
  return std::nullopt;
}

}  // namespace

std::vector<Figure> PoseFigures(const std::vector<PoseInput>& inputs, double zoom_s) {
  std::vector<Figure> figures;
  const std::vector<std::string> sequences = SequencesOf(inputs);
  for (const std::string& seq : sequences) {
    const std::vector<MethodCurves> methods = MethodCurvesOf(inputs, seq);
    if (methods.empty()) continue;
    // The ground truth from the method with the most pairs.
    size_t ref = 0;
    for (size_t m = 1; m < methods.size(); ++m) {
      if (methods[m].curves.time_s.size() > methods[ref].curves.time_s.size()) ref = m;
    }
    const SequenceCurves& g = methods[ref].curves;
    const std::string sid = IdPart(seq);
    figures.push_back(TrajectoryFigure(seq, sid, g, methods));
    AddCurveFigures(seq, sid, g, methods, zoom_s, &figures);
    if (auto f = HistogramFigure("acceleration_" + sid, "Acceleration, sequence " + seq,
                                 "acceleration", "m/s²", g.accel_gt, methods,
                                 &SequenceCurves::accel_pred, &MethodCurves::a_typ, ref, "a_typ")) {
      figures.push_back(std::move(*f));
    }
    if (auto f = HistogramFigure("jerk_" + sid, "Jerk, sequence " + seq, "jerk", "m/s³", g.jerk_gt,
                                 methods, &SequenceCurves::jerk_pred, &MethodCurves::j_typ, ref,
                                 "j_typ")) {
      figures.push_back(std::move(*f));
    }
  }

  AddKittiBinnedFigures(inputs, &figures);
  if (auto f = SnippetAteFigure(inputs, sequences)) figures.push_back(std::move(*f));
  return figures;
}

std::vector<Figure> RunFigures(const std::vector<RunInput>& runs) {
  std::vector<Figure> figures;
  // Loss columns: everything after elapsed_s except the speed.
  std::vector<std::string> terms;
  for (const RunInput& r : runs) {
    for (const std::string& c : r.log.columns()) {
      if (c == "iteration" || c == "elapsed_s" || c == "iterations_per_s") continue;
      if (std::find(terms.begin(), terms.end(), c) == terms.end()) terms.push_back(c);
    }
  }
  for (const std::string& term : terms) {
    Figure fig;
    fig.id = "loss_" + IdPart(term);
    Plot& p = fig.plot;
    p.title = term == "total" ? "Total loss" : "Loss term: " + term;
    p.x_label = "iteration";
    p.y_label = term == "total" ? "loss" : term;
    p.width = 440;
    p.height = 280;
    for (size_t r = 0; r < runs.size(); ++r) {
      if (!runs[r].log.Has(term)) continue;
      Series s;
      s.label = runs[r].name;
      s.color = MethodColor(r);
      s.dashed = MethodDashed(r);
      s.x = runs[r].log.Numbers("iteration");
      s.y = runs[r].log.Numbers(term);
      p.series.push_back(std::move(s));
    }
    fig.caption = "Training loss (" + term + ") per iteration, as logged in log.csv.";
    figures.push_back(std::move(fig));
  }
  Figure val;
  val.id = "validation_snippet_ate";
  Plot& p = val.plot;
  p.title = "Validation snippet ATE";
  p.x_label = "iteration";
  p.y_label = "snippet ATE (m)";
  p.height = 300;
  p.y_from_zero = true;
  for (size_t r = 0; r < runs.size(); ++r) {
    if (!runs[r].validation || runs[r].validation->rows() == 0) continue;
    const CsvTable& v = *runs[r].validation;
    Series s;
    s.label = runs[r].name;
    s.color = MethodColor(r);
    s.style = SeriesStyle::kLineMarkers;
    s.x = v.Numbers("iteration");
    s.y = v.Numbers("snippet_ate");
    p.series.push_back(s);
    if (v.Has("mean_odometry_ate")) {
      Series baseline;
      baseline.label = runs[r].name + ": mean-odometry baseline";
      baseline.color = MethodColor(r);
      baseline.dashed = true;
      baseline.x = s.x;
      baseline.y = v.Numbers("mean_odometry_ate");
      p.series.push_back(std::move(baseline));
    }
  }
  if (!p.series.empty()) {
    val.caption =
        "Snippet ATE on the validation windows during training; dashed: the mean "
        "training motion repeated (a model must beat it to have learned anything).";
    figures.push_back(std::move(val));
  }
  return figures;
}

std::vector<Figure> DepthFigures(const std::vector<DepthInput>& inputs) {
  std::vector<Figure> figures;
  std::vector<double> all;
  for (const DepthInput& d : inputs) {
    if (!d.images) continue;
    for (double v : d.images->Numbers("abs_rel")) all.push_back(v);
  }
  if (all.empty()) return figures;
  const double hi = std::max(1e-3, Percentile(all, 99.0) * 1.1);
  Figure fig;
  fig.id = "depth_abs_rel";
  Plot& p = fig.plot;
  p.title = "Per-image abs_rel";
  p.x_label = "abs_rel (|d - d*| / d*)";
  p.y_label = "share of images (%)";
  p.height = 300;
  p.y_from_zero = true;
  for (size_t m = 0; m < inputs.size(); ++m) {
    if (!inputs[m].images) continue;
    const Histogram h = MakeHistogram(inputs[m].images->Numbers("abs_rel"), 0.0, hi, 30);
    Series s;
    s.label = inputs[m].name;
    s.color = MethodColor(m);
    s.dashed = MethodDashed(m);
    s.style = SeriesStyle::kStep;
    s.x = h.edges;
    s.y = h.percent;
    p.series.push_back(std::move(s));
  }
  p.note = "values above " + FormatNumber(hi, 3) + " are counted in the last bin";
  fig.caption = "Distribution of the per-image abs_rel over the scored test images.";
  figures.push_back(std::move(fig));
  return figures;
}

}  // namespace idvo::report
