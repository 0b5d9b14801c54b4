#include "evaluate/ape_rpe.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <random>

namespace idvo::evaluate {
namespace {

std::vector<Pose> StraightLine(size_t n, double step_m) {
  std::vector<Pose> poses;
  for (size_t i = 0; i < n; ++i) {
    poses.push_back(MakePose(Eigen::Matrix3d::Identity(),
                             Eigen::Vector3d(0, 0, step_m * static_cast<double>(i))));
  }
  return poses;
}

TEST(ComputeApe, GroundTruthAgainstItselfIsZero) {
  const auto gt = testing::CarTrajectory(200, 1);
  for (Alignment a : {Alignment::kNone, Alignment::kSe3, Alignment::kSim3, Alignment::kScale}) {
    const ApeResult r = ComputeApe(gt, gt, a);
    EXPECT_LT(r.translation_stats.max, 1e-9) << EnumName(a);
    EXPECT_LT(r.rotation_stats.max, 1e-6) << EnumName(a);
    EXPECT_NEAR(r.transform.scale, 1.0, 1e-12);
  }
}

TEST(ComputeApe, ConstantOffsetWithoutAlignment) {
  const auto gt = StraightLine(10, 1.0);
  auto est = gt;
  for (auto& p : est) p(0, 3) += 0.3;
  const ApeResult r = ComputeApe(gt, est, Alignment::kNone);
  EXPECT_NEAR(r.translation_stats.rmse, 0.3, 1e-12);
  EXPECT_NEAR(r.translation_stats.std, 0.0, 1e-12);
  EXPECT_EQ(r.translation_stats.count, 10u);
  // SE(3) alignment removes the offset entirely.
  EXPECT_LT(ComputeApe(gt, est, Alignment::kSe3).translation_stats.max, 1e-12);
}

TEST(ComputeApe, Sim3RecoversAKnownSimilarityTo1e9) {
  std::mt19937 rng(21);
  const auto gt = testing::CarTrajectory(300, 4);
  Similarity s;
  const Pose rigid = testing::RandomRigid(&rng, 100.0);
  s.rotation = rigid.topLeftCorner<3, 3>();
  s.translation = rigid.topRightCorner<3, 1>();
  s.scale = 0.37;
  const auto est = ApplySimilarity(s, gt);
  const ApeResult r = ComputeApe(gt, est, Alignment::kSim3);
  EXPECT_NEAR(r.transform.scale, 1.0 / 0.37, 1e-9);
  EXPECT_TRUE(testing::EigenNear(r.transform.rotation, s.rotation.transpose(), 1e-9));
  EXPECT_LT(r.translation_stats.max, 1e-9);
  EXPECT_LT(r.rotation_stats.max, 1e-6);
}

TEST(ComputeApe, StatsFollowEvo) {
  // Errors 1, 2, 3, 4 (m) along x: rmse sqrt(7.5), mean 2.5, median 2.5, std sqrt(1.25).
  const auto gt = StraightLine(4, 1.0);
  auto est = gt;
  for (size_t i = 0; i < 4; ++i) est[i](0, 3) += static_cast<double>(i + 1);
  const ErrorStats s = ComputeApe(gt, est, Alignment::kNone).translation_stats;
  EXPECT_NEAR(s.rmse, std::sqrt(7.5), 1e-12);
  EXPECT_NEAR(s.mean, 2.5, 1e-12);
  EXPECT_NEAR(s.median, 2.5, 1e-12);
  EXPECT_NEAR(s.std, std::sqrt(1.25), 1e-12);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_NEAR(s.sse, 30.0, 1e-12);
}

TEST(ComputeApe, RotationErrorInDegrees) {
  const auto gt = StraightLine(5, 1.0);
  auto est = gt;
  for (auto& p : est)
    p.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(2.0 * kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(ComputeApe(gt, est, Alignment::kNone).rotation_stats.mean, 2.0, 1e-9);
}

TEST(ComputeApe, AlignmentNeedsThreePoses) {
  const auto gt = StraightLine(2, 1.0);
  EXPECT_THROW(ComputeApe(gt, gt, Alignment::kSe3), InputError);
  EXPECT_NO_THROW(ComputeApe(gt, gt, Alignment::kNone));
}

TEST(RpePairs, FramesConsecutiveAndAllPairs) {
  const auto poses = StraightLine(10, 1.0);
  RpeOptions o;
  o.delta = 3;
  EXPECT_EQ(RpePairs(poses, o), (std::vector<std::pair<size_t, size_t>>{{0, 3}, {3, 6}, {6, 9}}));
  o.all_pairs = true;
  EXPECT_EQ(RpePairs(poses, o).size(), 7u);
  EXPECT_EQ(RpePairs(poses, o).back(), std::make_pair(size_t{6}, size_t{9}));
}

TEST(RpePairs, MetresWalkThePathAndReset) {
  // 1 m steps, delta 2.5 m: the path reaches 2.5 at frames 3, 6, 9 (frame 0 is no start).
  const auto poses = StraightLine(11, 1.0);
  RpeOptions o;
  o.delta = 2.5;
  o.unit = DeltaUnit::kMeters;
  EXPECT_EQ(RpePairs(poses, o), (std::vector<std::pair<size_t, size_t>>{{3, 6}, {6, 9}}));
}

TEST(ComputeRpe, KnownStepErrorIsRecovered) {
  // Ground truth 1 m per frame, estimate 1.1 m: each 1-frame relative error is 0.1 m.
  const auto gt = StraightLine(20, 1.0);
  const auto est = StraightLine(20, 1.1);
  const RpeResult r = ComputeRpe(gt, est, RpeOptions{});
  EXPECT_EQ(r.pairs.size(), 19u);
  EXPECT_NEAR(r.translation_stats.mean, 0.1, 1e-12);
  EXPECT_NEAR(r.translation_stats.std, 0.0, 1e-12);
  EXPECT_NEAR(r.rotation_stats.max, 0.0, 1e-12);
}

TEST(ComputeRpe, InvariantToARigidTransformOfTheEstimate) {
  std::mt19937 rng(22);
  const auto gt = testing::CarTrajectory(100, 5);
  auto est = testing::CarTrajectory(100, 6);
  const RpeResult a = ComputeRpe(gt, est, RpeOptions{});
  const Pose t = testing::RandomRigid(&rng, 30.0);
  for (auto& p : est) p = t * p;
  const RpeResult b = ComputeRpe(gt, est, RpeOptions{});
  EXPECT_NEAR(a.translation_stats.rmse, b.translation_stats.rmse, 1e-9);
  EXPECT_NEAR(a.rotation_stats.rmse, b.rotation_stats.rmse, 1e-7);
}

TEST(ComputeRpe, DeltaLargerThanTrajectoryIsAnError) {
  const auto gt = StraightLine(5, 1.0);
  RpeOptions o;
  o.delta = 10;
  EXPECT_THROW(ComputeRpe(gt, gt, o), InputError);
}

}  // namespace
}  // namespace idvo::evaluate
