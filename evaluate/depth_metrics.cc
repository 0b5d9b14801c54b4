#include "evaluate/depth_metrics.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>

namespace idvo::evaluate {

DepthCrop ParseDepthCropName(const std::string& name) {
  return ParseEnumName<DepthCrop>(name, "crop");
}

// np.median: the middle value, or the mean of the two middle values; reorders `values`.
template <typename T>
static T MedianInPlace(std::vector<T>* values_pointer) {
  std::vector<T>& values = *values_pointer;
  if (values.empty()) return std::nan("");
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const T upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const T lower =
      *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return (lower + upper) / T(2);
}

double MedianOf(std::vector<double> values) { return MedianInPlace(&values); }
float MedianOf(std::vector<float> values) { return MedianInPlace(&values); }

SparseDepth SparseDepth::FromDense(const cv::Mat& dense) {
  CV_Assert(dense.type() == CV_32F);
  SparseDepth sparse;
  sparse.width = dense.cols;
  sparse.height = dense.rows;
  for (int r = 0; r < dense.rows; ++r) {
    const float* row = dense.ptr<float>(r);
    for (int c = 0; c < dense.cols; ++c) {
      if (row[c] != 0.0f) {
        sparse.pixels.push_back(r * dense.cols + c);
        sparse.values.push_back(row[c]);
      }
    }
  }
  return sparse;
}

cv::Mat SparseDepth::ToDense() const {
  cv::Mat dense(height, width, CV_32F, cv::Scalar(0));
  float* data = dense.ptr<float>(0);
  for (size_t i = 0; i < pixels.size(); ++i) data[pixels[i]] = values[i];
  return dense;
}

DepthErrors ScoreDepth(const cv::Mat& prediction, const cv::Mat& ground_truth,
                       const DepthMetricOptions& options) {
  return ScoreDepth(prediction, SparseDepth::FromDense(ground_truth), options);
}

cv::Rect CropRect(DepthCrop crop, cv::Size size) {
  const int h = size.height, w = size.width;
  int r0 = 0, r1 = h, c0 = 0, c1 = w;
  if (crop == DepthCrop::kGarg) {
    r0 = static_cast<int>(0.40810811 * h);
    r1 = static_cast<int>(0.99189189 * h);
    c0 = static_cast<int>(0.03594771 * w);
    c1 = static_cast<int>(0.96405229 * w);
  } else if (crop == DepthCrop::kEigen) {
    r0 = static_cast<int>(0.3324324 * h);
    r1 = static_cast<int>(0.91351351 * h);
    c0 = static_cast<int>(0.0359477 * w);
    c1 = static_cast<int>(0.96405229 * w);
  }
  return cv::Rect(c0, r0, c1 - c0, r1 - r0);
}

DepthErrors ScoreDepth(const cv::Mat& prediction, const SparseDepth& ground_truth,
                       const DepthMetricOptions& options) {
  CV_Assert(prediction.type() == CV_32F && prediction.rows == ground_truth.height &&
            prediction.cols == ground_truth.width && prediction.isContinuous());
  const int w = ground_truth.width;
  const cv::Rect crop = CropRect(options.crop, cv::Size(w, ground_truth.height));
  const int r0 = crop.y, r1 = crop.y + crop.height, c0 = crop.x, c1 = crop.x + crop.width;
  // The ground truth of the published code is float64 (np.zeros); predictions are float32.
  // Per-thread buffers, reused from image to image: a fresh block per image is a fresh mapping
  // for glibc (above its mmap threshold), faulted in anew each time.
  thread_local std::vector<double> gt, gt_scratch;
  thread_local std::vector<float> pred, pred_scratch;
  gt.clear();
  pred.clear();
  gt.reserve(ground_truth.size());
  pred.reserve(ground_truth.size());
  const float* p = prediction.ptr<float>(0);
  for (size_t i = 0; i < ground_truth.pixels.size(); ++i) {
    const int index = ground_truth.pixels[i];
    const int r = index / w, c = index % w;
    if (r < r0 || r >= r1 || c < c0 || c >= c1) continue;
    const double d = ground_truth.values[i];
    if (d > options.min_depth_m && d < options.max_depth_m) {
      gt.push_back(d);
      pred.push_back(p[index]);
    }
  }
  DepthErrors e;
  e.pixels = gt.size();
  if (gt.empty()) return e;
  if (options.scaling == DepthScaling::kMedian) {
    gt_scratch.assign(gt.begin(), gt.end());
    pred_scratch.assign(pred.begin(), pred.end());
    e.scale = MedianInPlace(&gt_scratch) / static_cast<double>(MedianInPlace(&pred_scratch));
  } else if (options.scaling == DepthScaling::kFixed) {
    e.scale = options.fixed_scale;
  }
  const float lo = static_cast<float>(options.min_depth_m),
              hi = static_cast<float>(options.max_depth_m);
  double abs_rel = 0, sq_rel = 0, sq = 0, sq_log = 0;
  size_t a1 = 0, a2 = 0, a3 = 0;
  // `pred[mask] *= scale` of the published code: a float32 array times a NumPy float64 scalar
  // runs NumPy 1.x's float32 loop (value-based casting: the scale is rounded to float32 first),
  // the NumPy of every published table and of Debian 12. NumPy 2 (NEP 50) would multiply in
  // float64 and round; the two differ in the last bit for ~2 % of the pixels.
  const float scale = static_cast<float>(e.scale);
  for (size_t i = 0; i < gt.size(); ++i) {
    float p = pred[i] * scale;
    p = std::min(std::max(p, lo), hi);
    const double g = gt[i], q = p;
    const double diff = g - q;
    abs_rel += std::abs(diff) / g;
    sq_rel += diff * diff / g;
    sq += diff * diff;
    // np.log of the float32 prediction is computed in float32.
    const double log_diff = std::log(g) - static_cast<double>(std::log(p));
    sq_log += log_diff * log_diff;
    const double thresh = std::max(g / q, q / g);
    a1 += thresh < 1.25;
    a2 += thresh < 1.25 * 1.25;
    a3 += thresh < 1.25 * 1.25 * 1.25;
  }
  const double n = static_cast<double>(gt.size());
  e.abs_rel = abs_rel / n;
  e.sq_rel = sq_rel / n;
  e.rmse = std::sqrt(sq / n);
  e.rmse_log = std::sqrt(sq_log / n);
  e.a1 = static_cast<double>(a1) / n;
  e.a2 = static_cast<double>(a2) / n;
  e.a3 = static_cast<double>(a3) / n;
  return e;
}

}  // namespace idvo::evaluate
