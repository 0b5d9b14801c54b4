#pragma once

#include "common/geometry.h"

#include <Eigen/Core>

#include <array>
#include <string>

namespace idvo::ingest {

using Matrix34d = Eigen::Matrix<double, 3, 4>;

// The calibration of one KITTI raw recording day (protocols §1): the three files in
// `<root>/<date>/`. Frames: velo (Velodyne: x forward, y left, z up), imu (OXTS: x forward,
// y left, z up), cam0 (unrectified grey left camera), rect (rectified camera 0 frame, in
// which every P_rect_0x projects: u ~ P_rect_0x * [X_rect; 1]).
struct RawCalibration {
  // calib_cam_to_cam.txt
  std::string cam_to_cam_time;                     // calib_time
  double corner_dist = 0.0;                        // corner_dist
  std::array<Eigen::Vector2d, 4> s{};              // S_0x: unrectified image size (width, height)
  std::array<Eigen::Matrix3d, 4> k{};              // K_0x
  std::array<Eigen::Matrix<double, 5, 1>, 4> d{};  // D_0x
  std::array<Eigen::Matrix3d, 4> r{};              // R_0x
  std::array<Eigen::Vector3d, 4> t{};              // T_0x
  std::array<Eigen::Vector2d, 4> s_rect{};         // S_rect_0x: rectified size (width, height)
  std::array<Eigen::Matrix3d, 4> r_rect{};         // R_rect_0x
  std::array<Matrix34d, 4> p_rect{};               // P_rect_0x
  // calib_velo_to_cam.txt: cam0_from_velo = [R | T]
  std::string velo_to_cam_time;
  Pose cam0_from_velo = Pose::Identity();
  Eigen::Vector2d delta_f = Eigen::Vector2d::Zero();
  Eigen::Vector2d delta_c = Eigen::Vector2d::Zero();
  // calib_imu_to_velo.txt: velo_from_imu = [R | T]
  std::string imu_to_velo_time;
  Pose velo_from_imu = Pose::Identity();

  // R_rect_00 as a 4x4 transform: rect_from_cam0.
  Pose RectFromCam0() const;
  // rect_from_velo = R_rect_00 * cam0_from_velo (the projection chain of protocols §3).
  Pose RectFromVelo() const;
  // rect_from_imu = rect_from_velo * velo_from_imu.
  Pose RectFromImu() const;
  // Camera `cam`'s rectified frame from the rectified camera-0 frame: P_rect_0x = K [I | t]
  // with t = K^-1 P_rect_0x[:, 3], so x_cam = x_rect + t (a pure translation).
  Pose RectCamFromRect(int cam) const;
  // P_rect_0x[:3, :3].
  Eigen::Matrix3d Intrinsics(int cam) const;
};

// Reads calib_cam_to_cam.txt, calib_velo_to_cam.txt and calib_imu_to_velo.txt from
// `date_dir`. Throws InputError naming the file (and line) of any missing key, wrong count
// or bad number.
RawCalibration ReadRawCalibration(const std::string& date_dir);

// The three files' contents, with the keys, order and number format of the real ones.
std::string FormatCamToCam(const RawCalibration& calibration);
std::string FormatVeloToCam(const RawCalibration& calibration);
std::string FormatImuToVelo(const RawCalibration& calibration);

// The odometry benchmark's sequences/NN/calib.txt: P0..P3 (3x4) and Tr (velodyne to
// rectified camera 0, 3x4).
struct OdometryCalibration {
  std::array<Matrix34d, 4> p{};
  Pose rect_from_velo = Pose::Identity();  // Tr
  Eigen::Matrix3d Intrinsics(int cam) const { return p[static_cast<size_t>(cam)].leftCols<3>(); }
};
OdometryCalibration ReadOdometryCalibration(const std::string& path);
// `%.12e` numbers as the real calib.txt.
std::string FormatOdometryCalibration(const OdometryCalibration& calibration);

}  // namespace idvo::ingest
