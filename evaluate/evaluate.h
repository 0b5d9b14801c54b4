#pragma once

// idvo's evaluation library: the public C++ API for scoring any VO method's trajectories.
//
//   find_package(idvo REQUIRED)
//   target_link_libraries(my_app PRIVATE idvo::evaluate)
//
//   #include "evaluate/evaluate.h"
//   using namespace idvo::evaluate;
//   Trajectory gt = ReadTrajectory("poses/09.txt");          // KITTI 12/13 columns or TUM
//   Trajectory pred = ReadTrajectory("my_method/09.txt");
//   PosePairs pairs = MatchByFrame(gt, pred);                // or MatchByTime for TUM
//   SnippetAteResult ate = SnippetAteFromPairs(pairs, gt.frame_ids, 5);   // SfMLearner ATE
//   ApeResult ape = ComputeApe(pairs.gt, pairs.pred, Alignment::kSim3);   // evo APE
//   RpeResult rpe = ComputeRpe(pairs.gt, ApplySimilarity(ape.transform, pairs.pred), {});
//   size_t skipped = 0;
//   KittiResult kitti = SummarizeKitti(
//       KittiSegments(gt.world_from_cam, pairs, KittiOptions{}, &skipped), skipped, {});
//
// Or everything at once, as `idvo evaluate pose` does:
//   PoseEvalOptions options;  options.gt_path = ...;  options.pred_path = ...;
//   PoseReport report = EvaluatePose(options);
//   std::string json = PoseReportJson(report);     // schemas/pose_metrics.schema.json
//
// Every function that reads user data throws idvo::InputError ("file:line: what was
// expected"); poses follow the convention of common/geometry.h (world_from_cam).

#include "evaluate/alignment.h"
#include "evaluate/ape_rpe.h"
#include "evaluate/association.h"
#include "evaluate/error_stats.h"
#include "evaluate/kitti_odometry.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_report.h"
#include "evaluate/smoothness.h"
#include "evaluate/snippet_ate.h"
#include "evaluate/trajectory.h"
#include "evaluate/trajectory_io.h"
