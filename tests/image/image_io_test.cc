// PNG and JPEG without imgcodecs: the same pixels as OpenCV's codecs, both ways.
#include "image/image_io.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <map>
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

// Every filter and strategy is lossless, and OpenCV reads each; on a smooth gradient with
// noise (a photograph's statistics), Paeth rows with Huffman coding alone beat no filter.
TEST(Png, EveryFilterAndStrategyRoundTrips) {
  using Filter = PngEncoding::Filter;
  using Strategy = PngEncoding::Strategy;
  cv::Mat photo(64, 96, CV_8UC3);
  cv::RNG rng(3);
  for (int r = 0; r < photo.rows; ++r) {
    for (int c = 0; c < photo.cols; ++c) {
      for (int k = 0; k < 3; ++k) {
        photo.at<cv::Vec3b>(r, c)[k] =
            cv::saturate_cast<uchar>(40 + r + c + 20 * k + rng.gaussian(3.0));
      }
    }
  }
  std::map<std::pair<int, int>, size_t> sizes;
  for (const cv::Mat& m : {photo, Random(37, 53, CV_16UC1, 5), Random(20, 30, CV_8UC1, 6)}) {
    for (Filter filter : {Filter::kAdaptive, Filter::kNone, Filter::kSub, Filter::kUp,
                          Filter::kAverage, Filter::kPaeth}) {
      for (Strategy strategy : {Strategy::kDefault, Strategy::kHuffmanOnly, Strategy::kRle}) {
        PngEncoding encoding;
        encoding.filter = filter;
        encoding.strategy = strategy;
        const std::string bytes = EncodePng(m, encoding);
        EXPECT_TRUE(Same(DecodePng(bytes, false, "m"), m));
        const std::vector<uchar> buffer(bytes.begin(), bytes.end());
        EXPECT_TRUE(Same(cv::imdecode(buffer, cv::IMREAD_UNCHANGED), m));
        if (m.data == photo.data) {
          sizes[{static_cast<int>(filter), static_cast<int>(strategy)}] = bytes.size();
        }
      }
    }
  }
  EXPECT_LT((sizes[{static_cast<int>(Filter::kPaeth), static_cast<int>(Strategy::kHuffmanOnly)}]),
            (sizes[{static_cast<int>(Filter::kNone), static_cast<int>(Strategy::kHuffmanOnly)}]));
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

uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void PutBigEndian(std::string* s, size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k)
    (*s)[at + static_cast<size_t>(k)] = static_cast<char>(v >> (24 - 8 * k));
}

// A valid header (CRC and all) claiming 100000 x 100000 pixels in a file of a few hundred bytes
// is refused before the 30 GB it claims are allocated; an image that truly compresses that well
// (all zeros, close to deflate's 1032:1) still decodes.
TEST(Png, AHeaderClaimingMorePixelsThanTheFileCanHoldIsRefused) {
  TempDir dir;
  std::string png = EncodePng(Random(8, 8, CV_8UC3, 2));
  PutBigEndian(&png, 16, 100000);  // IHDR data starts at 16: width, then height
  PutBigEndian(&png, 20, 100000);
  PutBigEndian(&png, 29, Crc32(png.substr(12, 17)));
  const std::string huge = dir.Write("huge.png", png);
  ExpectInputError([&] { ReadPngColor(huge); }, huge + ":",
                   "its header claims 100000x100000 pixels, more than its");
  const cv::Mat zeros = cv::Mat::zeros(1500, 1500, CV_8UC3);
  const std::string flat = dir.Write("flat.png", EncodePng(zeros, 9));
  EXPECT_TRUE(Same(ReadPngColor(flat), zeros));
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
