#pragma once

// The data behind the report's plots, computed from the inputs (kept apart from the drawing
// so that it can be tested number by number).

#include "report/inputs.h"
#include "report/plot.h"

#include <string>
#include <utility>
#include <vector>

namespace idvo::report {

// Percentiles with linear interpolation between order statistics (NumPy's default), over
// the finite values; count 0 when there is none.
struct Quantiles {
  double p05 = 0, q1 = 0, median = 0, q3 = 0, p95 = 0, mean = 0;
  size_t count = 0;
};
Quantiles ComputeQuantiles(std::vector<double> values);
double Percentile(std::vector<double> values, double percent);  // NaN when none is finite

// A histogram of the finite values in [lo, hi] with `bins` equal bins; values above hi are
// counted in the last bin (reported in `above`), values below lo in the first. Heights are
// percentages of the finite values.
struct Histogram {
  std::vector<double> edges;    // bins + 1
  std::vector<double> percent;  // bins
  size_t above = 0, below = 0, count = 0;
};
Histogram MakeHistogram(const std::vector<double>& values, double lo, double hi, int bins);

// The two axes of the ground truth with the largest extent, in axis order (KITTI: x and z):
// the plane of the trajectory's top view.
std::pair<int, int> TopViewAxes(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& z);

// [start, end) of the window of `seconds` centred in the time series (the whole series when
// shorter); times increasing.
std::pair<size_t, size_t> CentredWindow(const std::vector<double>& times_s, double seconds);

// The motion curves of one sequence of one method (frames CSV).
struct SequenceCurves {
  std::vector<double> time_s;  // from the first pair
  std::vector<double> speed_gt, speed_pred, yaw_rate_gt, yaw_rate_pred;
  std::vector<double> accel_gt, accel_pred, jerk_gt, jerk_pred;
  std::vector<double> gt[3], pred[3];  // positions, m (prediction aligned)
};
SequenceCurves ReadSequenceCurves(const CsvTable& frames);

// One figure of the page: the plot (or an image), its file name for --png-dir and a caption.
struct Figure {
  std::string id;  // unique on the page; also the PNG's file stem
  Plot plot;
  std::string caption;
  std::string svg;  // RenderSvg(plot), rendered once by the report for the page and the PNG
};

// The figures of the pose section: per sequence (shared by the methods that evaluated it),
// then across sequences.
std::vector<Figure> PoseFigures(const std::vector<PoseInput>& inputs, double zoom_s);

// Loss curves (one plot per loss term, runs overlaid) and validation curves of training runs.
std::vector<Figure> RunFigures(const std::vector<RunInput>& runs);

// The per-image abs_rel distribution of depth evaluations that wrote their CSV.
std::vector<Figure> DepthFigures(const std::vector<DepthInput>& inputs);

}  // namespace idvo::report
