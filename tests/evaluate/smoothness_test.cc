#include "evaluate/smoothness.h"

#include "common/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo::evaluate {
namespace {

// Poses along +z whose i-th step is steps[i-1] metres, with yaw rate `yaw_rate` (rad/frame).
std::vector<Pose> FromSteps(const std::vector<double>& steps, double yaw_per_frame = 0.0) {
  std::vector<Pose> poses;
  double z = 0;
  poses.push_back(Pose::Identity());
  for (size_t i = 0; i < steps.size(); ++i) {
    z += steps[i];
    const double yaw = yaw_per_frame * static_cast<double>(i + 1);
    poses.push_back(MakePose(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                             Eigen::Vector3d(0, 0, z)));
  }
  return poses;
}

std::vector<double> Times(size_t n, double dt) {
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = dt * static_cast<double>(i);
  return t;
}

TEST(MotionCurves, ConstantSpeedHasNoAccelerationOrJerk) {
  const auto poses = FromSteps(std::vector<double>(20, 1.0));
  const MotionCurves c = ComputeMotionCurves(poses, Times(poses.size(), 0.1), 1.0, Axis::kY);
  EXPECT_TRUE(std::isnan(c.speed_mps[0]));
  EXPECT_NEAR(c.speed_mps[1], 10.0, 1e-12);
  EXPECT_NEAR(c.speed_mps.back(), 10.0, 1e-9);
  EXPECT_TRUE(std::isnan(c.accel_mps2[0]));
  EXPECT_NEAR(c.accel_mps2[5], 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(c.jerk_mps3[1]));
  EXPECT_NEAR(c.jerk_mps3[5], 0.0, 1e-6);
  EXPECT_NEAR(SpeedRoughness(c.speed_mps), 0.0, 1e-9);
}

TEST(MotionCurves, UsesTheRealTimeSteps) {
  // Steps of 1 m over 0.1 s then 1 m over 0.2 s: speeds 10 and 5 m/s; the acceleration
  // between them spans (t2 - t0) / 2 = 0.15 s: (5 - 10) / 0.15.
  const auto poses = FromSteps({1.0, 1.0});
  const MotionCurves c = ComputeMotionCurves(poses, {0.0, 0.1, 0.3}, 1.0, Axis::kY);
  EXPECT_NEAR(c.speed_mps[1], 10.0, 1e-12);
  EXPECT_NEAR(c.speed_mps[2], 5.0, 1e-12);
  EXPECT_NEAR(c.accel_mps2[1], -5.0 / 0.15, 1e-9);
}

TEST(MotionCurves, ScaleMultipliesSpeed) {
  const auto poses = FromSteps(std::vector<double>(5, 0.5));
  EXPECT_NEAR(ComputeMotionCurves(poses, Times(6, 0.1), 2.0, Axis::kY).speed_mps[3], 10.0, 1e-12);
}

TEST(MotionCurves, YawRateAboutTheCameraYAxis) {
  // 0.01 rad per 0.1 s frame about +y (KITTI: y down, a turn to the right): 0.1 rad/s.
  const auto poses = FromSteps(std::vector<double>(10, 1.0), 0.01);
  const MotionCurves c = ComputeMotionCurves(poses, Times(11, 0.1), 1.0, Axis::kY);
  EXPECT_NEAR(c.yaw_rate_dps[4], 0.1 * 180.0 / kPi, 1e-9);
  const MotionCurves x = ComputeMotionCurves(poses, Times(11, 0.1), 1.0, Axis::kX);
  EXPECT_NEAR(x.yaw_rate_dps[4], 0.0, 1e-12);
}

TEST(SpeedRoughness, SawToothGivesFourTimesTheAmplitude) {
  // Speeds alternate v + a and v - a: every second difference is +-4a, so the RMS is 4a.
  const double v = 10.0, a = 0.3;
  std::vector<double> steps;
  for (int i = 0; i < 40; ++i) steps.push_back(0.1 * (i % 2 == 0 ? v + a : v - a));
  const auto poses = FromSteps(steps);
  const MotionCurves c = ComputeMotionCurves(poses, Times(poses.size(), 0.1), 1.0, Axis::kY);
  EXPECT_NEAR(SpeedRoughness(c.speed_mps), 4.0 * a, 1e-9);
  // And the acceleration alternates +-2a / 0.1 s = +-6 m/s^2: every frame exceeds 2 m/s^2.
  EXPECT_NEAR(std::abs(c.accel_mps2[5]), 2.0 * a / 0.1, 1e-8);
  EXPECT_EQ(ShareAbove(c.accel_mps2, 2.0), 1.0);
}

TEST(ShareAbove, CountsOnlyDefinedValues) {
  const double nan = std::nan("");
  EXPECT_EQ(ShareAbove({nan, 1.0, -3.0, 0.5, 2.5}, 2.0), 0.5);
  EXPECT_TRUE(std::isnan(ShareAbove({nan, nan}, 1.0)));
}

TEST(ComputeSmoothness, ComparesPredictionWithGroundTruth) {
  std::vector<double> smooth(40, 1.0), saw;
  for (int i = 0; i < 40; ++i) saw.push_back(i % 2 == 0 ? 1.05 : 0.95);
  const auto gt = FromSteps(smooth);
  const auto pred = FromSteps(saw);
  const SmoothnessResult r = ComputeSmoothness(gt, pred, Times(41, 0.1), 1.0, SmoothnessOptions{});
  EXPECT_NEAR(r.speed_rmse_mps, 0.5, 1e-9);
  EXPECT_NEAR(r.roughness_gt_mps, 0.0, 1e-9);
  EXPECT_NEAR(r.roughness_pred_mps, 2.0, 1e-9);
  EXPECT_TRUE(std::isnan(r.roughness_ratio));  // the ground truth has no roughness to compare
  EXPECT_EQ(r.accel_share_gt, 0.0);
  EXPECT_EQ(r.accel_share_pred, 1.0);
  EXPECT_EQ(r.jerk_share_pred, 1.0);
}

TEST(ComputeSmoothness, NeedsFourPoses) {
  const auto poses = FromSteps({1.0, 1.0});
  EXPECT_THROW(ComputeSmoothness(poses, poses, Times(3, 0.1), 1.0, SmoothnessOptions{}),
               InputError);
}

}  // namespace
}  // namespace idvo::evaluate
