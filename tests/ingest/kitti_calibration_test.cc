#include "ingest/kitti_calibration.h"

#include "common/error.h"
#include "common/text_parse.h"
#include "ingest/kitti_raw.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace idvo::ingest {
namespace {

using testing::EigenNear;
using testing::ExpectInputError;
using testing::TempDir;

const char* const kCalibFiles[] = {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt",
                                   "calib_imu_to_velo.txt"};

std::string ReplaceLine(const std::string& content, const std::string& prefix,
                        const std::string& replacement) {
  const size_t start = content.find(prefix);
  EXPECT_NE(start, std::string::npos) << prefix;
  const size_t end = content.find('\n', start);
  return content.substr(0, start) + replacement + content.substr(end + 1);
}

// Copies the real 2011_09_26 calibration into `dir`, with `file`'s content changed by `edit`.
template <typename Edit>
void CopyDay(const std::string& data, const TempDir& dir, const std::string& file, Edit&& edit) {
  for (const char* name : kCalibFiles) {
    std::string content = testing::ReadAll(data + "/kitti/raw_samples/2011_09_26/" + name);
    if (file == name) content = edit(content);
    dir.Write(name, content);
  }
}

TEST(ReadRawCalibrationRealData, ReadsEveryKeyOfTheRecordingDay) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const RawCalibration c = ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  EXPECT_EQ(c.cam_to_cam_time, "09-Jan-2012 13:57:47");
  EXPECT_EQ(c.velo_to_cam_time, "15-Mar-2012 11:37:16");
  EXPECT_EQ(c.imu_to_velo_time, "25-May-2012 16:47:16");
  EXPECT_EQ(c.corner_dist, 9.95e-02);
  EXPECT_EQ(c.s[0], Eigen::Vector2d(1392, 512));
  EXPECT_EQ(c.s_rect[2], Eigen::Vector2d(1242, 375));
  EXPECT_EQ(c.k[0](0, 0), 9.842439e+02);
  EXPECT_EQ(c.k[0](1, 2), 2.331966e+02);
  EXPECT_EQ(c.d[1](4), -5.314062e-02);
  EXPECT_EQ(c.r[1](2, 1), 8.998467e-03);
  EXPECT_EQ(c.t[1](0), -5.370000e-01);
  EXPECT_EQ(c.r_rect[0](0, 1), 9.837760e-03);
  EXPECT_EQ(c.r_rect[0](1, 0), -9.869795e-03);
  EXPECT_EQ(c.p_rect[2](0, 3), 4.485728e+01);
  EXPECT_EQ(c.p_rect[2](2, 3), 2.745884e-03);
  EXPECT_EQ(c.p_rect[3](1, 3), 2.199936e+00);
  EXPECT_EQ(c.cam0_from_velo(0, 1), -9.999714e-01);
  EXPECT_EQ(c.cam0_from_velo(2, 3), -2.717806e-01);
  EXPECT_EQ(c.cam0_from_velo.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_EQ(c.delta_f, Eigen::Vector2d::Zero());
  EXPECT_EQ(c.delta_c, Eigen::Vector2d::Zero());
  EXPECT_EQ(c.velo_from_imu(0, 3), -8.086759e-01);
  EXPECT_EQ(c.velo_from_imu(1, 2), -1.482298e-02);
}

TEST(FormatRawCalibrationRealData, ThreeFilesRoundTripByteForByte) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string day = data + "/kitti/raw_samples/2011_09_26";
  const RawCalibration c = ReadRawCalibration(day);
  EXPECT_EQ(FormatCamToCam(c), testing::ReadAll(day + "/calib_cam_to_cam.txt"));
  EXPECT_EQ(FormatVeloToCam(c), testing::ReadAll(day + "/calib_velo_to_cam.txt"));
  EXPECT_EQ(FormatImuToVelo(c), testing::ReadAll(day + "/calib_imu_to_velo.txt"));
}

TEST(FormatRawCalibration, WrittenFilesReadBack) {
  std::mt19937 rng(7);
  RawCalibration c;
  c.cam_to_cam_time = c.velo_to_cam_time = c.imu_to_velo_time = "01-Jan-2024 00:00:00";
  c.corner_dist = 0.1;
  for (size_t i = 0; i < 4; ++i) {
    c.s[i] = Eigen::Vector2d(1392, 512);
    c.k[i] << 700 + i, 0, 600, 0, 700, 180, 0, 0, 1;
    c.d[i] << -0.3, 0.2, 0.001, 0.002, -0.05;
    c.r[i] = testing::RandomRigid(&rng).topLeftCorner<3, 3>();
    c.t[i] = Eigen::Vector3d(-0.5 * static_cast<double>(i), 0.01, 0.002);
    c.s_rect[i] = Eigen::Vector2d(1242, 375);
    c.r_rect[i] = testing::RandomRigid(&rng).topLeftCorner<3, 3>();
    c.p_rect[i] << 721.5, 0, 609.5, -387.5 * static_cast<double>(i), 0, 721.5, 172.8, 0, 0, 0, 1, 0;
  }
  c.cam0_from_velo = testing::RandomRigid(&rng, 1.0);
  c.velo_from_imu = testing::RandomRigid(&rng, 1.0);
  c.delta_f = Eigen::Vector2d(1, 2);
  TempDir dir;
  dir.Write("calib_cam_to_cam.txt", FormatCamToCam(c));
  dir.Write("calib_velo_to_cam.txt", FormatVeloToCam(c));
  dir.Write("calib_imu_to_velo.txt", FormatImuToVelo(c));
  const RawCalibration back = ReadRawCalibration(dir.path());
  // %e keeps 7 significant digits.
  EXPECT_TRUE(EigenNear(back.r_rect[3], c.r_rect[3], 5e-7));
  EXPECT_TRUE(EigenNear(back.p_rect[3], c.p_rect[3], 1e-9));
  EXPECT_TRUE(EigenNear(back.k[1], c.k[1], 1e-9));
  EXPECT_TRUE(EigenNear(back.cam0_from_velo, c.cam0_from_velo, 5e-7));
  EXPECT_TRUE(EigenNear(back.velo_from_imu, c.velo_from_imu, 5e-7));
  EXPECT_EQ(back.delta_f, c.delta_f);
  EXPECT_EQ(back.imu_to_velo_time, c.imu_to_velo_time);
  // Formatting what was read gives the same files again.
  EXPECT_EQ(FormatCamToCam(back), FormatCamToCam(c));
  EXPECT_EQ(FormatVeloToCam(back), FormatVeloToCam(c));
}

TEST(ReadRawCalibration, RejectsMissingFile) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "", [](const std::string& s) { return s; });
  std::remove(dir.File("calib_imu_to_velo.txt").c_str());
  ExpectInputError([&] { ReadRawCalibration(dir.path()); }, dir.File("calib_imu_to_velo.txt"),
                   "cannot open");
}

TEST(ReadRawCalibration, RejectsMissingPRect02NamingFileAndKey) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_cam_to_cam.txt",
          [](const std::string& s) { return ReplaceLine(s, "P_rect_02:", ""); });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); }, dir.File("calib_cam_to_cam.txt") + ": ",
                   "missing key \"P_rect_02\" (expected 12 numbers)");
}

TEST(ReadRawCalibration, RejectsMissingCalibTime) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_velo_to_cam.txt",
          [](const std::string& s) { return ReplaceLine(s, "calib_time:", ""); });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); },
                   dir.File("calib_velo_to_cam.txt") + ": ", "missing key \"calib_time\"");
}

TEST(ReadRawCalibration, RejectsWrongCountNamingFileAndLine) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_velo_to_cam.txt", [](const std::string& s) {
    return ReplaceLine(s, "T:", "T: -4.069766e-03 -7.631618e-02\n");
  });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); },
                   dir.File("calib_velo_to_cam.txt") + ":3: ", "T: expected 3 numbers, found 2");
}

TEST(ReadRawCalibration, RejectsBadNumber) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_cam_to_cam.txt", [](const std::string& s) {
    return ReplaceLine(s,
                       "D_02:", "D_02: -3.691481e-01 1.968681e-01 x 5.677587e-04 -6.770705e-02\n");
  });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); },
                   dir.File("calib_cam_to_cam.txt") + ":21: ",
                   "D_02 number 3: expected a finite number, found \"x\"");
}

TEST(ReadRawCalibration, RejectsDuplicateKey) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_imu_to_velo.txt",
          [](const std::string& s) { return s + "R: 1 0 0 0 1 0 0 0 1\n"; });
  ExpectInputError(
      [&] { ReadRawCalibration(dir.path()); },
      dir.File("calib_imu_to_velo.txt") + ":4: ", "key \"R\" given twice (first on line 2)");
}

TEST(ReadRawCalibration, RejectsRotationThatIsNotOne) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  CopyDay(data, dir, "calib_velo_to_cam.txt",
          [](const std::string& s) { return ReplaceLine(s, "R:", "R: 1 0 0 0 1 0 0 0 -1\n"); });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); },
                   dir.File("calib_velo_to_cam.txt") + ":2: ", "R is not a rotation");
  CopyDay(data, dir, "calib_velo_to_cam.txt",
          [](const std::string& s) { return ReplaceLine(s, "R:", "R: 2 0 0 0 1 0 0 0 1\n"); });
  ExpectInputError([&] { ReadRawCalibration(dir.path()); },
                   dir.File("calib_velo_to_cam.txt") + ":2: ", "R is not a rotation");
}

TEST(RawCalibrationRealData, GeometryHelpersChainTheFrames) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const RawCalibration c = ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  Pose rect_from_cam0 = Pose::Identity();
  rect_from_cam0.topLeftCorner<3, 3>() = c.r_rect[0];
  EXPECT_EQ(c.RectFromCam0(), rect_from_cam0);
  EXPECT_TRUE(EigenNear(c.RectFromVelo(), rect_from_cam0 * c.cam0_from_velo, 1e-15));
  EXPECT_TRUE(
      EigenNear(c.RectFromImu(), rect_from_cam0 * c.cam0_from_velo * c.velo_from_imu, 1e-14));
  for (int cam = 0; cam < 4; ++cam) {
    EXPECT_EQ(c.Intrinsics(cam), c.p_rect[static_cast<size_t>(cam)].leftCols<3>());
  }
  // Camera 0 is the rectified reference; camera 1 sits 0.54 m to its right (the stereo
  // baseline), camera 2 (left colour) about 6 cm to its left.
  EXPECT_TRUE(EigenNear(c.RectCamFromRect(0), Pose::Identity(), 1e-15));
  EXPECT_NEAR(c.RectCamFromRect(1)(0, 3), -3.875744e+02 / 7.215377e+02, 1e-12);
  EXPECT_NEAR(c.RectCamFromRect(2)(0, 3), 0.06, 0.005);
  EXPECT_TRUE(
      EigenNear(c.RectCamFromRect(2).topLeftCorner<3, 3>(), Eigen::Matrix3d::Identity(), 0.0));
}

TEST(RawCalibrationRealData, RectCamFromRectReproducesPRect) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const RawCalibration c = ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> lateral(-20.0, 20.0), depth(1.0, 80.0);
  for (int cam = 0; cam < 4; ++cam) {
    const Pose cam_from_rect = c.RectCamFromRect(cam);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d x_rect(lateral(rng), lateral(rng) / 10.0, depth(rng));
      const Eigen::Vector3d p = c.p_rect[static_cast<size_t>(cam)] * x_rect.homogeneous();
      const Eigen::Vector3d k =
          c.Intrinsics(cam) * (cam_from_rect * x_rect.homogeneous()).head<3>();
      EXPECT_TRUE(EigenNear(p, k, 1e-9)) << "camera " << cam;
    }
  }
}

// shared/data/README.md: object_sample/000008 was recorded on 2011_09_26; its P2 is that
// day's P_rect_02, and every scan point in front of the car projects into the 1242x375 image
// through P_rect_02 * R_rect_00 * cam0_from_velo.
TEST(RawCalibrationRealData, ObjectSampleScanProjectsIntoTheImage) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const RawCalibration c = ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");

  const std::string p2_path = data + "/kitti/object_sample/000008.txt";
  std::vector<std::string_view> fields;
  const std::string p2_text = testing::ReadAll(p2_path);
  SplitFields(p2_text, &fields);
  ASSERT_EQ(fields.size(), 16u);
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 4; ++col) {
      EXPECT_NEAR(ParseDouble(fields[static_cast<size_t>(r * 4 + col)], p2_path, 1, "P2"),
                  c.p_rect[2](r, col), 1e-12);
    }
  }

  const std::vector<VelodynePoint> scan =
      ReadVelodyneScan(data + "/kitti/object_sample/000008.bin");
  ASSERT_GT(scan.size(), 10000u);
  const Matrix34d image_from_velo = c.p_rect[2] * c.RectFromVelo();
  const double width = c.s_rect[2](0), height = c.s_rect[2](1);
  size_t in_front = 0, outside = 0;
  for (const VelodynePoint& point : scan) {
    if (point.x < 0) continue;
    ++in_front;
    const Eigen::Vector3d u = image_from_velo * Eigen::Vector4d(point.x, point.y, point.z, 1.0);
    const double col = u(0) / u(2), row = u(1) / u(2);
    const bool inside = u(2) > 0 && col >= 0 && col < width && row >= 0 && row < height;
    if (!inside) {
      ++outside;
      // Points outside fall just across the border (float32 rounding of a crop).
      EXPECT_GT(col, -2.0);
      EXPECT_LT(col, width + 2.0);
      EXPECT_GT(row, -2.0);
      EXPECT_LT(row, height + 2.0);
    }
  }
  EXPECT_GT(in_front, 10000u);
  EXPECT_LE(outside, 10u) << "of " << in_front;
}

TEST(ReadOdometryCalibrationRealData, ReadsAndRoundTripsSequence00) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/odometry/sequences/00/calib.txt";
  const OdometryCalibration c = ReadOdometryCalibration(path);
  EXPECT_EQ(c.p[0](0, 0), 718.856);
  EXPECT_EQ(c.p[1](0, 3), -386.1448);
  EXPECT_EQ(c.p[2](2, 3), 3.779761e-03);
  EXPECT_EQ(c.p[3](1, 3), 2.369057);
  EXPECT_EQ(c.Intrinsics(2), c.p[2].leftCols<3>());
  EXPECT_EQ(c.rect_from_velo(0, 0), 4.276802385584e-04);
  EXPECT_EQ(c.rect_from_velo(2, 3), -2.921968648686e-01);
  EXPECT_EQ(c.rect_from_velo.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_EQ(FormatOdometryCalibration(c), testing::ReadAll(path));
}

TEST(ReadOdometryCalibration, RejectsMissingTrAndWrongCount) {
  TempDir dir;
  const std::string p = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  const std::string no_tr = dir.Write("a.txt", "P0: " + p + "P1: " + p + "P2: " + p + "P3: " + p);
  ExpectInputError([&] { ReadOdometryCalibration(no_tr); }, no_tr + ": ",
                   "missing key \"Tr\" (expected 12 numbers)");
  const std::string short_p2 =
      dir.Write("b.txt", "P0: " + p + "P1: " + p + "P2: 1 0 0\nP3: " + p + "Tr: " + p);
  ExpectInputError([&] { ReadOdometryCalibration(short_p2); },
                   short_p2 + ":3: ", "P2: expected 12 numbers, found 3");
  const std::string bad_tr = dir.Write(
      "c.txt", "P0: " + p + "P1: " + p + "P2: " + p + "P3: " + p + "Tr: 1 0 0 0 0 1 0 0 0 0 3 0\n");
  ExpectInputError([&] { ReadOdometryCalibration(bad_tr); }, bad_tr + ":5: ", "not a rotation");
}

TEST(FormatOdometryCalibration, WritesTwelveDigitExponentForm) {
  OdometryCalibration c;
  for (size_t i = 0; i < 4; ++i) {
    c.p[i] << 718.856, 0, 607.1928, 0, 0, 718.856, 185.2157, 0, 0, 0, 1, 0;
  }
  const std::string text = FormatOdometryCalibration(c);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 "
            "0.000000000000e+00 7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 "
            "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00");
  EXPECT_NE(text.find("\nTr: 1.000000000000e+00 0.000000000000e+00"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace idvo::ingest
