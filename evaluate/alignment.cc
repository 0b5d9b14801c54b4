#include "evaluate/alignment.h"

#include "common/error.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cassert>

namespace idvo::evaluate {

Alignment ParseAlignmentName(const std::string& name) {
  return ParseEnumName<Alignment>(name, "alignment", {{Alignment::kYaw, "posyaw"}});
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

Similarity YawAlignment(const std::vector<Eigen::Vector3d>& src,
                        const std::vector<Eigen::Vector3d>& dst, const Eigen::Vector3d& axis) {
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_dst = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    mean_src += src[i];
    mean_dst += dst[i];
  }
  mean_src /= static_cast<double>(src.size());
  mean_dst /= static_cast<double>(dst.size());
  // |R x - y|^2 = |R x_p - y_p|^2 + (x_a - y_a)^2 for the components in the plane and along
  // the axis; the planar part is smallest at the angle of sum(x_p . y_p), sum(a . x_p x y_p).
  double dot = 0.0, cross = 0.0;
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3d x = src[i] - mean_src, y = dst[i] - mean_dst;
    const Eigen::Vector3d xp = x - x.dot(axis) * axis, yp = y - y.dot(axis) * axis;
    dot += xp.dot(yp);
    cross += axis.dot(xp.cross(yp));
  }
  Similarity result;
  result.rotation = Eigen::AngleAxisd(std::atan2(cross, dot), axis).toRotationMatrix();
  result.translation = mean_dst - result.rotation * mean_src;
  return result;
}

std::string AlignOptionsText(Alignment alignment, const AlignOptions& options) {
  std::string text = EnumName(alignment);
  if (alignment == Alignment::kYaw)
    text += std::string(" (about ") + EnumName(options.up_axis) + ")";
  if (alignment != Alignment::kNone && options.first_n > 0)
    text += " fitted on the first " + std::to_string(options.first_n) + " pairs";
  return text;
}

Similarity FitAlignment(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                        Alignment alignment, const AlignOptions& options) {
  if (alignment == Alignment::kNone) return Similarity{};
  const size_t n = options.first_n > 0 ? std::min(options.first_n, ref.size()) : ref.size();
  if (ref.size() != est.size() || n < 3) {
    throw InputError("alignment " + AlignOptionsText(alignment, options) +
                     " needs at least 3 paired poses, found " +
                     std::to_string(std::min(n, est.size())));
  }
  std::vector<Eigen::Vector3d> src(n);
  std::vector<Eigen::Vector3d> dst(n);
  for (size_t i = 0; i < n; ++i) {
    src[i] = est[i].topRightCorner<3, 1>();
    dst[i] = ref[i].topRightCorner<3, 1>();
  }
  if (alignment == Alignment::kYaw) {
    return YawAlignment(src, dst, Eigen::Vector3d::Unit(static_cast<int>(options.up_axis)));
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
