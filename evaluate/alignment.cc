#include "evaluate/alignment.h"

#include "common/error.h"

#include <Eigen/SVD>

#include <cassert>

namespace idvo::evaluate {

std::string AlignmentName(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return "none";
    case Alignment::kSe3:
      return "se3";
    case Alignment::kSim3:
      return "sim3";
    case Alignment::kScale:
      return "scale";
  }
  return "?";
}

Alignment ParseAlignmentName(const std::string& name) {
  if (name == "none") return Alignment::kNone;
  if (name == "se3") return Alignment::kSe3;
  if (name == "sim3") return Alignment::kSim3;
  if (name == "scale") return Alignment::kScale;
  throw InputError("unknown alignment \"" + name + "\" (expected none, se3, sim3 or scale)");
}

Similarity Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                   bool with_scale) {
  assert(src.size() == dst.size() && src.size() >= 2);
  const double n = static_cast<double>(src.size());
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_dst = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    mean_src += src[i];
    mean_dst += dst[i];
  }
  mean_src /= n;
  mean_dst /= n;
  double var_src = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3d a = src[i] - mean_src;
    const Eigen::Vector3d b = dst[i] - mean_dst;
    var_src += a.squaredNorm();
    covariance += b * a.transpose();
  }
  var_src /= n;
  covariance /= n;

  Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;

  Similarity result;
  result.rotation = svd.matrixU() * s * svd.matrixV().transpose();
  result.scale =
      with_scale && var_src > 0.0 ? (svd.singularValues().asDiagonal() * s).trace() / var_src : 1.0;
  result.translation = mean_dst - result.scale * result.rotation * mean_src;
  return result;
}

Similarity FitAlignment(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                        Alignment alignment) {
  if (alignment == Alignment::kNone) return Similarity{};
  if (ref.size() != est.size() || ref.size() < 3) {
    throw InputError("alignment " + AlignmentName(alignment) + " needs at least 3 paired poses, " +
                     "found " + std::to_string(std::min(ref.size(), est.size())));
  }
  std::vector<Eigen::Vector3d> src(est.size());
  std::vector<Eigen::Vector3d> dst(ref.size());
  for (size_t i = 0; i < est.size(); ++i) {
    src[i] = est[i].topRightCorner<3, 1>();
    dst[i] = ref[i].topRightCorner<3, 1>();
  }
  Similarity fit = Umeyama(src, dst, alignment != Alignment::kSe3);
  if (alignment == Alignment::kScale) {
    Similarity scale_only;
    scale_only.scale = fit.scale;
    return scale_only;
  }
  return fit;
}

std::vector<Pose> ApplySimilarity(const Similarity& transform, const std::vector<Pose>& poses) {
  std::vector<Pose> out(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    out[i] = Pose::Identity();
    out[i].topLeftCorner<3, 3>() = transform.rotation * poses[i].topLeftCorner<3, 3>();
    out[i].topRightCorner<3, 1>() = transform * Eigen::Vector3d(poses[i].topRightCorner<3, 1>());
  }
  return out;
}

}  // namespace idvo::evaluate
