#include "common/geometry.h"

#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <random>

namespace idvo {
namespace {

using testing::EigenNear;

TEST(InverseRigid, InvertsRandomRigidTransforms) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const Pose pose = testing::RandomRigid(&rng);
    EXPECT_TRUE(EigenNear(InverseRigid(pose) * pose, Pose::Identity(), 1e-12));
  }
}

TEST(RotationLog, RecoversAxisAngle) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0.0, 3.1);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const double a = angle(rng);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    EXPECT_TRUE(EigenNear(RotationLog(r), axis * a, 1e-9));
    EXPECT_NEAR(RotationAngle(r), a, 1e-12);
  }
}

TEST(RotationAngle, IsAccurateForTinyAngles) {
  // acos((trace - 1) / 2) loses everything below ~1e-8 rad; the quaternion form does not.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(1e-10, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(r), 1e-10, 1e-20);
  EXPECT_EQ(RotationAngle(Eigen::Matrix3d::Identity()), 0.0);
}

TEST(RotationAngle, HandlesHalfTurn) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(RotationAngle(r), kPi, 1e-12);
}

TEST(OrthonormalityError, MeasuresDeviation) {
  EXPECT_EQ(OrthonormalityError(Eigen::Matrix3d::Identity()), 0.0);
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m(0, 0) = 1.1;
  EXPECT_NEAR(OrthonormalityError(m), 0.21, 1e-12);
}

TEST(NearestRotation, ProjectsOntoSO3) {
  std::mt19937 rng(9);
  const Eigen::Matrix3d r = testing::RandomRigid(&rng).topLeftCorner<3, 3>();
  Eigen::Matrix3d noisy = r;
  noisy(0, 1) += 1e-4;
  const Eigen::Matrix3d fixed = NearestRotation(noisy);
  EXPECT_LT(OrthonormalityError(fixed), 1e-14);
  EXPECT_NEAR(fixed.determinant(), 1.0, 1e-14);
  EXPECT_TRUE(EigenNear(fixed, r, 1e-4));
}

TEST(RotationFromQuaternion, NormalisesAndMatchesEigen) {
  const Eigen::Matrix3d r =
      RotationFromQuaternion(0.0, 0.0, 2.0 * std::sin(0.25), 2.0 * std::cos(0.25));
  EXPECT_TRUE(
      EigenNear(r, Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-14));
}

}  // namespace
}  // namespace idvo
