#include "evaluate/error_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idvo::evaluate {

void MeanAndStd(const std::vector<double>& values, double* mean, double* std) {
  if (values.empty()) {
    *mean = *std = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double sum = 0.0;
  for (double v : values) sum += v;
  const double m = sum / static_cast<double>(values.size());
  double var = 0.0;
  for (double v : values) var += (v - m) * (v - m);
  *mean = m;
  *std = std::sqrt(var / static_cast<double>(values.size()));
}

ErrorStats ComputeErrorStats(const std::vector<double>& values) {
  ErrorStats stats;
  stats.count = values.size();
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    stats.rmse = stats.mean = stats.median = stats.std = stats.min = stats.max = nan;
    return stats;
  }
  MeanAndStd(values, &stats.mean, &stats.std);
  double sse = 0.0;
  for (double v : values) sse += v * v;
  stats.sse = sse;
  stats.rmse = std::sqrt(sse / static_cast<double>(values.size()));
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  stats.min = *lo;
  stats.max = *hi;
  // numpy.median: the mean of the two middle values for even counts.
  std::vector<double> sorted(values);
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid), sorted.end());
  double median = sorted[mid];
  if (sorted.size() % 2 == 0) {
    const double lower =
        *std::max_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid));
    median = 0.5 * (lower + median);
  }
  stats.median = median;
  return stats;
}

}  // namespace idvo::evaluate
