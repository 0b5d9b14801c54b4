#pragma once

#include "common/enum_names.h"
#include "common/fields.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::evaluate {

IDVO_ENUM(DepthCrop, (kGarg, "garg"),  // rows [0.40810811 H, 0.99189189 H), cols [0.03594771 W,
                                       // 0.96405229 W) (protocols §3)
          (kEigen, "eigen"),  // rows [0.3324324 H, 0.91351351 H), cols [0.0359477 W, 0.96405229 W)
          (kNone, "none"));

DepthCrop ParseDepthCropName(const std::string& name);
// The pixels a crop keeps in an image of `size` (the protocol's int() truncation).
cv::Rect CropRect(DepthCrop crop, cv::Size size);

IDVO_ENUM(DepthScaling, (kMedian, "median"),  // per image: median(gt[mask]) / median(pred[mask])
          (kFixed, "fixed"),                  // one given factor for every image
          (kNone, "none"));

struct DepthMetricOptions {
  DepthCrop crop = DepthCrop::kGarg;
  DepthScaling scaling = DepthScaling::kMedian;
  double fixed_scale = 1.0;  // with kFixed
  double min_depth_m = 1e-3;
  double max_depth_m = 80.0;

  // The scaling and its factor are one flag, --scaling median|none|fixed:S (cli/).
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = DepthMetricOptions;
    v(IDVO_FIELD(S, crop).Help("garg, eigen or none"));
    v(IDVO_FIELD(S, scaling).NoFlag());
    v(IDVO_FIELD(S, fixed_scale).NoFlag());
    v(IDVO_FIELD(S, min_depth_m).Flag("--min-depth").Above(0.0).Unit("m").Help("Lower depth cap"));
    v(IDVO_FIELD(S, max_depth_m).Flag("--max-depth").Unit("m").Help("Upper depth cap"));
  }
};

// A sparse depth map (the ground truth is ~5 % of the pixels): pixel indices row * width +
// col, increasing, with their values (metres).
struct SparseDepth {
  int width = 0;
  int height = 0;
  std::vector<int32_t> pixels;
  std::vector<float> values;

  static SparseDepth FromDense(const cv::Mat& dense);  // CV_32F, 0 = none
  cv::Mat ToDense() const;
  size_t size() const { return pixels.size(); }
};

// The seven metrics of one image (or their means over images).
struct DepthErrors {
  double abs_rel = 0, sq_rel = 0, rmse = 0, rmse_log = 0, a1 = 0, a2 = 0, a3 = 0;
  size_t pixels = 0;   // ground-truth pixels used
  double scale = 1.0;  // the factor the prediction was scaled by
};

// Scores one prediction (depth in metres, CV_32F, already at the ground truth's size) against
// a sparse ground truth (CV_32F, 0 = none), exactly as SfMLearner's eval_depth.py: mask =
// min < gt < max inside the crop; prediction scaled (in float32, as NumPy does), clamped to
// [min, max]; abs_rel = mean(|gt-p|/gt), sq_rel = mean((gt-p)^2/gt), rmse, rmse_log,
// a_k = mean(max(gt/p, p/gt) < 1.25^k). Returns pixels = 0 when the mask is empty.
DepthErrors ScoreDepth(const cv::Mat& prediction, const SparseDepth& ground_truth,
                       const DepthMetricOptions& options);
DepthErrors ScoreDepth(const cv::Mat& prediction, const cv::Mat& ground_truth,
                       const DepthMetricOptions& options);

// NumPy's median (mean of the two middle values for an even count); float input keeps the
// float32 arithmetic NumPy uses for float32 arrays.
double MedianOf(std::vector<double> values);
float MedianOf(std::vector<float> values);

}  // namespace idvo::evaluate
