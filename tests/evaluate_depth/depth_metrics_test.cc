#include "evaluate/depth_metrics.h"

#include "evaluate/depth_ground_truth.h"
#include "evaluate/npy.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace idvo::evaluate {
namespace {

DepthMetricOptions NoCrop(DepthScaling scaling = DepthScaling::kNone) {
  DepthMetricOptions o;
  o.crop = DepthCrop::kNone;
  o.scaling = scaling;
  return o;
}

TEST(ScoreDepth, PerfectPredictionScoresZero) {
  cv::Mat gt(10, 20, CV_32F, cv::Scalar(12.5f));
  const DepthErrors e = ScoreDepth(gt.clone(), gt, NoCrop());
  EXPECT_EQ(e.pixels, 200u);
  EXPECT_EQ(e.abs_rel, 0.0);
  EXPECT_EQ(e.rmse, 0.0);
  EXPECT_EQ(e.a1, 1.0);
}

TEST(ScoreDepth, KnownPerPixelErrorGivesHandComputedMetrics) {
  // Two valid pixels: gt 10 and 20, predictions 12 and 16; one pixel without ground truth.
  cv::Mat gt = (cv::Mat_<float>(1, 3) << 10.f, 20.f, 0.f);
  cv::Mat pred = (cv::Mat_<float>(1, 3) << 12.f, 16.f, 5.f);
  const DepthErrors e = ScoreDepth(pred, gt, NoCrop());
  EXPECT_EQ(e.pixels, 2u);
  EXPECT_NEAR(e.abs_rel, (2.0 / 10 + 4.0 / 20) / 2, 1e-12);
  EXPECT_NEAR(e.sq_rel, (4.0 / 10 + 16.0 / 20) / 2, 1e-12);
  EXPECT_NEAR(e.rmse, std::sqrt((4.0 + 16.0) / 2), 1e-12);
  const double l1 = std::log(10.0) - std::log(12.0), l2 = std::log(20.0) - std::log(16.0);
  EXPECT_NEAR(e.rmse_log, std::sqrt((l1 * l1 + l2 * l2) / 2), 1e-6);  // log of float32, as NumPy
  EXPECT_EQ(e.a1, 0.5);  // ratios 1.2 and 1.25: the second is not below 1.25
  EXPECT_EQ(e.a2, 1.0);
}

TEST(ScoreDepth, ThresholdsAreStrict) {
  cv::Mat gt = (cv::Mat_<float>(1, 2) << 10.f, 10.f);
  cv::Mat pred = (cv::Mat_<float>(1, 2) << 12.5f, 10.f);  // ratio exactly 1.25: not < 1.25
  const DepthErrors e = ScoreDepth(pred, gt, NoCrop());
  EXPECT_EQ(e.a1, 0.5);
  EXPECT_EQ(e.a2, 1.0);
}

TEST(ScoreDepth, MedianScalingRecoversAConstantFactorExactly) {
  cv::Mat gt(40, 60, CV_32F);
  cv::randu(gt, 2.0, 70.0);
  cv::Mat pred = gt * 0.25;  // a power of two: the product is exact in float32
  const DepthErrors e = ScoreDepth(pred, gt, NoCrop(DepthScaling::kMedian));
  EXPECT_EQ(e.scale, 4.0);
  EXPECT_EQ(e.abs_rel, 0.0);
  EXPECT_EQ(e.a1, 1.0);
  const DepthErrors f = ScoreDepth(gt * 0.37, gt, NoCrop(DepthScaling::kMedian));
  EXPECT_NEAR(f.scale, 1.0 / 0.37, 1e-6);
  EXPECT_LT(f.abs_rel, 1e-6);
}

TEST(ScoreDepth, CapsAndCropFollowTheProtocol) {
  // Ground truth beyond 80 m is masked out; predictions beyond it are clamped to 80.
  cv::Mat gt = (cv::Mat_<float>(1, 3) << 90.f, 50.f, 0.0005f);
  cv::Mat pred = (cv::Mat_<float>(1, 3) << 10.f, 100.f, 3.f);
  const DepthErrors e = ScoreDepth(pred, gt, NoCrop());
  EXPECT_EQ(e.pixels, 1u);
  EXPECT_NEAR(e.rmse, 30.0, 1e-9);  // |50 - 80|
  // Garg crop of a 375 x 1242 image: rows [153, 371), cols [44, 1197).
  cv::Mat big(375, 1242, CV_32F, cv::Scalar(0));
  big.at<float>(152, 600) = 10.f;   // above the crop
  big.at<float>(153, 600) = 10.f;   // first row inside
  big.at<float>(370, 1196) = 10.f;  // last row and column inside
  big.at<float>(371, 600) = 10.f;   // below
  big.at<float>(200, 43) = 10.f;    // left of it
  DepthMetricOptions garg;
  garg.scaling = DepthScaling::kNone;
  EXPECT_EQ(ScoreDepth(big.clone(), big, garg).pixels, 2u);
}

TEST(MedianOf, MatchesNumpy) {
  EXPECT_EQ(MedianOf(std::vector<double>{3, 1, 2}), 2.0);
  EXPECT_EQ(MedianOf(std::vector<double>{4, 1, 3, 2}), 2.5);
  EXPECT_EQ(MedianOf(std::vector<float>{1.f, 2.f}), 1.5f);
}

TEST(SparseDepthMap, FollowsTheProtocolOnAHandMadeRig) {
  // P_rect = K [I|0], R_rect = I, velo_to_cam = the axis permutation: a Velodyne point
  // (x forward, y left, z up) = (10, -1, 0.5) is camera (1, -0.5, 10).
  ingest::RawCalibration calib;
  calib.p_rect[2] << 80, 0, 50, 0, 0, 80, 40, 0, 0, 0, 1, 0;
  calib.r_rect[0] = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  calib.cam0_from_velo = MakePose(axes, Eigen::Vector3d::Zero());
  std::vector<ingest::VelodynePoint> points = {
      {10.f, -1.f, 0.5f, 0.f},    // u = 58, v = 36 -> pixel (57, 35) after the MATLAB offset
      {20.f, -2.f, 1.0f, 0.f},    // the same pixel, farther: the nearer one wins
      {-5.f, 0.f, 0.f, 0.f},      // behind the Velodyne: dropped (x < 0)
      {10.f, 0.0625f, 0.f, 0.f},  // u = 49.5 exactly -> round half to even 50, minus 1 = 49
      {10.f, 0.1875f, 0.f, 0.f},  // u = 48.5 exactly -> 48, minus 1 = 47
      {10.f, -10.f, 0.f, 0.f},    // u = 130: outside a 100-pixel-wide image
  };
  const cv::Mat depth = SparseDepthMap(points, calib, 2, 100, 80, DepthValue::kVelodyneX);
  EXPECT_EQ(depth.at<float>(35, 57), 10.f);
  EXPECT_EQ(depth.at<float>(39, 49), 10.f);
  EXPECT_EQ(depth.at<float>(39, 47), 10.f);
  EXPECT_EQ(cv::countNonZero(depth), 3);
  // The camera-z variant stores w (here equal to x, the rig being axis-aligned).
  const cv::Mat z = SparseDepthMap(points, calib, 2, 100, 80, DepthValue::kCameraZ);
  EXPECT_EQ(z.at<float>(35, 57), 10.f);
}

// The real scan of ../shared/data/kitti/object_sample with the 2011_09_26 calibration.
TEST(SparseDepthMap, RealScanAgreesWithADirectPerPointComputation) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const auto points = ingest::ReadVelodyneScan(data + "/kitti/object_sample/000008.bin");
  const auto calib = ingest::ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  const cv::Size size = PngSize(data + "/kitti/object_sample/000008.png");
  EXPECT_EQ(size, cv::Size(1242, 375));
  const cv::Mat depth =
      SparseDepthMap(points, calib, 2, size.width, size.height, DepthValue::kVelodyneX);
  // Direct computation, point by point, of the nearest value per pixel.
  const Eigen::Matrix<double, 3, 4> p =
      calib.p_rect[2] * calib.RectFromCam0() * calib.cam0_from_velo;
  std::map<std::pair<int, int>, float> expected;
  for (const auto& q : points) {
    if (q.x < 0) continue;
    const Eigen::Vector3d uvw = p * Eigen::Vector4d(q.x, q.y, q.z, 1);
    const int u = static_cast<int>(std::nearbyint(uvw.x() / uvw.z())) - 1,
              v = static_cast<int>(std::nearbyint(uvw.y() / uvw.z())) - 1;
    if (u < 0 || v < 0 || u >= size.width || v >= size.height) continue;
    auto [it, inserted] = expected.emplace(std::make_pair(v, u), q.x);
    if (!inserted) it->second = std::min(it->second, q.x);
  }
  EXPECT_EQ(cv::countNonZero(depth), static_cast<int>(expected.size()));
  for (const auto& [pixel, value] : expected)
    EXPECT_EQ(depth.at<float>(pixel.first, pixel.second), value);
  // Plausible for a KITTI scan cropped to the camera's view: thousands of pixels, 4-80 m.
  double lo = 1e9, hi = 0;
  for (const auto& [pixel, value] : expected) {
    lo = std::min(lo, static_cast<double>(value));
    hi = std::max(hi, static_cast<double>(value));
    EXPECT_GT(pixel.first, 100) << "no ground truth in the sky rows";
  }
  EXPECT_GT(expected.size(), 10000u);
  EXPECT_LT(expected.size(), points.size());
  EXPECT_GT(lo, 2.0);
  EXPECT_LT(hi, 90.0);
}

TEST(Npy, RoundTripsAndRejectsBadFiles) {
  testing::TempDir dir;
  const std::string path = dir.File("a.npy");
  std::vector<float> values(2 * 3 * 4);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.5f * static_cast<float>(i);
  WriteNpyFloat(path, {2, 3, 4}, values);
  const NpyFloatArray a = ReadNpyFloat(path);
  EXPECT_EQ(a.shape, (std::vector<size_t>{2, 3, 4}));
  EXPECT_EQ(a.values, values);
  // Truncated data.
  std::string bytes = testing::ReadAll(path);
  const std::string cut = dir.Write("cut.npy", bytes.substr(0, bytes.size() - 8));
  testing::ExpectInputError([&] { ReadNpyFloat(cut); }, cut + ":", "is truncated");
  // Another dtype.
  std::string ints = bytes;
  ints.replace(ints.find("<f4"), 3, "<i4");
  const std::string int_path = dir.Write("int.npy", ints);
  testing::ExpectInputError([&] { ReadNpyFloat(int_path); }, int_path + ":", "expected float32");
  const std::string text = dir.Write("text.npy", "hello");
  testing::ExpectInputError([&] { ReadNpyFloat(text); }, text + ":", "not a NumPy .npy file");
}

}  // namespace
}  // namespace idvo::evaluate
