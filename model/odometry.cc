#include "model/odometry.h"

#include "common/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

namespace idvo::model {

Pose PoseFromVector(const PoseVector& v) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  return MakePose(r, Eigen::Vector3d(v[0], v[1], v[2]));
}

PoseVector VectorFromPose(const Pose& pose) {
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  // R = Rx Ry Rz: r02 = sin(ry); r12 = -sin(rx) cos(ry), r22 = cos(rx) cos(ry);
  // r01 = -cos(ry) sin(rz), r00 = cos(ry) cos(rz).
  const double ry = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  const double rx = std::atan2(-r(1, 2), r(2, 2));
  const double rz = std::atan2(-r(0, 1), r(0, 0));
  return {pose(0, 3), pose(1, 3), pose(2, 3), rx, ry, rz};
}

std::vector<Pose> WindowTrajectory(PoseNetMode pose_net, const std::vector<PoseVector>& outputs) {
  const size_t frames = outputs.size() + 1;
  std::vector<Pose> first_from_cam(frames, Pose::Identity());
  if (pose_net == PoseNetMode::kSfmLearner) {
    const size_t target = frames / 2;
    std::vector<Pose> target_from_cam(frames, Pose::Identity());
    size_t next = 0;
    for (size_t i = 0; i < frames; ++i) {
      if (i == target) continue;
      target_from_cam[i] = InverseRigid(PoseFromVector(outputs[next++]));
    }
    const Pose first_from_target = InverseRigid(target_from_cam[0]);
    for (size_t i = 0; i < frames; ++i) first_from_cam[i] = first_from_target * target_from_cam[i];
  } else {
    for (size_t k = 0; k + 1 < frames; ++k)
      first_from_cam[k + 1] = first_from_cam[k] * PoseFromVector(outputs[k]);
  }
  return first_from_cam;
}

namespace {

// The consecutive motions (prev_from_curr) of the shots' ground truth; InputError naming the
// store, the first shot without poses and `what` needs them.
std::vector<Pose> TrueSteps(const dataset::SnippetStore& store, const std::vector<uint32_t>& shots,
                            const std::string& what) {
  std::vector<Pose> steps;
  for (uint32_t s : shots) {
    const dataset::ShotInfo& shot = store.shots().at(s);
    if (shot.poses.empty())
      throw InputError(store.path(), 0,
                       "shot " + shot.name + " has no ground-truth poses (" + what + ")");
    for (size_t i = 0; i + 1 < shot.poses.size(); ++i)
      steps.push_back(InverseRigid(shot.poses[i]) * shot.poses[i + 1]);
  }
  return steps;
}

}  // namespace

Pose MeanRelativeMotion(const dataset::SnippetStore& store, const std::vector<uint32_t>& shots) {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  size_t count = 0;
  for (const Pose& step : TrueSteps(store, shots, "the mean-odometry baseline needs them")) {
    translation += step.topRightCorner<3, 1>();
    rotation += RotationLog(step.topLeftCorner<3, 3>());
    ++count;
  }
  if (count == 0) throw InputError(store.path(), 0, "has no pair of consecutive frames");
  translation /= static_cast<double>(count);
  rotation /= static_cast<double>(count);
  const double angle = rotation.norm();
  const Eigen::Matrix3d r = angle > 0
                                ? Eigen::AngleAxisd(angle, rotation / angle).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
  return MakePose(r, translation);
}

LateralFit FitVehicleLateral(const std::vector<double>& lateral, const std::vector<double>& yaw) {
  LateralFit out;
  const size_t n = std::min(lateral.size(), yaw.size());
  std::vector<bool> kept(n, true);
  for (int pass = 0; pass < 3; ++pass) {
    double num = 0.0, den = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (!kept[i]) continue;
      num += yaw[i] * lateral[i];
      den += yaw[i] * yaw[i];
    }
    if (!(den > 0.0)) return out;
    out.k = num / den;
    if (pass == 2) break;
    // 1.4826 x the median absolute residual: the standard deviation of a normal's bulk.
    std::vector<double> residual;
    for (size_t i = 0; i < n; ++i)
      if (kept[i]) residual.push_back(std::abs(lateral[i] - out.k * yaw[i]));
    const auto middle = residual.begin() + static_cast<std::ptrdiff_t>(residual.size() / 2);
    std::nth_element(residual.begin(), middle, residual.end());
    const double limit = 3.0 * 1.4826 * *middle;
    for (size_t i = 0; i < n; ++i)
      if (kept[i] && std::abs(lateral[i] - out.k * yaw[i]) > limit) kept[i] = false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!kept[i]) continue;
    ++out.pairs;
    if (std::abs(yaw[i]) >= 0.005) ++out.turning;
  }
  out.valid = out.turning >= 10 && std::isfinite(out.k);
  return out;
}

LateralFit FitVehicleLateral(const dataset::SnippetStore& store, const std::vector<uint32_t>& shots,
                             double direction_x) {
  return FitVehicleLateral(TrueSteps(store, shots,
                                     "--vehicle-lateral-from poses needs them; "
                                     "--vehicle-lateral-from fixed takes --vehicle-lateral"),
                           direction_x);
}

LateralFit FitVehicleLateral(const std::vector<Pose>& steps, double direction_x) {
  std::vector<double> forward;
  for (const Pose& step : steps) forward.push_back(step(2, 3));
  if (forward.empty()) return {};
  std::nth_element(forward.begin(),
                   forward.begin() + static_cast<std::ptrdiff_t>(forward.size() / 2),
                   forward.end());
  const double min_forward = 0.1 * forward[forward.size() / 2];
  if (!(min_forward > 0.0)) return {};  // the shots do not move forward
  std::vector<double> lateral, yaw;
  for (const Pose& step : steps) {
    if (!(step(2, 3) > min_forward)) continue;
    lateral.push_back(step(0, 3) / step(2, 3) - direction_x);
    yaw.push_back(VectorFromPose(step)[4]);
  }
  return FitVehicleLateral(lateral, yaw);
}

}  // namespace idvo::model
