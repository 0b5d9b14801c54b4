#include "evaluate/kitti_odometry.h"

#include "common/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace idvo::evaluate {
namespace {

// Real = double: the protocol in double precision. Real = float: the devkit's arithmetic
// exactly (float distances, errors and sums over double matrices).
template <typename Real>
std::vector<Real> TrajectoryDistances(const std::vector<Pose>& poses) {
  std::vector<Real> dist(poses.size(), Real(0));
  for (size_t i = 1; i < poses.size(); ++i) {
    const Real dx = static_cast<Real>(poses[i - 1](0, 3) - poses[i](0, 3));
    const Real dy = static_cast<Real>(poses[i - 1](1, 3) - poses[i](1, 3));
    const Real dz = static_cast<Real>(poses[i - 1](2, 3) - poses[i](2, 3));
    dist[i] = dist[i - 1] + std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return dist;
}

template <typename Real>
Real RotationError(const Pose& error) {
  const Real a = static_cast<Real>(error(0, 0));
  const Real b = static_cast<Real>(error(1, 1));
  const Real c = static_cast<Real>(error(2, 2));
  const Real d = static_cast<Real>(0.5 * (a + b + c - 1.0));
  return std::acos(std::max(std::min(d, Real(1)), Real(-1)));
}

template <typename Real>
Real TranslationError(const Pose& error) {
  const Real dx = static_cast<Real>(error(0, 3));
  const Real dy = static_cast<Real>(error(1, 3));
  const Real dz = static_cast<Real>(error(2, 3));
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

template <typename Real>
std::vector<KittiSegment> Segments(const std::vector<Pose>& gt, const PosePairs& pairs,
                                   const KittiOptions& options, size_t* skipped) {
  std::vector<const Pose*> pred_of_gt(gt.size(), nullptr);
  std::vector<int64_t> id_of_gt(gt.size(), -1);
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (pred_of_gt[pairs.gt_index[k]] == nullptr) {
      pred_of_gt[pairs.gt_index[k]] = &pairs.pred[k];
      id_of_gt[pairs.gt_index[k]] = pairs.frame_ids[k];
    }
  }
  const std::vector<Real> dist = TrajectoryDistances<Real>(gt);
  std::vector<KittiSegment> segments;
  const size_t step = static_cast<size_t>(options.step_frames);
  segments.reserve((gt.size() / step + 1) * options.lengths_m.size());
  for (size_t first = 0; first < gt.size(); first += step) {
    for (double length : options.lengths_m) {
      const Real len = static_cast<Real>(length);
      size_t last = gt.size();
      for (size_t i = first; i < dist.size(); ++i) {
        if (dist[i] > dist[first] + len) {
          last = i;
          break;
        }
      }
      if (last == gt.size()) continue;  // sequence not long enough
      if (pred_of_gt[first] == nullptr || pred_of_gt[last] == nullptr) {
        ++*skipped;
        continue;
      }
      const Pose delta_gt = gt[first].inverse() * gt[last];
      const Pose delta_pred = pred_of_gt[first]->inverse() * *pred_of_gt[last];
      const Pose error = delta_pred.inverse() * delta_gt;
      const Real r_err = RotationError<Real>(error);
      const Real t_err = TranslationError<Real>(error);
      const Real num_frames = static_cast<Real>(last - first + 1);
      const Real speed = static_cast<Real>(len / (options.frame_period_s * num_frames));
      KittiSegment segment;
      segment.first_frame = id_of_gt[first];
      segment.last_frame = id_of_gt[last];
      segment.length_m = static_cast<double>(len);
      segment.t_err = static_cast<double>(t_err / len);
      segment.r_err = static_cast<double>(r_err / len);
      segment.speed_mps = static_cast<double>(speed);
      segments.push_back(segment);
    }
  }
  return segments;
}

template <typename Real>
KittiBin MakeBin(const std::vector<KittiSegment>& segments, double key, bool by_speed) {
  Real t_sum = 0;
  Real r_sum = 0;
  Real num = 0;
  for (const KittiSegment& s : segments) {
    const bool in_bin =
        by_speed ? std::abs(static_cast<Real>(s.speed_mps) - static_cast<Real>(key)) < 2.0
                 : std::abs(static_cast<Real>(s.length_m) - static_cast<Real>(key)) < 1.0;
    if (!in_bin) continue;
    t_sum += static_cast<Real>(s.t_err);
    r_sum += static_cast<Real>(s.r_err);
    num += 1;
  }
  KittiBin bin;
  bin.key = key;
  bin.segments = static_cast<size_t>(num);
  if (bin.segments > 0) {
    bin.t_rel_pct = static_cast<double>(t_sum / num) * 100.0;
    bin.r_rel_deg_per_100m = static_cast<double>(r_sum / num) * kRadToDeg * 100.0;
  }
  return bin;
}

template <typename Real>
KittiResult Summarize(std::vector<KittiSegment> segments, size_t skipped,
                      const KittiOptions& options) {
  KittiResult result;
  result.skipped = skipped;
  Real t_sum = 0;
  Real r_sum = 0;
  for (const KittiSegment& s : segments) {
    t_sum += static_cast<Real>(s.t_err);
    r_sum += static_cast<Real>(s.r_err);
  }
  if (segments.empty()) {
    result.t_rel_pct = result.r_rel_deg_per_100m = std::numeric_limits<double>::quiet_NaN();
  } else {
    const Real num = static_cast<Real>(segments.size());
    result.t_rel_pct = static_cast<double>(t_sum / num) * 100.0;
    result.r_rel_deg_per_100m = static_cast<double>(r_sum / num) * kRadToDeg * 100.0;
  }
  for (double length : options.lengths_m) {
    KittiBin bin = MakeBin<Real>(segments, length, false);
    if (bin.segments > 0) result.by_length.push_back(bin);
  }
  for (int centre = 2; centre < 25; centre += 2) {
    KittiBin bin = MakeBin<Real>(segments, centre, true);
    if (bin.segments > 0) result.by_speed.push_back(bin);
  }
  result.segments = std::move(segments);
  return result;
}

}  // namespace

std::vector<KittiSegment> KittiSegments(const std::vector<Pose>& gt, const PosePairs& pairs,
                                        const KittiOptions& options, size_t* skipped) {
  return options.precision == KittiPrecision::kFloat32
             ? Segments<float>(gt, pairs, options, skipped)
             : Segments<double>(gt, pairs, options, skipped);
}

KittiResult SummarizeKitti(std::vector<KittiSegment> segments, size_t skipped,
                           const KittiOptions& options) {
  return options.precision == KittiPrecision::kFloat32
             ? Summarize<float>(std::move(segments), skipped, options)
             : Summarize<double>(std::move(segments), skipped, options);
}

}  // namespace idvo::evaluate
