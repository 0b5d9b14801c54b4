// PNG and JPEG without imgcodecs: the same pixels as OpenCV's codecs, both ways.
#include "image/image_io.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <random>

namespace idvo::image {
namespace {

using testing::ExpectInputError;
using testing::TempDir;

cv::Mat Random(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(Png, RoundTripsAndMatchesOpenCvBothWays) {
  TempDir dir;
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    const cv::Mat m = Random(37, 53, type, static_cast<unsigned>(type));
    const std::string ours = EncodePng(m, 3);
    // Ours decodes ours, and OpenCV decodes ours, to the same pixels.
    EXPECT_TRUE(Same(DecodePng(ours, false, "m"), m)) << type;
    const std::vector<uchar> bytes(ours.begin(), ours.end());
    EXPECT_TRUE(Same(cv::imdecode(bytes, cv::IMREAD_UNCHANGED), m)) << type;
    // OpenCV's file, read by us, unchanged and as colour, equals cv::imread's.
    const std::string path = dir.File("cv_" + std::to_string(type) + ".png");
    ASSERT_TRUE(cv::imwrite(path, m));
    EXPECT_TRUE(Same(ReadPngUnchanged(path), cv::imread(path, cv::IMREAD_UNCHANGED))) << type;
    EXPECT_TRUE(Same(ReadPngColor(path), cv::imread(path, cv::IMREAD_COLOR))) << type;
  }
}

TEST(Png, ReadsTheRealKittiImage) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/object_sample/000008.png";
  const cv::Mat ours = ReadPngColor(path);
  EXPECT_EQ(ours.size(), cv::Size(1242, 375));
  EXPECT_TRUE(Same(ours, cv::imread(path, cv::IMREAD_COLOR)));
}

TEST(Png, BadFilesAreNamed) {
  TempDir dir;
  ExpectInputError([&] { ReadPngColor(dir.File("none.png")); }, dir.File("none.png") + ":",
                   "cannot open");
  const std::string text = dir.Write("text.png", "not an image at all");
  ExpectInputError([&] { ReadPngColor(text); }, text + ":", "is not a PNG image");
  std::string png = EncodePng(Random(20, 20, CV_8UC3, 1));
  const std::string cut = dir.Write("cut.png", png.substr(0, png.size() / 2));
  ExpectInputError([&] { ReadPngUnchanged(cut); }, cut + ":", "is not a valid PNG");
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32F)), std::invalid_argument);
}

TEST(Jpeg, DecodesCloseToTheImage) {
  cv::Mat m(64, 96, CV_8UC3);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) m.at<cv::Vec3b>(r, c) = cv::Vec3b(c * 2, r * 3, 128);
  }
  const std::string jpeg = EncodeJpeg(m, 95);
  const cv::Mat back = cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), m.size());
  EXPECT_LT(cv::norm(back, m, cv::NORM_L1) / static_cast<double>(m.total() * 3), 2.0);  // BGR kept
  EXPECT_THROW(EncodeJpeg(cv::Mat(4, 4, CV_16UC1)), std::invalid_argument);
}

}  // namespace
}  // namespace idvo::image
