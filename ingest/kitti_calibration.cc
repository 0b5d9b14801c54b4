#include "ingest/kitti_calibration.h"

#include "common/error.h"
#include "common/pose_text.h"
#include "ingest/kitti_text.h"

#include <Eigen/LU>

#include <cassert>
#include <cmath>
#include <cstdio>
#include <vector>

namespace idvo::ingest {
namespace {

// Rotations in the calibration files are printed with 7 digits (orthonormal to ~1e-6); a
// larger error means the numbers are not a rotation at all (as evaluate/ checks poses).

size_t Index(int cam) {
  assert(cam >= 0 && cam < 4 && "KITTI has cameras 0..3");
  return static_cast<size_t>(cam);
}

std::string CamKey(const char* prefix, int cam) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%s%02d", prefix, cam);
  return buffer;
}

// Row-major numbers into a fixed-size matrix.
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> ReadMatrix(const KeyValueFile& file, const std::string& key) {
  const std::vector<double> values = file.Numbers(key, static_cast<size_t>(Rows * Cols));
  Eigen::Matrix<double, Rows, Cols> m;
  size_t i = 0;
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) m(r, c) = values[i++];
  }
  return m;
}

template <typename Derived>
std::vector<double> RowMajor(const Eigen::MatrixBase<Derived>& m) {
  std::vector<double> values;
  values.reserve(static_cast<size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) values.push_back(m(r, c));
  }
  return values;
}

Eigen::Matrix3d ReadRotation(const KeyValueFile& file, const std::string& key) {
  Eigen::Matrix3d rotation = ReadMatrix<3, 3>(file, key);
  CheckRotation(rotation, file.path, file.Find(key)->line, key);
  return rotation;
}

// `calib_time` is required: every real file starts with it.
std::string ReadTime(const KeyValueFile& file) { return file.Text("calib_time"); }

std::string TimeLine(const std::string& time) { return "calib_time: " + time + "\n"; }

}  // namespace

Pose RawCalibration::RectFromCam0() const {
  Pose pose = Pose::Identity();
  pose.topLeftCorner<3, 3>() = r_rect[0];
  return pose;
}

Pose RawCalibration::RectFromVelo() const { return RectFromCam0() * cam0_from_velo; }

Pose RawCalibration::RectFromImu() const { return RectFromVelo() * velo_from_imu; }

Pose RawCalibration::RectCamFromRect(int cam) const {
  const Matrix34d& p = p_rect[Index(cam)];
  Pose pose = Pose::Identity();
  pose.topRightCorner<3, 1>() = p.leftCols<3>().partialPivLu().solve(p.col(3));
  return pose;
}

Eigen::Matrix3d RawCalibration::Intrinsics(int cam) const {
  return p_rect[Index(cam)].leftCols<3>();
}

RawCalibration ReadRawCalibration(const std::string& date_dir) {
  RawCalibration calibration;

  const KeyValueFile cam = ReadKeyValueFile(date_dir + "/calib_cam_to_cam.txt");
  calibration.cam_to_cam_time = ReadTime(cam);
  calibration.corner_dist = cam.Numbers("corner_dist", 1)[0];
  for (int i = 0; i < 4; ++i) {
    const size_t c = static_cast<size_t>(i);
    calibration.s[c] = ReadMatrix<1, 2>(cam, CamKey("S_", i)).transpose();
    calibration.k[c] = ReadMatrix<3, 3>(cam, CamKey("K_", i));
    calibration.d[c] = ReadMatrix<1, 5>(cam, CamKey("D_", i)).transpose();
    calibration.r[c] = ReadRotation(cam, CamKey("R_", i));
    calibration.t[c] = ReadMatrix<1, 3>(cam, CamKey("T_", i)).transpose();
    calibration.s_rect[c] = ReadMatrix<1, 2>(cam, CamKey("S_rect_", i)).transpose();
    calibration.r_rect[c] = ReadRotation(cam, CamKey("R_rect_", i));
    calibration.p_rect[c] = ReadMatrix<3, 4>(cam, CamKey("P_rect_", i));
  }

  const KeyValueFile velo = ReadKeyValueFile(date_dir + "/calib_velo_to_cam.txt");
  calibration.velo_to_cam_time = ReadTime(velo);
  calibration.cam0_from_velo =
      MakePose(ReadRotation(velo, "R"), ReadMatrix<1, 3>(velo, "T").transpose());
  calibration.delta_f = ReadMatrix<1, 2>(velo, "delta_f").transpose();
  calibration.delta_c = ReadMatrix<1, 2>(velo, "delta_c").transpose();

  const KeyValueFile imu = ReadKeyValueFile(date_dir + "/calib_imu_to_velo.txt");
  calibration.imu_to_velo_time = ReadTime(imu);
  calibration.velo_from_imu =
      MakePose(ReadRotation(imu, "R"), ReadMatrix<1, 3>(imu, "T").transpose());
  return calibration;
}

std::string FormatCamToCam(const RawCalibration& calibration) {
  std::string out = TimeLine(calibration.cam_to_cam_time);
  out += FormatKeyValueLine("corner_dist", {calibration.corner_dist});
  for (int i = 0; i < 4; ++i) {
    const size_t c = static_cast<size_t>(i);
    out += FormatKeyValueLine(CamKey("S_", i), RowMajor(calibration.s[c].transpose()));
    out += FormatKeyValueLine(CamKey("K_", i), RowMajor(calibration.k[c]));
    out += FormatKeyValueLine(CamKey("D_", i), RowMajor(calibration.d[c].transpose()));
    out += FormatKeyValueLine(CamKey("R_", i), RowMajor(calibration.r[c]));
    out += FormatKeyValueLine(CamKey("T_", i), RowMajor(calibration.t[c].transpose()));
    out += FormatKeyValueLine(CamKey("S_rect_", i), RowMajor(calibration.s_rect[c].transpose()));
    out += FormatKeyValueLine(CamKey("R_rect_", i), RowMajor(calibration.r_rect[c]));
    out += FormatKeyValueLine(CamKey("P_rect_", i), RowMajor(calibration.p_rect[c]));
  }
  return out;
}

std::string FormatVeloToCam(const RawCalibration& calibration) {
  const Pose& pose = calibration.cam0_from_velo;
  std::string out = TimeLine(calibration.velo_to_cam_time);
  out += FormatKeyValueLine("R", RowMajor(pose.topLeftCorner<3, 3>()));
  out += FormatKeyValueLine("T", RowMajor(pose.topRightCorner<3, 1>().transpose()));
  out += FormatKeyValueLine("delta_f", RowMajor(calibration.delta_f.transpose()));
  out += FormatKeyValueLine("delta_c", RowMajor(calibration.delta_c.transpose()));
  return out;
}

std::string FormatImuToVelo(const RawCalibration& calibration) {
  const Pose& pose = calibration.velo_from_imu;
  std::string out = TimeLine(calibration.imu_to_velo_time);
  out += FormatKeyValueLine("R", RowMajor(pose.topLeftCorner<3, 3>()));
  out += FormatKeyValueLine("T", RowMajor(pose.topRightCorner<3, 1>().transpose()));
  return out;
}

OdometryCalibration ReadOdometryCalibration(const std::string& path) {
  const KeyValueFile file = ReadKeyValueFile(path);
  OdometryCalibration calibration;
  for (int i = 0; i < 4; ++i) {
    calibration.p[static_cast<size_t>(i)] = ReadMatrix<3, 4>(file, "P" + std::to_string(i));
  }
  const Matrix34d tr = ReadMatrix<3, 4>(file, "Tr");
  CheckRotation(tr.leftCols<3>(), path, file.Find("Tr")->line, "Tr (rotation part)");
  calibration.rect_from_velo.topRows<3>() = tr;
  return calibration;
}

std::string FormatOdometryCalibration(const OdometryCalibration& calibration) {
  auto line = [](const std::string& key, const std::vector<double>& values) {
    return FormatKeyValueLine(key, values, "%.12e");
  };
  std::string out;
  for (int i = 0; i < 4; ++i) {
    out += line("P" + std::to_string(i), RowMajor(calibration.p[static_cast<size_t>(i)]));
  }
  out += line("Tr", RowMajor(calibration.rect_from_velo.topRows<3>()));
  return out;
}

}  // namespace idvo::ingest
