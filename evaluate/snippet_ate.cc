#include "evaluate/snippet_ate.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <unordered_map>

namespace idvo::evaluate {

double SnippetAte(const std::vector<Eigen::Vector3d>& gt, const std::vector<Eigen::Vector3d>& pred,
                  double* scale) {
  assert(gt.size() == pred.size() && !gt.empty());
  const Eigen::Vector3d offset = gt.front() - pred.front();
  double dot = 0.0;
  double norm = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Vector3d p = pred[i] + offset;
    dot += gt[i].dot(p);
    norm += p.squaredNorm();
  }
  // An all-zero prediction has no scale to fit; SfMLearner would divide by zero (NaN). The
  // error of predicting "no motion" is then |gt|, which is what s = 0 gives.
  const double s = norm > 0.0 ? dot / norm : 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < gt.size(); ++i) {
    sum += (s * (pred[i] + offset) - gt[i]).squaredNorm();
  }
  if (scale != nullptr) *scale = s;
  return std::sqrt(sum) / static_cast<double>(gt.size());
}

void Summarize(SnippetAteResult* result) {
  std::vector<double> values;
  values.reserve(result->windows.size());
  for (const auto& w : result->windows) values.push_back(w.ate);
  double sum = 0.0;
  for (double v : values) sum += v;
  if (values.empty()) {
    result->mean = result->std = std::nan("");
    return;
  }
  const double mean = sum / static_cast<double>(values.size());
  double var = 0.0;
  for (double v : values) var += (v - mean) * (v - mean);
  result->mean = mean;
  result->std = std::sqrt(var / static_cast<double>(values.size()));
}

namespace {

// inv(T_first) * T_i with a general matrix inverse, as numpy's `inv` in the SfMLearner and
// kitti-odom-eval scripts (a transpose differs at ~1e-7 for 7-digit rotations).
std::vector<Eigen::Vector3d> PositionsInFirstFrame(const std::vector<const Pose*>& poses) {
  const Pose first_inv = poses.front()->inverse();
  std::vector<Eigen::Vector3d> out(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    out[i] = (first_inv * *poses[i]).topRightCorner<3, 1>();
  }
  return out;
}

}  // namespace

SnippetAteResult SnippetAteFromPairs(const PosePairs& pairs,
                                     const std::vector<int64_t>& gt_frame_ids, int window) {
  SnippetAteResult result;
  result.window = window;
  result.source = SnippetAteSource::kFullTrajectory;
  const size_t w = static_cast<size_t>(window);
  // Pair index by frame id (the first pair when an association used a frame twice), sorted
  // for binary search: a flat vector, not a hash map of 4541 nodes.
  std::vector<std::pair<int64_t, size_t>> pair_of_frame(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) pair_of_frame[k] = {pairs.frame_ids[k], k};
  std::stable_sort(pair_of_frame.begin(), pair_of_frame.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  pair_of_frame.erase(std::unique(pair_of_frame.begin(), pair_of_frame.end(),
                                  [](const auto& a, const auto& b) { return a.first == b.first; }),
                      pair_of_frame.end());
  const auto find_pair = [&pair_of_frame](int64_t frame) {
    const auto it = std::lower_bound(
        pair_of_frame.begin(), pair_of_frame.end(), frame,
        [](const std::pair<int64_t, size_t>& p, int64_t f) { return p.first < f; });
    return it != pair_of_frame.end() && it->first == frame ? it : pair_of_frame.end();
  };
  result.windows.reserve(gt_frame_ids.size());
  std::vector<const Pose*> gt_window(w);
  std::vector<const Pose*> pred_window(w);
  // A window is w consecutive ground-truth frame ids; ids increase strictly, so frames
  // k..k+w-1 are consecutive exactly when the last one is id(k) + w - 1.
  for (size_t k = 0; k + w <= gt_frame_ids.size(); ++k) {
    const int64_t start = gt_frame_ids[k];
    if (gt_frame_ids[k + w - 1] != start + static_cast<int64_t>(w) - 1) continue;
    bool complete = true;
    for (size_t i = 0; i < w; ++i) {
      const auto it = find_pair(start + static_cast<int64_t>(i));
      if (it == pair_of_frame.end()) {
        complete = false;
        break;
      }
      gt_window[i] = &pairs.gt[it->second];
      pred_window[i] = &pairs.pred[it->second];
    }
    if (!complete) {
      ++result.skipped;
      continue;
    }
    SnippetWindow item;
    item.first_frame = start;
    item.ate = SnippetAte(PositionsInFirstFrame(gt_window), PositionsInFirstFrame(pred_window),
                          &item.scale);
    result.windows.push_back(item);
  }
  Summarize(&result);
  return result;
}

SnippetAteResult SnippetAteFromSnippets(const Trajectory& gt, const SnippetSet& pred, int window) {
  SnippetAteResult result;
  result.window = window;
  result.source = SnippetAteSource::kSnippetsVsTrajectory;
  std::unordered_map<int64_t, size_t> gt_of_frame;
  for (size_t i = 0; i < gt.size(); ++i) gt_of_frame.emplace(gt.frame_ids[i], i);
  const size_t w = static_cast<size_t>(window);
  std::vector<const Pose*> gt_window(w);
  for (const Snippet& snippet : pred.snippets) {
    bool complete = snippet.first_from_cam.size() >= w;
    for (size_t i = 0; i < w && complete; ++i) {
      const auto it = gt_of_frame.find(snippet.first_frame + static_cast<int64_t>(i));
      if (it == gt_of_frame.end()) {
        complete = false;
      } else {
        gt_window[i] = &gt.world_from_cam[it->second];
      }
    }
    if (!complete) {
      ++result.skipped;
      continue;
    }
    std::vector<Eigen::Vector3d> pred_positions(w);
    for (size_t i = 0; i < w; ++i)
      pred_positions[i] = snippet.first_from_cam[i].topRightCorner<3, 1>();
    SnippetWindow item;
    item.first_frame = snippet.first_frame;
    item.ate = SnippetAte(PositionsInFirstFrame(gt_window), pred_positions, &item.scale);
    result.windows.push_back(item);
  }
  Summarize(&result);
  return result;
}

SnippetAteResult SnippetAteSnippetsVsSnippets(const SnippetSet& gt, const SnippetSet& pred,
                                              double max_diff_s) {
  SnippetAteResult result;
  result.source = SnippetAteSource::kSnippetsVsSnippets;
  result.window =
      pred.snippets.empty() ? 0 : static_cast<int>(pred.snippets.front().first_from_cam.size());
  std::map<int64_t, const Snippet*> gt_by_frame;
  for (const Snippet& s : gt.snippets) gt_by_frame.emplace(s.first_frame, &s);
  for (const Snippet& snippet : pred.snippets) {
    const auto it = gt_by_frame.find(snippet.first_frame);
    if (it == gt_by_frame.end()) {
      ++result.skipped;
      continue;
    }
    const Snippet& truth = *it->second;
    const auto matches = AssociateTimestamps(truth.timestamps_s, snippet.timestamps_s, max_diff_s,
                                             0.0, AssociationMethod::kTumGreedy);
    if (matches.size() < 2) {
      ++result.skipped;
      continue;
    }
    std::vector<Eigen::Vector3d> gt_positions;
    std::vector<Eigen::Vector3d> pred_positions;
    for (const IndexPair& m : matches) {
      gt_positions.push_back(truth.first_from_cam[m.ref].topRightCorner<3, 1>());
      pred_positions.push_back(snippet.first_from_cam[m.est].topRightCorner<3, 1>());
    }
    SnippetWindow item;
    item.first_frame = snippet.first_frame;
    item.ate = SnippetAte(gt_positions, pred_positions, &item.scale);
    result.windows.push_back(item);
  }
  Summarize(&result);
  return result;
}

}  // namespace idvo::evaluate
