#include "evaluate/smoothness.h"

#include "common/error.h"

#include <cassert>
#include <cmath>
#include <limits>

namespace idvo::evaluate {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double RmsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) continue;
    sum += (a[i] - b[i]) * (a[i] - b[i]);
    ++n;
  }
  return n == 0 ? kNaN : std::sqrt(sum / static_cast<double>(n));
}
}  // namespace

MotionCurves ComputeMotionCurves(const std::vector<Pose>& poses, const std::vector<double>& times_s,
                                 double position_scale, Axis yaw_axis) {
  assert(poses.size() == times_s.size());
  const size_t n = poses.size();
  MotionCurves curves;
  curves.speed_mps.assign(n, kNaN);
  curves.yaw_rate_dps.assign(n, kNaN);
  curves.accel_mps2.assign(n, kNaN);
  curves.jerk_mps3.assign(n, kNaN);
  for (size_t k = 1; k < n; ++k) {
    const double dt = times_s[k] - times_s[k - 1];
    const Eigen::Vector3d step =
        poses[k].topRightCorner<3, 1>() - poses[k - 1].topRightCorner<3, 1>();
    curves.speed_mps[k] = position_scale * step.norm() / dt;
    const Eigen::Matrix3d relative =
        poses[k - 1].topLeftCorner<3, 3>().transpose() * poses[k].topLeftCorner<3, 3>();
    curves.yaw_rate_dps[k] = RotationLog(relative)[static_cast<int>(yaw_axis)] * kRadToDeg / dt;
  }
  for (size_t k = 1; k + 1 < n; ++k) {
    const double span = 0.5 * (times_s[k + 1] - times_s[k - 1]);
    curves.accel_mps2[k] = (curves.speed_mps[k + 1] - curves.speed_mps[k]) / span;
  }
  for (size_t k = 2; k + 1 < n; ++k) {
    curves.jerk_mps3[k] =
        (curves.accel_mps2[k] - curves.accel_mps2[k - 1]) / (times_s[k] - times_s[k - 1]);
  }
  return curves;
}

double SpeedRoughness(const std::vector<double>& speed_mps) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t k = 1; k + 1 < speed_mps.size(); ++k) {
    const double d2 = speed_mps[k + 1] - 2.0 * speed_mps[k] + speed_mps[k - 1];
    if (std::isnan(d2)) continue;
    sum += d2 * d2;
    ++n;
  }
  return n == 0 ? kNaN : std::sqrt(sum / static_cast<double>(n));
}

double ShareAbove(const std::vector<double>& values, double limit) {
  size_t defined = 0;
  size_t above = 0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    ++defined;
    if (std::abs(v) > limit) ++above;
  }
  return defined == 0 ? kNaN : static_cast<double>(above) / static_cast<double>(defined);
}

SmoothnessResult ComputeSmoothness(const std::vector<Pose>& gt, const std::vector<Pose>& pred,
                                   const std::vector<double>& times_s, double position_scale,
                                   const SmoothnessOptions& options) {
  assert(gt.size() == pred.size() && gt.size() == times_s.size());
  if (gt.size() < 4) {
    throw InputError("smoothness needs at least 4 paired poses, found " +
                     std::to_string(gt.size()));
  }
  SmoothnessResult result;
  result.options = options;
  result.position_scale = position_scale;
  result.gt = ComputeMotionCurves(gt, times_s, 1.0, options.yaw_axis);
  result.pred = ComputeMotionCurves(pred, times_s, position_scale, options.yaw_axis);
  result.speed_rmse_mps = RmsDifference(result.pred.speed_mps, result.gt.speed_mps);
  result.yaw_rate_rmse_dps = RmsDifference(result.pred.yaw_rate_dps, result.gt.yaw_rate_dps);
  result.roughness_gt_mps = SpeedRoughness(result.gt.speed_mps);
  result.roughness_pred_mps = SpeedRoughness(result.pred.speed_mps);
  // A ground truth without measurable roughness (below 1 nm/s, rounding) gives no ratio.
  result.roughness_ratio =
      result.roughness_gt_mps > 1e-9 ? result.roughness_pred_mps / result.roughness_gt_mps : kNaN;
  result.accel_share_gt = ShareAbove(result.gt.accel_mps2, options.accel_limit_mps2);
  result.accel_share_pred = ShareAbove(result.pred.accel_mps2, options.accel_limit_mps2);
  result.jerk_share_gt = ShareAbove(result.gt.jerk_mps3, options.jerk_limit_mps3);
  result.jerk_share_pred = ShareAbove(result.pred.jerk_mps3, options.jerk_limit_mps3);
  return result;
}

}  // namespace idvo::evaluate
