#include "evaluate/snippet_ate.h"

#include "evaluate/trajectory_io.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace idvo::evaluate {
namespace {

PosePairs PairsOf(const std::vector<Pose>& gt, const std::vector<Pose>& pred) {
  PosePairs pairs;
  pairs.gt = gt;
  pairs.pred = pred;
  for (size_t i = 0; i < gt.size(); ++i) {
    pairs.frame_ids.push_back(static_cast<int64_t>(i));
    pairs.gt_index.push_back(i);
  }
  return pairs;
}

std::vector<int64_t> Ids(size_t n) {
  std::vector<int64_t> ids(n);
  for (size_t i = 0; i < n; ++i) ids[i] = static_cast<int64_t>(i);
  return ids;
}

TEST(SnippetAte, ScaledPredictionScoresZero) {
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::vector<Eigen::Vector3d> pred = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  double scale = 0;
  EXPECT_NEAR(SnippetAte(gt, pred, &scale), 0.0, 1e-15);
  EXPECT_NEAR(scale, 2.0, 1e-15);
}

TEST(SnippetAte, DividesByNOutsideTheRoot) {
  // Orthogonal prediction: the best scale is 0 and the error is |gt| / n, not an RMSE.
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {3, 0, 0}, {0, 4, 0}, {0, 0, 0}, {0, 0, 0}};
  const std::vector<Eigen::Vector3d> pred = {{0, 0, 0}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  double scale = -1;
  EXPECT_NEAR(SnippetAte(gt, pred, &scale), 5.0 / 5.0, 1e-15);
  EXPECT_EQ(scale, 0.0);
}

TEST(SnippetAte, HandComputedWindow) {
  // gt (0,0,0), (0,0,1), (0,0,2); pred (0,0,0), (0,0,1), (0,1,1):
  // s = (1 + 2) / (1 + 2) = 1, residuals 0, 0, |(0,1,-1)| -> sqrt(2) / 3.
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}};
  const std::vector<Eigen::Vector3d> pred = {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}};
  EXPECT_NEAR(SnippetAte(gt, pred), std::sqrt(2.0) / 3.0, 1e-15);
}

TEST(SnippetAte, OffsetAlignsTheFirstPosition) {
  const std::vector<Eigen::Vector3d> gt = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}};
  const std::vector<Eigen::Vector3d> pred = {{5, 5, 5}, {5, 5, 6}, {5, 5, 7}};
  EXPECT_NEAR(SnippetAte(gt, pred), 0.0, 1e-15);
}

TEST(SnippetAteFromPairs, CutsEveryWindowOfAFullTrajectory) {
  const auto gt = testing::CarTrajectory(50, 1);
  const SnippetAteResult r = SnippetAteFromPairs(PairsOf(gt, gt), Ids(50), 5);
  EXPECT_EQ(r.windows.size(), 46u);
  EXPECT_EQ(r.skipped, 0u);
  EXPECT_LT(r.mean, 1e-12);
  EXPECT_EQ(r.windows.front().first_frame, 0);
  EXPECT_EQ(r.windows.back().first_frame, 45);
}

TEST(SnippetAteFromPairs, InvariantToRigidTransformAndScaleOfThePrediction) {
  std::mt19937 rng(31);
  const auto gt = testing::CarTrajectory(80, 2);
  auto pred = testing::CarTrajectory(80, 3);
  const SnippetAteResult a = SnippetAteFromPairs(PairsOf(gt, pred), Ids(80), 5);
  const Pose t = testing::RandomRigid(&rng, 100.0);
  for (auto& p : pred) {
    p = t * p;
    p.topRightCorner<3, 1>() *= 3.0;  // a global scale too (applied after the rigid move)
  }
  const SnippetAteResult b = SnippetAteFromPairs(PairsOf(gt, pred), Ids(80), 5);
  EXPECT_GT(a.mean, 1e-4);
  EXPECT_NEAR(a.mean, b.mean, 1e-12);
  EXPECT_NEAR(a.std, b.std, 1e-12);
}

TEST(SnippetAteFromPairs, WindowsWithAMissingFrameAreSkippedAndCounted) {
  const auto gt = testing::CarTrajectory(30, 4);
  PosePairs pairs = PairsOf(gt, gt);
  // Remove frame 12: the windows starting at 8..12 lack it.
  pairs.gt.erase(pairs.gt.begin() + 12);
  pairs.pred.erase(pairs.pred.begin() + 12);
  pairs.frame_ids.erase(pairs.frame_ids.begin() + 12);
  pairs.gt_index.erase(pairs.gt_index.begin() + 12);
  const SnippetAteResult r = SnippetAteFromPairs(pairs, Ids(30), 5);
  EXPECT_EQ(r.windows.size(), 26u - 5u);
  EXPECT_EQ(r.skipped, 5u);
}

TEST(SnippetAteFromPairs, MeanAndPopulationStd) {
  // Three windows of a 7-frame trajectory with known errors: check mean and ddof-0 std.
  std::vector<Pose> gt, pred;
  for (int i = 0; i < 7; ++i) {
    gt.push_back(MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, i)));
    pred.push_back(
        MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 6 ? 1.0 : 0.0, 0, i)));
  }
  const SnippetAteResult r = SnippetAteFromPairs(PairsOf(gt, pred), Ids(7), 5);
  ASSERT_EQ(r.windows.size(), 3u);
  double sum = 0;
  for (const auto& w : r.windows) sum += w.ate;
  const double mean = sum / 3;
  double var = 0;
  for (const auto& w : r.windows) var += (w.ate - mean) * (w.ate - mean);
  EXPECT_EQ(r.windows[0].ate, 0.0);
  EXPECT_EQ(r.windows[1].ate, 0.0);
  EXPECT_GT(r.windows[2].ate, 0.0);
  EXPECT_NEAR(r.mean, mean, 1e-15);
  EXPECT_NEAR(r.std, std::sqrt(var / 3), 1e-15);
}

TEST(SnippetAteFromSnippets, SnippetsCutFromTheTruthScoreZero) {
  testing::TempDir dir;
  const auto gt_poses = testing::CarTrajectory(20, 5);
  Trajectory gt;
  gt.world_from_cam = gt_poses;
  for (int i = 0; i < 20; ++i) gt.frame_ids.push_back(i);
  for (int start = 0; start + 5 <= 20; start += 3) {
    Trajectory snippet;
    for (int k = 0; k < 5; ++k) {
      snippet.world_from_cam.push_back(gt_poses[start].inverse() * gt_poses[start + k]);
      snippet.timestamps_s.push_back(0.1 * (start + k));
    }
    char name[32];
    std::snprintf(name, sizeof(name), "snips/%06d.txt", start);
    dir.Write(name, FormatTum(snippet));
  }
  // A snippet starting beyond the ground truth is skipped.
  dir.Write("snips/000018.txt",
            "1.8 0 0 0 0 0 0 1\n1.9 0 0 1 0 0 0 1\n2.0 0 0 1 0 0 0 1\n2.1 0 0 1 0 0 0 1\n2.2 0 0 1 "
            "0 0 0 1\n");
  const SnippetAteResult r = SnippetAteFromSnippets(gt, ReadSnippetFolder(dir.File("snips")), 5);
  EXPECT_EQ(r.windows.size(), 6u);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_LT(r.mean, 1e-12);
}

TEST(SnippetAteSnippetsVsSnippets, FollowsEvalPose) {
  testing::TempDir dir;
  // Ground truth moves 1 m per frame along z; the prediction half as far (scale 2 fixes it)
  // except the last frame, which is 0.1 m off sideways.
  dir.Write("gt/000000.txt", "0.0 0 0 0 0 0 0 1\n0.1 0 0 1 0 0 0 1\n0.2 0 0 2 0 0 0 1\n");
  dir.Write("pred/000000.txt", "0.0 0 0 0 0 0 0 1\n0.1 0 0 0.5 0 0 0 1\n0.2 0.05 0 1 0 0 0 1\n");
  dir.Write("pred/000001.txt", "0.1 0 0 0 0 0 0 1\n0.2 0 0 1 0 0 0 1\n");  // no ground truth file
  const SnippetAteResult r = SnippetAteSnippetsVsSnippets(
      ReadSnippetFolder(dir.File("gt")), ReadSnippetFolder(dir.File("pred")), 0.01);
  ASSERT_EQ(r.windows.size(), 1u);
  EXPECT_EQ(r.skipped, 1u);
  // s = (0.5 + 2) / (0.25 + 0.0025 + 1); residual at frame 2 = (2 s * 0.05 ... ) computed here:
  const double s = 2.5 / 1.2525;
  const double e1 = std::pow(s * 0.5 - 1, 2);
  const double e2 = std::pow(s * 0.05, 2) + std::pow(s * 1 - 2, 2);
  EXPECT_NEAR(r.windows[0].ate, std::sqrt(e1 + e2) / 3, 1e-12);
}

}  // namespace
}  // namespace idvo::evaluate
