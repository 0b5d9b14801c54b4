#include "evaluate/association.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace idvo::evaluate {

AssociationMethod ParseAssociationName(const std::string& name) {
  return ParseEnumName<AssociationMethod>(name, "association");
}

namespace {

// Index of the stamp in `sorted` nearest to `value`; ties go to the earlier stamp (numpy's
// argmin returns the first minimum).
size_t Nearest(const std::vector<double>& sorted, double value) {
  const auto it = std::lower_bound(sorted.begin(), sorted.end(), value);
  if (it == sorted.begin()) return 0;
  if (it == sorted.end()) return sorted.size() - 1;
  const size_t hi = static_cast<size_t>(it - sorted.begin());
  const size_t lo = hi - 1;
  return std::abs(sorted[hi] - value) < std::abs(sorted[lo] - value) ? hi : lo;
}

std::vector<IndexPair> EvoNearest(const std::vector<double>& ref, const std::vector<double>& est,
                                  double max_diff, double offset) {
  std::vector<IndexPair> pairs;
  const bool est_longer = est.size() > ref.size();
  if (est_longer) {
    // The reference is the short side: each reference stamp looks into the shifted estimate.
    std::vector<double> shifted(est);
    for (double& t : shifted) t += offset;
    for (size_t i = 0; i < ref.size(); ++i) {
      const size_t j = Nearest(shifted, ref[i]);
      if (std::abs(shifted[j] - ref[i]) <= max_diff) pairs.push_back({i, j});
    }
  } else {
    // evo shifts the long side by -offset, which is the same pairing.
    std::vector<double> shifted(ref);
    for (double& t : shifted) t += -offset;
    for (size_t j = 0; j < est.size(); ++j) {
      const size_t i = Nearest(shifted, est[j]);
      if (std::abs(shifted[i] - est[j]) <= max_diff) pairs.push_back({i, j});
    }
  }
  return pairs;
}

std::vector<IndexPair> TumGreedy(const std::vector<double>& ref, const std::vector<double>& est,
                                 double max_diff, double offset) {
  // Candidates |a - (b + offset)| < max_diff, found with a sliding window over sorted stamps.
  std::vector<std::tuple<double, size_t, size_t>> candidates;
  size_t start = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    while (start < est.size() && est[start] + offset <= ref[i] - max_diff) ++start;
    for (size_t j = start; j < est.size() && est[j] + offset < ref[i] + max_diff; ++j) {
      const double diff = std::abs(ref[i] - (est[j] + offset));
      if (diff < max_diff) candidates.emplace_back(diff, i, j);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> ref_used(ref.size(), false);
  std::vector<bool> est_used(est.size(), false);
  std::vector<IndexPair> pairs;
  for (const auto& [diff, i, j] : candidates) {
    if (ref_used[i] || est_used[j]) continue;
    ref_used[i] = est_used[j] = true;
    pairs.push_back({i, j});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const IndexPair& a, const IndexPair& b) { return a.ref < b.ref; });
  return pairs;
}

}  // namespace

std::vector<IndexPair> AssociateTimestamps(const std::vector<double>& ref,
                                           const std::vector<double>& est, double max_diff_s,
                                           double est_offset_s, AssociationMethod method) {
  if (ref.empty() || est.empty()) return {};
  return method == AssociationMethod::kEvoNearest ? EvoNearest(ref, est, max_diff_s, est_offset_s)
                                                  : TumGreedy(ref, est, max_diff_s, est_offset_s);
}

PosePairs MatchByFrame(const Trajectory& gt, const Trajectory& pred) {
  PosePairs pairs;
  pairs.method = "frame-index";
  const size_t most = std::min(gt.size(), pred.size());
  pairs.gt.reserve(most);
  pairs.pred.reserve(most);
  pairs.frame_ids.reserve(most);
  pairs.gt_index.reserve(most);
  if (!gt.timestamps_s.empty()) pairs.timestamps_s.reserve(most);
  size_t j = 0;
  for (size_t i = 0; i < gt.size(); ++i) {
    while (j < pred.size() && pred.frame_ids[j] < gt.frame_ids[i]) ++j;
    if (j == pred.size()) break;
    if (pred.frame_ids[j] != gt.frame_ids[i]) continue;
    pairs.gt.push_back(gt.world_from_cam[i]);
    pairs.pred.push_back(pred.world_from_cam[j]);
    pairs.frame_ids.push_back(gt.frame_ids[i]);
    pairs.gt_index.push_back(i);
    if (!gt.timestamps_s.empty()) pairs.timestamps_s.push_back(gt.timestamps_s[i]);
  }
  if (pairs.size() == 0) {
    throw InputError(pred.path, 0,
                     "no frame index in common with the ground truth " + gt.path + " (frames " +
                         std::to_string(pred.frame_ids.front()) + "-" +
                         std::to_string(pred.frame_ids.back()) + " against " +
                         std::to_string(gt.frame_ids.front()) + "-" +
                         std::to_string(gt.frame_ids.back()) + ")");
  }
  return pairs;
}

PosePairs MatchByTime(const Trajectory& gt, const Trajectory& pred, AssociationMethod method,
                      double max_diff_s, double pred_offset_s) {
  if (gt.timestamps_s.empty()) {
    throw InputError(gt.path, 0,
                     "has no timestamps, so a TUM prediction cannot be associated with it "
                     "(give --times for a KITTI ground truth)");
  }
  if (pred.timestamps_s.empty()) {
    throw InputError(pred.path, 0, "has no timestamps to associate with the ground truth");
  }
  const auto index_pairs =
      AssociateTimestamps(gt.timestamps_s, pred.timestamps_s, max_diff_s, pred_offset_s, method);
  if (index_pairs.empty()) {
    char message[512];
    std::snprintf(message, sizeof(message),
                  "no timestamp associates with the ground truth %s within %g s (prediction "
                  "stamps %.6f-%.6f s, ground truth %.6f-%.6f s)",
                  gt.path.c_str(), max_diff_s, pred.timestamps_s.front() + pred_offset_s,
                  pred.timestamps_s.back() + pred_offset_s, gt.timestamps_s.front(),
                  gt.timestamps_s.back());
    throw InputError(pred.path, 0, message);
  }
  PosePairs pairs;
  pairs.method = EnumName(method);
  for (const IndexPair& p : index_pairs) {
    pairs.gt.push_back(gt.world_from_cam[p.ref]);
    pairs.pred.push_back(pred.world_from_cam[p.est]);
    pairs.frame_ids.push_back(gt.frame_ids[p.ref]);
    pairs.gt_index.push_back(p.ref);
    pairs.timestamps_s.push_back(gt.timestamps_s[p.ref]);
  }
  return pairs;
}

}  // namespace idvo::evaluate
