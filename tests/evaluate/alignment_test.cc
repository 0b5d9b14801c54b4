#include "evaluate/alignment.h"

#include "tests/test_support.h"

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
