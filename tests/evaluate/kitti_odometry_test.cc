#include "evaluate/kitti_odometry.h"

#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo::evaluate {
namespace {

// Poses along +z, 1 m per frame, optional per-frame yaw.
std::vector<Pose> Line(size_t n, double step_m, double yaw_per_frame = 0.0) {
  std::vector<Pose> poses;
  for (size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    poses.push_back(
        MakePose(Eigen::AngleAxisd(yaw_per_frame * k, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                 Eigen::Vector3d(0, 0, step_m * k)));
  }
  return poses;
}

PosePairs Pair(const std::vector<Pose>& gt, const std::vector<Pose>& pred) {
  PosePairs pairs;
  pairs.gt = gt;
  pairs.pred = pred;
  for (size_t i = 0; i < gt.size(); ++i) {
    pairs.frame_ids.push_back(static_cast<int64_t>(i));
    pairs.gt_index.push_back(i);
  }
  return pairs;
}

KittiResult Evaluate(const std::vector<Pose>& gt, const std::vector<Pose>& pred,
                     const KittiOptions& o) {
  size_t skipped = 0;
  auto segments = KittiSegments(gt, Pair(gt, pred), o, &skipped);
  return SummarizeKitti(std::move(segments), skipped, o);
}

TEST(KittiOdometry, GroundTruthAgainstItselfIsZero) {
  const auto gt = testing::CarTrajectory(2000, 7);
  const KittiResult r = Evaluate(gt, gt, KittiOptions{});
  EXPECT_GT(r.segments.size(), 100u);
  EXPECT_LT(r.t_rel_pct, 1e-9);
  EXPECT_LT(r.r_rel_deg_per_100m, 1e-4);  // acos near 1 is coarse: ~1e-8 rad per segment
}

TEST(KittiOdometry, KnownScaleErrorGivesTheHandComputedTRel) {
  // 121 frames 1 m apart, length 100 m: the end of a segment starting at s is the first
  // frame with d > s + 100, i.e. s + 101; starts 0 and 10 fit (20 + 101 > 120). A prediction
  // 1% too long errs by 0.01 * 101 m over 100 m: t_err = 1.01 %, at speed
  // 100 / (0.1 * 102) m/s.
  KittiOptions o;
  o.lengths_m = {100};
  const KittiResult r = Evaluate(Line(121, 1.0), Line(121, 1.01), o);
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].first_frame, 0);
  EXPECT_EQ(r.segments[0].last_frame, 101);
  EXPECT_EQ(r.segments[1].first_frame, 10);
  EXPECT_NEAR(r.t_rel_pct, 1.01, 1e-9);
  EXPECT_NEAR(r.r_rel_deg_per_100m, 0.0, 1e-12);
  EXPECT_NEAR(r.segments[0].speed_mps, 100.0 / 10.2, 1e-12);
  // Speed 9.80 m/s falls in the overlapping bins centred at 8 and 10 m/s.
  ASSERT_EQ(r.by_speed.size(), 2u);
  EXPECT_EQ(r.by_speed[0].key, 8.0);
  EXPECT_EQ(r.by_speed[1].key, 10.0);
  EXPECT_EQ(r.by_speed[1].segments, 2u);
  ASSERT_EQ(r.by_length.size(), 1u);
  EXPECT_NEAR(r.by_length[0].t_rel_pct, 1.01, 1e-9);
}

TEST(KittiOdometry, KnownYawDriftGivesTheHandComputedErrors) {
  // Same positions, the prediction turning eps rad per frame about y. For the segment
  // (s, e): R(E) = Ry(-eps (e - s)), so r_err = eps (e - s) / len; the relative translation is
  // rotated by -eps s, so |t(E)| = 2 sin(eps s / 2) (e - s).
  const double eps = 1e-4;
  KittiOptions o;
  o.lengths_m = {100};
  const KittiResult r = Evaluate(Line(121, 1.0), Line(121, 1.0, eps), o);
  ASSERT_EQ(r.segments.size(), 2u);
  const double r_err = eps * 101 / 100;
  const double t0 = 0.0;
  const double t1 = 2.0 * std::sin(eps * 10 / 2) * 101 / 100;
  EXPECT_NEAR(r.segments[0].r_err, r_err, 1e-10);
  EXPECT_NEAR(r.segments[1].r_err, r_err, 1e-10);
  EXPECT_NEAR(r.segments[0].t_err, t0, 1e-12);
  EXPECT_NEAR(r.segments[1].t_err, t1, 1e-12);
  EXPECT_NEAR(r.t_rel_pct, 100.0 * (t0 + t1) / 2, 1e-10);
  EXPECT_NEAR(r.r_rel_deg_per_100m, r_err * kRadToDeg * 100.0, 1e-6);
}

TEST(KittiOdometry, PoolingAveragesSegmentsNotSequences) {
  KittiOptions o;
  o.lengths_m = {100};
  size_t skipped = 0;
  // Sequence A: 2 segments at 1.01 %; sequence B (longer): 8 segments at 2.02 %.
  auto a = KittiSegments(Line(121, 1.0), Pair(Line(121, 1.0), Line(121, 1.01)), o, &skipped);
  auto b = KittiSegments(Line(181, 1.0), Pair(Line(181, 1.0), Line(181, 1.0202)), o, &skipped);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 8u);
  a.insert(a.end(), b.begin(), b.end());
  const KittiResult pooled = SummarizeKitti(a, skipped, o);
  EXPECT_NEAR(pooled.t_rel_pct, (2 * 1.01 + 8 * 2.0402) / 10, 1e-9);
}

TEST(KittiOdometry, SegmentsWithAMissingEndAreSkipped) {
  KittiOptions o;
  o.lengths_m = {100};
  const auto gt = Line(121, 1.0);
  PosePairs pairs = Pair(gt, gt);
  // Drop frame 101, the end of the segment starting at 0.
  pairs.gt.erase(pairs.gt.begin() + 101);
  pairs.pred.erase(pairs.pred.begin() + 101);
  pairs.frame_ids.erase(pairs.frame_ids.begin() + 101);
  pairs.gt_index.erase(pairs.gt_index.begin() + 101);
  size_t skipped = 0;
  const auto segments = KittiSegments(gt, pairs, o, &skipped);
  EXPECT_EQ(segments.size(), 1u);
  EXPECT_EQ(skipped, 1u);
}

TEST(KittiOdometry, Float32AgreesWithFloat64ToFiveDigits) {
  const auto gt = testing::CarTrajectory(3000, 8);
  auto pred = testing::CarTrajectory(3000, 8);
  for (size_t i = 0; i < pred.size(); ++i) pred[i](0, 3) += 0.002 * static_cast<double>(i % 17);
  KittiOptions o64;
  KittiOptions o32;
  o32.precision = KittiPrecision::kFloat32;
  const KittiResult r64 = Evaluate(gt, pred, o64);
  const KittiResult r32 = Evaluate(gt, pred, o32);
  ASSERT_EQ(r64.segments.size(), r32.segments.size());
  EXPECT_NEAR(r32.t_rel_pct / r64.t_rel_pct, 1.0, 1e-4);
  EXPECT_NE(r32.t_rel_pct, r64.t_rel_pct);  // float arithmetic really was used
}

}  // namespace
}  // namespace idvo::evaluate
