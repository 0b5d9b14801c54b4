#pragma once

#include <cstddef>
#include <vector>

namespace idvo::evaluate {

// Summary of a set of errors, as evo reports them (std with ddof 0).
struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;  // population standard deviation
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;  // sum of squares
};

// NaN-free input expected; an empty input gives count 0 and NaN statistics.
ErrorStats ComputeErrorStats(const std::vector<double>& values);

// Mean and population standard deviation (ddof 0) in one pass-pair; NaN when empty.
void MeanAndStd(const std::vector<double>& values, double* mean, double* std);

}  // namespace idvo::evaluate
