#pragma once

#include "common/fields.h"
#include "common/geometry.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// Velocity-curve smoothness: the saw-tooth in the speed curves of deep VO that iDVO's
// inertia loss removes (paper §1, §3.3). No common tool measures it; the definitions are
// idvo's own ("idvo-smoothness-1"):
//
// * speed at frame k (k >= 1): |p_k - p_{k-1}| / (t_k - t_{k-1}), in m/s, from positions
//   times `position_scale` (the scale the APE alignment found; 1 for ground truth);
// * yaw rate at frame k (k >= 1): the `yaw_axis` component of the rotation vector of
//   R_{k-1}^T R_k, divided by the time step, in deg/s (KITTI cameras: axis y, which points
//   down, so positive is a turn to the right);
// * acceleration at frame k (1 <= k <= n-2): (v_{k+1} - v_k) / ((t_{k+1} - t_{k-1}) / 2),
//   the difference of two speeds over the distance between their interval midpoints;
// * jerk at frame k (2 <= k <= n-2): (a_k - a_{k-1}) / (t_k - t_{k-1});
// * roughness: the RMS of the second difference of speed, v_{k+1} - 2 v_k + v_{k-1}, in m/s
//   (no division by time: it measures the saw-tooth's amplitude).
// Undefined entries (the first frames) are NaN.
struct MotionCurves {
  std::vector<double> speed_mps;
  std::vector<double> yaw_rate_dps;
  std::vector<double> accel_mps2;
  std::vector<double> jerk_mps3;
};

// Preconditions: poses.size() == times_s.size(), times strictly increasing.
MotionCurves ComputeMotionCurves(const std::vector<Pose>& poses, const std::vector<double>& times_s,
                                 double position_scale, Axis yaw_axis);

// RMS of the second difference of the defined speeds (NaN with fewer than 3).
double SpeedRoughness(const std::vector<double>& speed_mps);

// Share (0..1) of defined entries whose magnitude exceeds `limit` (NaN when none defined).
double ShareAbove(const std::vector<double>& values, double limit);

struct SmoothnessOptions {
  double accel_limit_mps2 = 2.0;  // the paper's a_typ
  double jerk_limit_mps3 = 0.5;   // the paper's j_typ
  Axis yaw_axis = Axis::kY;       // camera axis of the yaw; KITTI: y

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = SmoothnessOptions;
    v(IDVO_FIELD(S, accel_limit_mps2)
          .Flag("--a-typ")
          .Above(0.0)
          .Unit("m/s^2")
          .Help("Acceleration limit for the smoothness share"));
    v(IDVO_FIELD(S, jerk_limit_mps3)
          .Flag("--j-typ")
          .Above(0.0)
          .Unit("m/s^3")
          .Help("Jerk limit for the smoothness share"));
    v(IDVO_FIELD(S, yaw_axis).Help("Camera axis of the yaw rate (KITTI: y)"));
  }
};

struct SmoothnessResult {
  SmoothnessOptions options;
  double position_scale = 1.0;  // applied to the prediction's positions
  MotionCurves gt;
  MotionCurves pred;
  double speed_rmse_mps = 0.0;  // RMSE of predicted against ground-truth speed
  double yaw_rate_rmse_dps = 0.0;
  double roughness_gt_mps = 0.0;
  double roughness_pred_mps = 0.0;
  double roughness_ratio = 0.0;  // pred / gt; NaN when the ground truth has none (< 1e-9)
  double accel_share_gt = 0.0;   // share of frames with |a| > accel_limit
  double accel_share_pred = 0.0;
  double jerk_share_gt = 0.0;  // share of frames with |j| > jerk_limit
  double jerk_share_pred = 0.0;
};

// `gt` and `pred` are paired poses with the pairs' times. Throws InputError with fewer
// than 4 pairs (no jerk could be defined).
SmoothnessResult ComputeSmoothness(const std::vector<Pose>& gt, const std::vector<Pose>& pred,
                                   const std::vector<double>& times_s, double position_scale,
                                   const SmoothnessOptions& options);

}  // namespace idvo::evaluate
