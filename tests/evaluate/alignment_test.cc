#include "evaluate/alignment.h"

#include "tests/test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <random>

namespace idvo::evaluate {
namespace {

using testing::EigenNear;

Similarity RandomSimilarity(std::mt19937* rng) {
  Similarity s;
  const Pose rigid = testing::RandomRigid(rng, 50.0);
  s.rotation = rigid.topLeftCorner<3, 3>();
  s.translation = rigid.topRightCorner<3, 1>();
  s.scale = std::uniform_real_distribution<double>(0.2, 5.0)(*rng);
  return s;
}

TEST(Umeyama, RecoversAKnownSimilarity) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 20.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Similarity truth = RandomSimilarity(&rng);
    std::vector<Eigen::Vector3d> src(40), dst(40);
    for (size_t i = 0; i < src.size(); ++i) {
      src[i] = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      dst[i] = truth * src[i];
    }
    const Similarity fit = Umeyama(src, dst, true);
    EXPECT_NEAR(fit.scale, truth.scale, 1e-9 * truth.scale);
    EXPECT_TRUE(EigenNear(fit.rotation, truth.rotation, 1e-9));
    EXPECT_TRUE(EigenNear(fit.translation, truth.translation, 1e-9 * 50));
  }
}

TEST(Umeyama, WithoutScaleKeepsScaleOne) {
  std::mt19937 rng(12);
  Similarity truth = RandomSimilarity(&rng);
  truth.scale = 1.0;
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 10; ++i) {
    src.emplace_back(i, i * i * 0.1, std::sin(i));
    dst.push_back(truth * src.back());
  }
  const Similarity fit = Umeyama(src, dst, false);
  EXPECT_EQ(fit.scale, 1.0);
  EXPECT_TRUE(EigenNear(fit.rotation, truth.rotation, 1e-9));
}

TEST(Umeyama, NeverReturnsAReflection) {
  // A mirrored point set: the best orthogonal map is a reflection; Umeyama must not return it.
  std::vector<Eigen::Vector3d> src = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.emplace_back(-p.x(), p.y(), p.z());
  const Similarity fit = Umeyama(src, dst, true);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
}

TEST(FitAlignment, ScaleOnlyUsesTheSim3Scale) {
  std::mt19937 rng(13);
  const std::vector<Pose> ref = testing::CarTrajectory(50, 3);
  Similarity truth = RandomSimilarity(&rng);
  const std::vector<Pose> est = ApplySimilarity(truth, ref);
  const Similarity sim3 = FitAlignment(ref, est, Alignment::kSim3);
  const Similarity scale = FitAlignment(ref, est, Alignment::kScale);
  EXPECT_NEAR(sim3.scale, 1.0 / truth.scale, 1e-9);
  EXPECT_EQ(scale.scale, sim3.scale);
  EXPECT_EQ(scale.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(scale.translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(FitAlignment(ref, est, Alignment::kSe3).scale, 1.0);
  EXPECT_EQ(FitAlignment(ref, est, Alignment::kNone).rotation, Eigen::Matrix3d::Identity());
}

TEST(ApplySimilarity, MapsPositionsAndRotations) {
  std::mt19937 rng(14);
  const Similarity s = RandomSimilarity(&rng);
  const std::vector<Pose> poses = {testing::RandomRigid(&rng)};
  const Pose out = ApplySimilarity(s, poses)[0];
  EXPECT_TRUE(EigenNear(out.topRightCorner<3, 1>(),
                        s * Eigen::Vector3d(poses[0].topRightCorner<3, 1>()), 1e-12));
  EXPECT_TRUE(
      EigenNear(out.topLeftCorner<3, 3>(), s.rotation * poses[0].topLeftCorner<3, 3>(), 1e-12));
}

}  // namespace
}  // namespace idvo::evaluate

namespace idvo::evaluate {
namespace {

// Positions of the poses after `t`, as the APE sees them.
double MeanError(const std::vector<Pose>& ref, const std::vector<Pose>& est, const Similarity& t,
                 size_t first, size_t last) {
  double sum = 0;
  for (size_t i = first; i < last; ++i)
    sum +=
        (t * Eigen::Vector3d(est[i].topRightCorner<3, 1>()) - ref[i].topRightCorner<3, 1>()).norm();
  return sum / static_cast<double>(last - first);
}

std::vector<Pose> Moved(const std::vector<Pose>& poses, const Pose& world_change) {
  std::vector<Pose> out;
  for (const Pose& p : poses) out.push_back(world_change * p);
  return out;
}

TEST(YawAlignment, RecoversYawAndTranslationAboutTheUpAxis) {
  const auto gt = testing::CarTrajectory(400, 5);  // KITTI axes: y is vertical
  Pose change = Pose::Identity();
  change.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  change.topRightCorner<3, 1>() = Eigen::Vector3d(12, -1.5, 40);
  const std::vector<Pose> est = Moved(gt, change.inverse());
  const Similarity fit = FitAlignment(gt, est, Alignment::kYaw);
  EXPECT_DOUBLE_EQ(fit.scale, 1.0);
  EXPECT_TRUE(EigenNear(fit.rotation, change.topLeftCorner<3, 3>(), 1e-9));
  EXPECT_TRUE(EigenNear(fit.translation, change.topRightCorner<3, 1>(), 1e-8));
  EXPECT_LT(MeanError(gt, est, fit, 0, gt.size()), 1e-9);
}

TEST(YawAlignment, LeavesATiltThatSe3Removes) {
  const auto gt = testing::CarTrajectory(400, 6);
  Pose tilt = Pose::Identity();
  tilt.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const std::vector<Pose> est = Moved(gt, tilt);
  const double yaw_error = MeanError(gt, est, FitAlignment(gt, est, Alignment::kYaw), 0, 400);
  const double se3_error = MeanError(gt, est, FitAlignment(gt, est, Alignment::kSe3), 0, 400);
  EXPECT_LT(se3_error, 1e-9);
  EXPECT_GT(yaw_error, 0.1);  // pitch is observable with gravity: 4-DoF must not absorb it
  // About z (the TUM/ENU convention) the same trajectory turned about z is recovered.
  Pose about_z = Pose::Identity();
  about_z.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<Pose> turned = Moved(gt, about_z);
  AlignOptions z;
  z.up_axis = Axis::kZ;
  EXPECT_LT(MeanError(gt, turned, FitAlignment(gt, turned, Alignment::kYaw, z), 0, 400), 1e-9);
  EXPECT_GT(MeanError(gt, turned, FitAlignment(gt, turned, Alignment::kYaw), 0, 400), 1.0);
}

TEST(FitAlignment, OnTheFirstNPairsOnly) {
  const auto gt = testing::CarTrajectory(300, 7);
  Pose change = Pose::Identity();
  change.topRightCorner<3, 1>() = Eigen::Vector3d(3, 0, -2);
  std::vector<Pose> est = Moved(gt, change);
  for (size_t i = 100; i < est.size(); ++i) est[i](0, 3) += 0.05 * static_cast<double>(i - 100);
  AlignOptions first;
  first.first_n = 100;
  for (Alignment a : {Alignment::kSe3, Alignment::kSim3, Alignment::kYaw}) {
    EXPECT_LT(MeanError(gt, est, FitAlignment(gt, est, a, first), 0, 100), 1e-9) << EnumName(a);
    EXPECT_GT(MeanError(gt, est, FitAlignment(gt, est, a), 0, 100), 0.1) << EnumName(a);
  }
  first.first_n = 2;
  testing::ExpectInputError([&] { FitAlignment(gt, est, Alignment::kSe3, first); },
                            "alignment se3 fitted on the first 2 pairs needs at least 3",
                            "found 2");
  EXPECT_EQ(ParseAlignmentName("4dof"), Alignment::kYaw);
  EXPECT_EQ(AlignOptionsText(Alignment::kYaw, {50, Axis::kZ}),
            "4dof (about z) fitted on the first 50 pairs");
}

}  // namespace
}  // namespace idvo::evaluate
