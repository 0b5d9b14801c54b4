#pragma once

#include "common/enum_names.h"
#include "evaluate/trajectory.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// How two timestamped trajectories are paired (protocols §1). On the TUM fr1_xyz pair both
// give the same 785 pairs; they can differ on irregular stamps.
IDVO_ENUM(AssociationMethod,
          // evo `associate_trajectories`: every stamp of the shorter trajectory (the estimate when
          // both are equally long) takes the nearest stamp of the longer one when |dt| <= max_diff;
          // a stamp of the longer one may be used twice.
          (kEvoNearest, "evo-nearest"),
          // TUM `associate.py` (and SfMLearner): all pairs with |dt| < max_diff, taken greedily
          // closest first, each stamp used once.
          (kTumGreedy, "tum-greedy"));
IDVO_ENUM_ALIASES(AssociationMethod, (kEvoNearest, "evo"), (kTumGreedy, "tum"),
                  (kTumGreedy, "sfmlearner"));

AssociationMethod ParseAssociationName(const std::string& name);  // also "evo" and "tum"

struct IndexPair {
  size_t ref = 0;  // index into the reference (ground truth) stamps
  size_t est = 0;  // index into the estimate stamps
};

// Pairs `ref` and `est` stamps (seconds, strictly increasing); `est_offset_s` is added to the
// estimate's stamps first. Result sorted by reference index (then estimate index).
std::vector<IndexPair> AssociateTimestamps(const std::vector<double>& ref,
                                           const std::vector<double>& est, double max_diff_s,
                                           double est_offset_s, AssociationMethod method);

// Ground truth and prediction, paired pose by pose: what every metric works on.
struct PosePairs {
  std::vector<Pose> gt;              // world_from_cam of the ground truth, per pair
  std::vector<Pose> pred;            // world_from_cam of the prediction, per pair
  std::vector<int64_t> frame_ids;    // the ground truth's frame id of each pair
  std::vector<size_t> gt_index;      // index of the pair's pose in the ground truth
  std::vector<double> timestamps_s;  // ground-truth time of each pair; empty when unknown
  std::string method;                // "frame-index", "evo-nearest" or "tum-greedy"

  size_t size() const { return gt.size(); }
};

// Pairs poses with equal frame ids (KITTI files; line order for 12 columns). Carries the
// ground truth's timestamps when it has them. Throws InputError when nothing pairs.
PosePairs MatchByFrame(const Trajectory& gt, const Trajectory& pred);

// Pairs poses by timestamp; both trajectories need timestamps. Throws InputError naming the
// prediction, with the two time ranges, when nothing associates.
PosePairs MatchByTime(const Trajectory& gt, const Trajectory& pred, AssociationMethod method,
                      double max_diff_s, double pred_offset_s);

}  // namespace idvo::evaluate
