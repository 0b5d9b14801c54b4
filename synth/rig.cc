#include "synth/rig.h"

#include <Eigen/Geometry>

namespace idvo::synth {
namespace {

Eigen::Matrix3d SmallRotation(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

ingest::RawCalibration KittiLikeCalibration(int width, int height) {
  ingest::RawCalibration c;
  const double sx = width / 1242.0, sy = height / 375.0;
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = 721.5377 * sx;
  k(1, 1) = 721.5377 * sy;
  k(0, 2) = 609.5593 * sx;
  k(1, 2) = 172.854 * sy;
  // Camera centres in the rectified camera-0 frame (x right): 0 grey left, 1 grey right,
  // 2 colour left, 3 colour right; a small forward/down offset for the colour pair.
  const Eigen::Vector3d centres[4] = {
      {0.0, 0.0, 0.0}, {0.54, 0.0, 0.0}, {-0.06, -0.0003, -0.0027}, {0.48, -0.0003, -0.0027}};
  c.cam_to_cam_time = "14-Dec-2026 12:00:00";
  c.corner_dist = 0.0995;
  c.velo_to_cam_time = "14-Dec-2026 12:10:00";
  c.imu_to_velo_time = "14-Dec-2026 12:20:00";
  const Eigen::Matrix3d r_rect = SmallRotation(0.0043, -0.0074, 0.0098);
  for (int i = 0; i < 4; ++i) {
    const size_t n = static_cast<size_t>(i);
    // Unrectified cameras: same intrinsics on the larger raw sensor, no distortion (idvo
    // renders rectified images directly).
    c.s[n] = Eigen::Vector2d(std::round(1392.0 * sx), std::round(512.0 * sy));
    c.k[n] = k;
    c.k[n](0, 2) += 75.0 * sx;
    c.k[n](1, 2) += 68.0 * sy;
    c.d[n].setZero();
    c.r[n] = Eigen::Matrix3d::Identity();
    c.t[n] = -centres[i];
    c.s_rect[n] = Eigen::Vector2d(width, height);
    c.r_rect[n] = i == 0 ? r_rect : Eigen::Matrix3d(r_rect);
    // P = K [I | t] with t = -centre (x_cam = x_rect - centre).
    c.p_rect[n].leftCols<3>() = k;
    c.p_rect[n].col(3) = k * (-centres[i]);
  }
  // Velodyne: x forward, y left, z up; camera 0: x right, y down, z forward; 0.27 m ahead of
  // and 0.08 m below the Velodyne, with a small mounting rotation.
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d r_velo = SmallRotation(0.0148, -0.0006, 0.0075) * axes;
  const Eigen::Vector3d camera_in_velo(0.272, -0.004, -0.076);
  c.cam0_from_velo = MakePose(r_velo, -r_velo * camera_in_velo);
  // OXTS: 0.81 m behind, 0.32 m left of and 0.80 m below the Velodyne.
  const Eigen::Matrix3d r_imu = SmallRotation(0.0148, 0.002, -0.0008);
  c.velo_from_imu = MakePose(r_imu, Eigen::Vector3d(-0.8087, 0.3196, -0.7997));
  return c;
}

ingest::OdometryCalibration OdometryCalibrationOf(const ingest::RawCalibration& raw) {
  ingest::OdometryCalibration o;
  for (size_t i = 0; i < 4; ++i) o.p[i] = raw.p_rect[i];
  o.rect_from_velo = raw.RectFromVelo();
  return o;
}

Pose WorldFromCamera(const ingest::RawCalibration& calib, const Pose& world_from_imu, int cam) {
  const Pose rect_from_imu = calib.RectFromImu();
  return world_from_imu * InverseRigid(rect_from_imu) * InverseRigid(calib.RectCamFromRect(cam));
}

Pose WorldFromVelodyne(const ingest::RawCalibration& calib, const Pose& world_from_imu) {
  return world_from_imu * InverseRigid(calib.velo_from_imu);
}

}  // namespace idvo::synth
