#include "common/geometry.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace idvo {

Pose InverseRigid(const Pose& pose) {
  Pose inverse = Pose::Identity();
  const Eigen::Matrix3d rotation_t = pose.topLeftCorner<3, 3>().transpose();
  inverse.topLeftCorner<3, 3>() = rotation_t;
  inverse.topRightCorner<3, 1>() = -rotation_t * pose.topRightCorner<3, 1>();
  return inverse;
}

Pose MakePose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  pose.topRightCorner<3, 1>() = translation;
  return pose;
}

double OrthonormalityError(const Eigen::Matrix3d& rotation) {
  return (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& matrix) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& rotation) {
  // Eigen's matrix-to-quaternion conversion picks the largest of trace and diagonal (as
  // SciPy does), then the quaternion is normalised: this orthonormalises the input.
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // the short way round: angle in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-300) return Eigen::Vector3d::Zero();
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return v * (angle / sin_half);
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

Eigen::Matrix3d RotationFromQuaternion(double qx, double qy, double qz, double qw) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace idvo
