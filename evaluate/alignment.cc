#include "evaluate/alignment.h"

#include "common/error.h"

#include <Eigen/Geometry>

#include <cassert>

namespace idvo::evaluate {

Alignment ParseAlignmentName(const std::string& name) {
  return ParseEnumName<Alignment>(name, "alignment");
}

Similarity Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                   bool with_scale) {
  assert(src.size() == dst.size() && src.size() >= 2);
  const auto n = static_cast<Eigen::Index>(src.size());
  Eigen::Matrix3Xd from(3, n), to(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    from.col(i) = src[static_cast<size_t>(i)];
    to.col(i) = dst[static_cast<size_t>(i)];
  }
  // Eigen's Umeyama (1991), as evo's; a scale needs source points that are not all one.
  const bool scaled = with_scale && (from.colwise() - from.rowwise().mean()).squaredNorm() > 0.0;
  const Eigen::Matrix4d fit = Eigen::umeyama(from, to, scaled);
  Similarity result;
  result.scale = scaled ? fit.topLeftCorner<3, 3>().col(0).norm() : 1.0;
  result.rotation = fit.topLeftCorner<3, 3>() / result.scale;
  result.translation = fit.topRightCorner<3, 1>();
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
