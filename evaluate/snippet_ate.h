#pragma once

#include "common/enum_names.h"
#include "evaluate/association.h"
#include "evaluate/trajectory.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::evaluate {

// The SfMLearner snippet ATE (protocols §2; the paper's Tables 1-2).
//
// For one window: translate the prediction so its first position equals the ground truth's,
// fit one scale s = sum(gt . pred) / sum(pred . pred) over all positions (the first
// included), and return sqrt(sum_i |s pred_i - gt_i|^2) / n, divided by n outside the root
// (not an RMSE). `scale`, when given, receives s. Preconditions: equal sizes, n >= 1.
double SnippetAte(const std::vector<Eigen::Vector3d>& gt, const std::vector<Eigen::Vector3d>& pred,
                  double* scale = nullptr);

// What the windows of a snippet ATE were cut from: both full trajectories, snippet files
// against the ground truth's trajectory, or snippets on both sides; "mixed" when pooled
// sequences differ.
IDVO_ENUM(SnippetAteSource, (kFullTrajectory, "full-trajectory"),
          (kSnippetsVsTrajectory, "snippets-vs-trajectory"),
          (kSnippetsVsSnippets, "snippets-vs-snippets"), (kMixed, "mixed"));

struct SnippetWindow {
  int64_t first_frame = 0;
  double ate = 0.0;
  double scale = 1.0;  // the fitted s
};

struct SnippetAteResult {
  int window = 5;                      // frames per window
  std::vector<SnippetWindow> windows;  // in frame order
  size_t skipped = 0;                  // windows with a frame missing (or unmatched snippets)
  double mean = 0.0;                   // NaN when no window
  double std = 0.0;                    // population standard deviation (ddof 0)
  SnippetAteSource source = SnippetAteSource::kFullTrajectory;
};

// Fills mean and std from `windows`.
void Summarize(SnippetAteResult* result);

// Windows cut from paired full trajectories: every run of `window` consecutive frame ids
// (f, f+1, ..., f+window-1) among the ground truth's `gt_frame_ids` (strictly increasing);
// windows with a frame missing from the prediction are skipped and counted. Both
// trajectories are expressed in the window's first frame (inv(T_first) * T_i) first.
SnippetAteResult SnippetAteFromPairs(const PosePairs& pairs,
                                     const std::vector<int64_t>& gt_frame_ids, int window);

// SfMLearner snippet files scored against a full ground-truth trajectory: line k of the
// snippet named f is frame f + k; the ground truth window is expressed in frame f. Snippets
// whose frames the ground truth lacks are skipped. Only the first `window` lines are used.
SnippetAteResult SnippetAteFromSnippets(const Trajectory& gt, const SnippetSet& pred, int window);

// Both sides as SfMLearner snippet folders, exactly as its `eval_pose.py`: snippet files of
// the same name are paired, their lines associated by timestamp (TUM greedy, < max_diff),
// snippets with fewer than 2 matches or without a ground-truth file skipped, and the error
// divided by the number of matches.
SnippetAteResult SnippetAteSnippetsVsSnippets(const SnippetSet& gt, const SnippetSet& pred,
                                              double max_diff_s);

}  // namespace idvo::evaluate
