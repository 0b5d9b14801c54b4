// Invariants on the real public trajectories of ../shared/data (KITTI ground truth, the
// ORB-SLAM2 and S-PTAM estimates of sequence 00, the 13-column kitti-odom-eval examples, the
// TUM fr1_xyz pair). Skipped with a message when the folder is absent.
#include "evaluate/pose_evaluation.h"
#include "evaluate/trajectory_io.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <random>

namespace idvo::evaluate {
namespace {

using testing::TempDir;

PoseEvalOptions Single(const std::string& gt, const std::string& pred) {
  PoseEvalOptions o;
  o.gt_path = gt;
  o.pred_path = pred;
  return o;
}

TEST(RealData, Kitti00GroundTruthAgainstItselfIsZero) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string gt = data + "/kitti/odometry/poses/00.txt";
  const PoseReport r = EvaluatePose(Single(gt, gt));
  const SequenceReport& s = r.sequences[0];
  EXPECT_EQ(s.gt.poses, 4541u);
  EXPECT_EQ(s.times.source, TimeStepSource::kTimesTxt);  // found in the KITTI layout of ../shared/data
  EXPECT_EQ(s.snippet_ate->windows.size(), 4537u);
  EXPECT_LT(s.snippet_ate->mean, 1e-12);
  EXPECT_LT(s.ape->translation_stats.max, 1e-9);
  EXPECT_LT(s.rpe->translation_stats.max, 1e-9);
  EXPECT_LT(s.kitti->t_rel_pct, 1e-9);
  EXPECT_NEAR(s.smoothness->speed_rmse_mps, 0.0, 1e-9);
}

TEST(RealData, Kitti00AlignmentOrderSim3SE3None) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string gt = data + "/kitti/odometry/poses/00.txt";
  for (const char* method : {"KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"}) {
    PoseEvalOptions o = Single(gt, data + "/trajectories/kitti_00/" + method);
    double rmse[3];
    const Alignment alignments[3] = {Alignment::kSim3, Alignment::kSe3, Alignment::kNone};
    for (int i = 0; i < 3; ++i) {
      o.alignment = alignments[i];
      rmse[i] = EvaluatePose(o).sequences[0].ape->translation_stats.rmse;
    }
    EXPECT_LE(rmse[0], rmse[1]) << method;
    EXPECT_LE(rmse[1], rmse[2]) << method;
    // Stereo SLAM on 00: metre-level APE, not a unit or frame mix-up.
    EXPECT_GT(rmse[0], 0.1) << method;
    EXPECT_LT(rmse[0], 20.0) << method;
  }
}

TEST(RealData, Kitti00PlausibleDevkitErrors) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const PoseReport r = EvaluatePose(Single(data + "/kitti/odometry/poses/00.txt",
                                           data + "/trajectories/kitti_00/KITTI_00_ORB.txt"));
  const KittiResult& k = *r.sequences[0].kitti;
  // Every one of the 455 start frames has all 8 lengths except near the end of the sequence.
  EXPECT_GT(k.segments.size(), 3000u);
  EXPECT_LT(k.segments.size(), 455u * 8u);
  EXPECT_GT(k.t_rel_pct, 0.2);  // stereo ORB-SLAM2 is well under 2 % on 00
  EXPECT_LT(k.t_rel_pct, 2.0);
  ASSERT_EQ(k.by_length.size(), 8u);
}

TEST(RealData, RigidTransformOfThePredictionLeavesSnippetAteAndTRelUnchanged) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  const std::string gt = data + "/kitti/odometry/poses/00.txt";
  const std::string pred = data + "/trajectories/kitti_00/KITTI_00_SPTAM.txt";
  Trajectory moved = ReadTrajectory(pred);
  std::mt19937 rng(40);
  const Pose t = testing::RandomRigid(&rng, 500.0);
  for (auto& p : moved.world_from_cam) p = t * p;
  const PoseReport a = EvaluatePose(Single(gt, pred));
  const PoseReport b = EvaluatePose(Single(gt, dir.Write("moved.txt", FormatKitti(moved))));
  const auto& x = a.sequences[0];
  const auto& y = b.sequences[0];
  EXPECT_NEAR(x.snippet_ate->mean, y.snippet_ate->mean, 1e-9 * x.snippet_ate->mean);
  EXPECT_NEAR(x.snippet_ate->std, y.snippet_ate->std, 1e-8 * x.snippet_ate->std);
  EXPECT_NEAR(x.kitti->t_rel_pct, y.kitti->t_rel_pct, 1e-9 * x.kitti->t_rel_pct);
  EXPECT_NEAR(x.kitti->r_rel_deg_per_100m, y.kitti->r_rel_deg_per_100m,
              1e-6 * x.kitti->r_rel_deg_per_100m);
  // Sim(3) APE is invariant as well; unaligned APE is not.
  EXPECT_NEAR(x.ape->translation_stats.rmse, y.ape->translation_stats.rmse, 1e-7);
}

TEST(RealData, ThirteenAndTwelveColumnFormsOfOneTrajectoryAgree) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  const std::string gt = data + "/kitti/odometry/poses/09.txt";
  const std::string pred12 = data + "/trajectories/kitti_odom_eval_examples/example_1/09.txt";
  // The same poses in the 13-column form, index first.
  Trajectory t = ReadTrajectory(pred12);
  const std::string pred13 = dir.Write("09_13.txt", FormatKitti(t, true));
  EXPECT_EQ(DetectFormat(pred13), TrajectoryFormat::kKittiIndexed);
  const PoseReport a = EvaluatePose(Single(gt, pred12));
  const PoseReport b = EvaluatePose(Single(gt, pred13));
  const auto& x = a.sequences[0];
  const auto& y = b.sequences[0];
  EXPECT_EQ(x.snippet_ate->windows.size(), 1587u);  // the paper's count for sequence 09
  EXPECT_EQ(x.snippet_ate->mean, y.snippet_ate->mean);
  EXPECT_EQ(x.snippet_ate->std, y.snippet_ate->std);
  EXPECT_EQ(x.ape->translation_stats.rmse, y.ape->translation_stats.rmse);
  EXPECT_EQ(x.rpe->rotation_stats.rmse, y.rpe->rotation_stats.rmse);
  EXPECT_EQ(x.kitti->t_rel_pct, y.kitti->t_rel_pct);
  EXPECT_EQ(x.kitti->r_rel_deg_per_100m, y.kitti->r_rel_deg_per_100m);
  EXPECT_EQ(x.smoothness->roughness_pred_mps, y.smoothness->roughness_pred_mps);
}

TEST(RealData, ThirteenColumnExampleWithGapsIsScored) {
  IDVO_REQUIRE_SHARED_DATA(data);
  PoseEvalOptions o;
  o.gt_dir = data + "/kitti/odometry/poses";
  o.pred_dir = data + "/trajectories/kitti_odom_eval_examples/example_0";
  o.sequences = {"09", "10"};
  const PoseReport r = EvaluatePose(o);
  ASSERT_EQ(r.sequences.size(), 2u);
  const auto& s09 = r.sequences[0];
  EXPECT_EQ(s09.pred.format, TrajectoryFormat::kKittiIndexed);
  EXPECT_EQ(s09.pred.poses, 1589u);
  EXPECT_EQ(s09.pair_frame_ids.front(), 2);  // example_0 starts at frame 2
  // Windows needing frames 0 or 1 (or a gap) are skipped, all others scored.
  EXPECT_EQ(s09.snippet_ate->windows.size() + s09.snippet_ate->skipped, 1587u);
  EXPECT_GE(s09.snippet_ate->skipped, 2u);
  EXPECT_GT(s09.snippet_ate->mean, 0.0);
  EXPECT_LT(s09.snippet_ate->mean, 1.0);
  const auto& s10 = r.sequences[1];
  EXPECT_EQ(s10.snippet_ate->windows.size() + s10.snippet_ate->skipped, 1197u);
  EXPECT_EQ(r.pooled_kitti->segments.size(),
            s09.kitti->segments.size() + s10.kitti->segments.size());
}

TEST(RealData, TumPairAssociatesThe785PairsWithBothMethods) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string gt = data + "/tum/freiburg1_xyz-groundtruth.txt";
  const std::string est = data + "/tum/freiburg1_xyz-rgbdslam.txt";
  const Trajectory ref = ReadTrajectory(gt);
  const Trajectory pred = ReadTrajectory(est);
  const auto evo = AssociateTimestamps(ref.timestamps_s, pred.timestamps_s, 0.01, 0.0,
                                       AssociationMethod::kEvoNearest);
  const auto tum = AssociateTimestamps(ref.timestamps_s, pred.timestamps_s, 0.01, 0.0,
                                       AssociationMethod::kTumGreedy);
  EXPECT_EQ(evo.size(), 785u);
  EXPECT_EQ(tum.size(), 785u);
  for (size_t i = 0; i < std::min(evo.size(), tum.size()); ++i) {
    EXPECT_EQ(evo[i].ref, tum[i].ref);
    EXPECT_EQ(evo[i].est, tum[i].est);
  }
  PoseEvalOptions o = Single(gt, est);
  o.window = 5;
  const PoseReport r = EvaluatePose(o);
  EXPECT_EQ(r.sequences[0].pair_frame_ids.size(), 785u);
  EXPECT_EQ(r.sequences[0].times.source, TimeStepSource::kTumStamps);
  // RGB-D SLAM on fr1_xyz: centimetre-level APE.
  EXPECT_LT(r.sequences[0].ape->translation_stats.rmse, 0.1);
  EXPECT_GT(r.sequences[0].ape->translation_stats.rmse, 0.001);
}

TEST(RealData, TumGroundTruthAgainstItselfIsZero) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string gt = data + "/tum/freiburg1_xyz-groundtruth.txt";
  const PoseReport r = EvaluatePose(Single(gt, gt));
  EXPECT_EQ(r.sequences[0].pair_frame_ids.size(), 3000u);
  EXPECT_LT(r.sequences[0].ape->translation_stats.max, 1e-9);
  EXPECT_LT(r.sequences[0].snippet_ate->mean, 1e-12);
}

}  // namespace
}  // namespace idvo::evaluate
