#include "evaluate/ape_rpe.h"

#include "common/error.h"
#include "common/text_parse.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace idvo::evaluate {

ApeResult ComputeApe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                     Alignment alignment, const AlignOptions& options) {
  assert(ref.size() == est.size());
  ApeResult result;
  result.alignment = alignment;
  result.align_options = options;
  result.transform = FitAlignment(ref, est, alignment, options);
  const Similarity& s = result.transform;
  result.translation_m.resize(ref.size());
  result.rotation_deg.resize(ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    // Each pose aligned as ApplySimilarity aligns it, one at a time (not kept: 128 bytes a
    // pose, and memory is page faults).
    const Eigen::Vector3d position = s * Eigen::Vector3d(est[i].topRightCorner<3, 1>());
    const Eigen::Matrix3d rotation = s.rotation * est[i].topLeftCorner<3, 3>();
    result.translation_m[i] = (position - ref[i].topRightCorner<3, 1>()).norm();
    const Eigen::Matrix3d error = ref[i].topLeftCorner<3, 3>().transpose() * rotation;
    result.rotation_deg[i] = RotationAngle(error) * kRadToDeg;
  }
  result.translation_stats = ComputeErrorStats(result.translation_m);
  result.rotation_stats = ComputeErrorStats(result.rotation_deg);
  return result;
}

DeltaUnit ParseDeltaUnitName(const std::string& name) {
  return ParseEnumName<DeltaUnit>(name, "delta unit");
}

std::vector<std::pair<size_t, size_t>> RpePairs(const std::vector<Pose>& poses,
                                                const RpeOptions& options) {
  std::vector<std::pair<size_t, size_t>> pairs;
  if (options.unit == DeltaUnit::kFrames) {
    const size_t d = static_cast<size_t>(options.delta);
    pairs.reserve(options.all_pairs ? poses.size() : poses.size() / std::max<size_t>(d, 1) + 1);
    if (options.all_pairs) {
      for (size_t i = 0; i + d < poses.size(); ++i) pairs.emplace_back(i, i + d);
    } else {
      for (size_t i = 0; i + d < poses.size(); i += d) pairs.emplace_back(i, i + d);
    }
    return pairs;
  }
  std::vector<size_t> ids;
  double path = 0.0;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (i > 0)
      path += (poses[i].topRightCorner<3, 1>() - poses[i - 1].topRightCorner<3, 1>()).norm();
    if (path >= options.delta) {
      ids.push_back(i);
      path = 0.0;
    }
  }
  for (size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

RpeResult ComputeRpe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                     const RpeOptions& options) {
  assert(ref.size() == est.size());
  RpeResult result;
  result.options = options;
  result.pairs = RpePairs(options.path == RpePath::kReference ? ref : est, options);
  if (result.pairs.empty()) {
    throw InputError("RPE: delta " + FormatNumber(options.delta) + " " + EnumName(options.unit) +
                     " produced no pose pair among " + std::to_string(ref.size()) +
                     " poses (try a smaller --delta)");
  }
  result.translation_m.reserve(result.pairs.size());
  result.rotation_deg.reserve(result.pairs.size());
  for (const auto& [i, j] : result.pairs) {
    const Pose ref_rel = InverseRigid(ref[i]) * ref[j];
    const Pose est_rel = InverseRigid(est[i]) * est[j];
    const Pose error = InverseRigid(ref_rel) * est_rel;
    result.translation_m.push_back(error.topRightCorner<3, 1>().norm());
    result.rotation_deg.push_back(RotationAngle(error.topLeftCorner<3, 3>()) * kRadToDeg);
  }
  result.translation_stats = ComputeErrorStats(result.translation_m);
  result.rotation_stats = ComputeErrorStats(result.rotation_deg);
  return result;
}

}  // namespace idvo::evaluate
