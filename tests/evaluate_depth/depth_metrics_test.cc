#include "evaluate/depth_metrics.h"

#include "common/error.h"
#include "evaluate/depth_evaluation.h"
#include "evaluate/depth_ground_truth.h"
#include "evaluate/depth_presets.h"
#include "evaluate/npy.h"
#include "h5/h5.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"
#include "tests/settings_fields.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

namespace idvo::evaluate {
namespace {

namespace fs = std::filesystem;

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

TEST(ScoreDepth, MedianScalingMultipliesInFloat32AsNumpyOne) {
  // `pred[mask] *= scale` with NumPy 1.x: the float64 scale is rounded to float32 and the
  // product is a float32 one (checked against NumPy 1.24: equal on 10^6 of 10^6 random values,
  // while the float64 product rounded to float32 differs on 2 % of them).
  cv::Mat gt(1, 3, CV_32F), pred(1, 3, CV_32F);
  pred.at<float>(0) = 18.9f;
  pred.at<float>(1) = 10.7f;
  pred.at<float>(2) = 19.5f;
  gt.at<float>(0) = 10.0f;
  gt.at<float>(1) = 23.456789f;
  gt.at<float>(2) = 30.0f;
  // median(gt) / median(pred), in float64
  const double scale = static_cast<double>(23.456789f) / static_cast<double>(18.9f);
  double as_numpy = 0, as_float64 = 0;
  for (int i = 0; i < 3; ++i) {
    const double g = gt.at<float>(i);
    const float p32 = pred.at<float>(i) * static_cast<float>(scale);
    const float p64 = static_cast<float>(static_cast<double>(pred.at<float>(i)) * scale);
    as_numpy += std::abs(g - p32) / g;
    as_float64 += std::abs(g - p64) / g;
  }
  as_numpy /= 3;
  as_float64 /= 3;
  ASSERT_NE(as_numpy, as_float64) << "the case must tell the two products apart";
  const DepthErrors e = ScoreDepth(pred, gt, NoCrop(DepthScaling::kMedian));
  EXPECT_EQ(e.scale, scale);
  EXPECT_EQ(e.abs_rel, as_numpy);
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

// P_rect = K [I|0] (f 80, centre (50, 40)), R_rect = I, velo_to_cam = the axis permutation: a
// Velodyne point (x forward, y left, z up) is camera (-y, -z, x).
ingest::RawCalibration HandMadeRig() {
  ingest::RawCalibration calib;
  calib.p_rect[2] << 80, 0, 50, 0, 0, 80, 40, 0, 0, 0, 1, 0;
  calib.r_rect[0] = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  calib.cam0_from_velo = MakePose(axes, Eigen::Vector3d::Zero());
  return calib;
}

TEST(SparseDepthMap, FollowsTheProtocolOnAHandMadeRig) {
  // The Velodyne point (10, -1, 0.5) is camera (1, -0.5, 10).
  const ingest::RawCalibration calib = HandMadeRig();
  std::vector<ingest::VelodynePoint> points = {
      {10.f, -1.f, 0.5f, 0.f},    // u = 58, v = 36 -> pixel (57, 35) after the MATLAB offset
      {20.f, -2.f, 1.0f, 0.f},    // the same pixel, farther: the nearer one wins
      {-5.f, 0.f, 0.f, 0.f},      // behind the Velodyne: dropped (x < 0)
      {10.f, 0.0625f, 0.f, 0.f},  // u = 49.5 exactly -> round half to even 50, minus 1 = 49
      {10.f, 0.1875f, 0.f, 0.f},  // u = 48.5 exactly -> 48, minus 1 = 47
      {10.f, -10.f, 0.f, 0.f},    // u = 130: outside a 100-pixel-wide image
  };
  const cv::Mat depth = SparseDepthMap(points, calib, 2, 100, 80, {DepthValue::kVelodyneX});
  EXPECT_EQ(depth.at<float>(35, 57), 10.f);
  EXPECT_EQ(depth.at<float>(39, 49), 10.f);
  EXPECT_EQ(depth.at<float>(39, 47), 10.f);
  EXPECT_EQ(cv::countNonZero(depth), 3);
  // The camera-z variant stores w (here equal to x, the rig being axis-aligned).
  const cv::Mat z = SparseDepthMap(points, calib, 2, 100, 80, {DepthValue::kCameraZ});
  EXPECT_EQ(z.at<float>(35, 57), 10.f);
}

// SfMLearner's sub2ind (row * (W - 1) + col - 1) gives pixels (r, W-1) and (r+1, 0) one index.
TEST(SparseDepthMap, SfmLearnerDuplicateRuleReproducesItsSharedIndex) {
  const ingest::RawCalibration calib = HandMadeRig();
  // u = 50 - 80 y / x, v = 40 - 80 z / x; pixel = (round(u) - 1, round(v) - 1).
  auto at_a = [](float x) {  // pixel (row 10, col 99): u = 100, v = 11
    return ingest::VelodynePoint{x, -0.625f * x, 0.3625f * x, 0.f};
  };
  auto at_b = [](float x) {  // pixel (row 11, col 0): u = 1, v = 12
    return ingest::VelodynePoint{x, 0.6125f * x, 0.35f * x, 0.f};
  };
  const ingest::VelodynePoint inner1{10.f, -1.f, 0.5f, 0.f}, inner2{20.f, -2.f, 1.0f, 0.f};
  const GroundTruthProjection nearest{DepthValue::kVelodyneX, 1, DuplicatePoints::kNearest};
  const GroundTruthProjection sfm{DepthValue::kVelodyneX, 1, DuplicatePoints::kSfmLearner};
  // Scan order a(16), b(8), a(20): A keeps its last point (20), then the shared index's
  // minimum (8) goes to its first point's pixel, A.
  std::vector<ingest::VelodynePoint> points = {at_a(16), at_b(8), inner2, at_a(20), inner1};
  cv::Mat n = SparseDepthMap(points, calib, 2, 100, 80, nearest);
  EXPECT_EQ(n.at<float>(10, 99), 16.f);
  EXPECT_EQ(n.at<float>(11, 0), 8.f);
  cv::Mat s = SparseDepthMap(points, calib, 2, 100, 80, sfm);
  EXPECT_EQ(s.at<float>(10, 99), 8.f);
  EXPECT_EQ(s.at<float>(11, 0), 8.f);
  EXPECT_EQ(s.at<float>(35, 57), 10.f);  // an ordinary pixel: the nearest point, both rules
  EXPECT_EQ(cv::countNonZero(s), 3);
  // Order b(8), a(16), a(20): the minimum goes to B, and A keeps its last point, 20.
  points = {at_b(8), at_a(16), at_a(20)};
  s = SparseDepthMap(points, calib, 2, 100, 80, sfm);
  EXPECT_EQ(s.at<float>(10, 99), 20.f);
  EXPECT_EQ(s.at<float>(11, 0), 8.f);
  n = SparseDepthMap(points, calib, 2, 100, 80, nearest);
  EXPECT_EQ(n.at<float>(10, 99), 16.f);
  EXPECT_EQ(EnumName(ParseDuplicatePointsName("sfmlearner")), "sfmlearner");
  EXPECT_THROW(ParseDuplicatePointsName("max"), InputError);
}

// The real scan: the SfMLearner rule, written here as its Python is (a dense image, a counter
// of sub2ind indices, the first point of each repeated index), agrees pixel for pixel, and
// differs from the protocol's rule only in the first and last columns (outside both crops).
TEST(SparseDepthMap, SfmLearnerRuleOnARealScanMatchesItsCodeAndTheEdgesOnly) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const auto points = ingest::ReadVelodyneScan(data + "/kitti/object_sample/000008.bin");
  const auto calib = ingest::ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  const int w = 1242, h = 375;
  const Eigen::Matrix<double, 3, 4> p =
      calib.p_rect[2] * calib.RectFromCam0() * calib.cam0_from_velo;
  std::vector<std::array<double, 3>> im;  // x, y, depth of the kept points, in scan order
  for (const auto& q : points) {
    if (q.x < 0) continue;
    const Eigen::Vector3d uvw = p * Eigen::Vector4d(q.x, q.y, q.z, 1);
    const double u = std::nearbyint(uvw.x() / uvw.z()) - 1,
                 v = std::nearbyint(uvw.y() / uvw.z()) - 1;
    if (u >= 0 && v >= 0 && u < w && v < h) im.push_back({u, v, q.x});
  }
  cv::Mat expected(h, w, CV_32F, cv::Scalar(0));
  std::map<int64_t, std::vector<size_t>> by_index;
  for (size_t i = 0; i < im.size(); ++i) {
    const int x = static_cast<int>(im[i][0]), y = static_cast<int>(im[i][1]);
    expected.at<float>(y, x) = static_cast<float>(im[i][2]);
    by_index[int64_t{y} * (w - 1) + x - 1].push_back(i);
  }
  size_t shared = 0;
  for (const auto& [index, members] : by_index) {
    if (members.size() < 2) continue;
    double smallest = 1e30;
    for (size_t i : members) smallest = std::min(smallest, im[i][2]);
    expected.at<float>(static_cast<int>(im[members[0]][1]), static_cast<int>(im[members[0]][0])) =
        static_cast<float>(smallest);
    for (size_t i : members) shared += im[i][0] != im[members[0]][0] ? 1 : 0;
  }
  const cv::Mat ours = SparseDepthMap(points, calib, 2, w, h,
                                      {DepthValue::kVelodyneX, 1, DuplicatePoints::kSfmLearner});
  EXPECT_EQ(cv::countNonZero(ours != expected), 0);
  const cv::Mat nearest = SparseDepthMap(points, calib, 2, w, h, {DepthValue::kVelodyneX});
  const cv::Mat differ = ours != nearest;
  EXPECT_EQ(cv::countNonZero(differ.colRange(1, w - 1)), 0);
  std::printf("real scan: %zu points share an index across the image edge; %d pixels differ\n",
              shared, cv::countNonZero(differ));
}

// The real scan of ../shared/data/kitti/object_sample with the 2011_09_26 calibration.
TEST(SparseDepthMap, RealScanAgreesWithADirectPerPointComputation) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const auto points = ingest::ReadVelodyneScan(data + "/kitti/object_sample/000008.bin");
  const auto calib = ingest::ReadRawCalibration(data + "/kitti/raw_samples/2011_09_26");
  const cv::Size size = PngSize(data + "/kitti/object_sample/000008.png");
  EXPECT_EQ(size, cv::Size(1242, 375));
  const cv::Mat depth =
      SparseDepthMap(points, calib, 2, size.width, size.height, {DepthValue::kVelodyneX});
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
  // Item by item: the same bytes.
  const std::string items = dir.File("items.npy");
  WriteNpyFloatItems(items, {2, 3, 4}, [&](size_t i, float* out) {
    std::copy(values.begin() + static_cast<ptrdiff_t>(i * 12),
              values.begin() + static_cast<ptrdiff_t>((i + 1) * 12), out);
  });
  EXPECT_EQ(testing::ReadAll(items), testing::ReadAll(path));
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

// Hostile headers are one-line errors, never a crash or a read past the buffer: the classes the
// fuzzing of issue 17 found (an empty or mangled shape, a product that wraps around size_t, a
// value left open).
TEST(Npy, HostileHeadersAreRefusedInOneLine) {
  testing::TempDir dir;
  const std::string good = dir.File("good.npy");
  WriteNpyFloat(good, {2, 3, 4}, std::vector<float>(24, 1.0f));
  const std::string bytes = testing::ReadAll(good);
  const std::string shape = "(2, 3, 4)";
  const size_t at = bytes.find(shape);
  ASSERT_NE(at, std::string::npos);
  // The header keeps its length (the data stays aligned): the rest of the dict, then spaces up
  // to its final newline.
  const auto with_shape = [&](const std::string& name, const std::string& replacement) {
    std::string b = bytes;
    const size_t newline = b.find('\n', at);
    std::string rest = replacement + ", }";
    EXPECT_LE(rest.size(), newline - at);
    rest.resize(newline - at, ' ');
    b.replace(at, newline - at, rest);
    return dir.Write(name, b);
  };
  const struct {
    std::string shape, expected;
  } cases[] = {
      {"(2, x, 4)", "malformed .npy shape"},
      {"(2, -3, 4)", "malformed .npy shape"},
      {"(2,, 4)", "malformed .npy shape"},
      {"2, 3, 4 ", "malformed .npy shape"},
      {"(4294967296, 4294967296, 2)", "more values than any file can hold"},
      {"(2, 3", "malformed .npy header"},                        // a parenthesis left open
      {"'(2, 3, 4)", "malformed .npy header"},                   // a quote left open
      {"(18446744073709551615, 2, 1)", "malformed .npy shape"},  // beyond int64
      {"(3, 3, 4)", "is truncated"},
  };
  for (const auto& c : cases) {
    const std::string path = with_shape("bad.npy", c.shape);
    testing::ExpectInputError([&] { ReadNpyFloat(path); }, path + ":", c.expected);
  }
  // Valid files the depth readers cannot use: no maps, a zero dimension, a scalar.
  const std::vector<std::string> names = {"a", "b"};
  for (const std::string& s : {std::string("(0, 3, 4)"), std::string("(2, 0, 4)"),
                               std::string("()"), std::string("(24,)")}) {
    const std::string path = with_shape("empty.npy", s);
    EXPECT_NO_THROW(ReadNpyHeader(path)) << s;  // a valid .npy ...
    testing::ExpectInputError([&] { ReadDepthPredictions(path, names, false, false); }, path + ":",
                              "has shape");
  }
}

// As TheSettingsLineShowsEveryRecordedSetting for poses: the depth settings line shows every
// recorded setting but the inputs and --skip-missing (the Markdown counts the images listed and
// scored), and the factor of a scaling that is not fixed.
// A ground-truth cache is a file like any other: offsets that decrease, a zero size, pixel
// indices outside the map, a non-finite depth or a malformed "files" attribute are refused in
// one line, never read before or past a buffer.
TEST(DepthCache, HostileCachesAreRefusedInOneLine) {
  testing::TempDir dir;
  DepthGroundTruth gt;
  gt.names = {"a.png", "b.png", "c.png"};
  gt.missing = {false, true, false};
  cv::Mat dense = cv::Mat::zeros(4, 5, CV_32F);
  dense.at<float>(1, 2) = 7.5f;
  dense.at<float>(3, 4) = 12.0f;
  gt.maps = {SparseDepth::FromDense(dense), SparseDepth(), SparseDepth::FromDense(dense)};
  const std::string good = dir.File("good.h5");
  WriteDepthGroundTruth(gt, good, Replace::kNever);
  const DepthGroundTruth back = ReadDepthGroundTruth(good, {});
  ASSERT_EQ(back.maps.size(), 3u);
  EXPECT_EQ(back.maps[2].pixels, gt.maps[2].pixels);
  EXPECT_TRUE(back.missing[1]);
  const auto hostile = [&](const std::string& name, const std::function<void(hid_t)>& edit) {
    const std::string path = dir.File(name);
    fs::copy_file(good, path);
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    edit(file.get());
    return path;
  };
  const auto replace_ints = [](hid_t file, const char* name, const std::vector<int64_t>& v) {
    H5Ldelete(file, name, H5P_DEFAULT);
    h5::WriteInts(file, name, {v.size()}, v, "");
  };
  struct Case {
    std::string name, message;
    std::function<void(hid_t)> edit;
  };
  const std::vector<Case> cases = {
      {"decreasing.h5", "map 1 (b.png): its offsets decrease",
       [&](hid_t f) {
         replace_ints(f, "offsets", {0, 2, 1, 4});
       }},
      {"start.h5", "inconsistent ground-truth cache",
       [&](hid_t f) {
         replace_ints(f, "offsets", {1, 2, 2, 4});
       }},
      {"zero.h5", "every dimension must be between 1 and 1048576",
       [&](hid_t f) {
         replace_ints(f, "sizes", {0, 5, 0, 0, 4, 5});
       }},
      {"outside.h5", "map 0 (a.png): its pixel indices leave the map",
       [&](hid_t f) {
         replace_ints(f, "sizes", {2, 2, 0, 0, 4, 5});
       }},
      {"missing.h5", "map 1 (b.png): is listed as missing but holds points",
       [&](hid_t f) {
         replace_ints(f, "offsets", {0, 1, 2, 4});
       }},
      {"files.h5", "its attributes \"files\" and \"missing\" must be",
       [&](hid_t f) {
         H5Adelete(f, "files");
         h5::WriteString(f, "files", "{\"a\": 1}", "");
       }},
      {"count.h5", "inconsistent ground-truth cache", [&](hid_t f) {
         H5Adelete(f, "files");
         h5::WriteString(f, "files", "[\"a.png\"]", "");
       }}};
  for (const Case& c : cases) {
    const std::string path = hostile(c.name, c.edit);
    testing::ExpectInputError([&] { ReadDepthGroundTruth(path, {}); }, path, c.message);
  }
  // A non-finite depth value.
  const std::string nan = hostile("nan.h5", [](hid_t f) {
    H5Ldelete(f, "values", H5P_DEFAULT);
    const hsize_t n = 4;
    h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    h5::Handle values(
        H5Dcreate2(f, "values", H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Dclose);
    const float v[4] = {7.5f, NAN, 7.5f, 12.0f};
    H5Dwrite(values.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  });
  testing::ExpectInputError([&] { ReadDepthGroundTruth(nan, {}); }, nan,
                            "map 0 (a.png): holds a depth that is not finite and positive");
}

// A cache whose root attribute table cannot be listed, although some attributes still open by
// name (a fuzzing find, kept in the corpus): reading one of those crashed libhdf5 in the command;
// the file is now refused by the metadata probe.
TEST(DepthCache, AnAttributeTableThatCannotBeListedIsRefused) {
  const std::string path = std::string(IDVO_SOURCE_DIR) +
                           "/tests/fuzz/corpus/depth_gt/"
                           "crash-hdf5-H5HG_read-memcpy-param-overlap-unlistable-attributes";
  testing::ExpectInputError(
      [&] { ReadDepthGroundTruth(path, {}); }, path + ":",
      "is a corrupted HDF5 file: the HDF5 library cannot list the attributes");
}

TEST(DepthSettings, TheSettingsLineShowsEveryRecordedSetting) {
  const std::vector<std::string> missing = testing::KeysNotRendered(
      DepthEvalOptions{}, [](const DepthEvalOptions& o) { return DepthSettingsLine(o); });
  const std::vector<std::string> inputs = {"data_root", "files",        "predictions",
                                           "gt_cache",  "skip_missing", "fixed_scale"};
  EXPECT_EQ(missing, inputs);
}

}  // namespace
}  // namespace idvo::evaluate
