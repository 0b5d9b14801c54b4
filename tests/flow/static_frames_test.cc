#include "flow/static_frames.h"

#include "common/error.h"
#include "common/random.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace idvo::flow {
namespace {

// A textured 416x128 test image (smooth random blobs), shifted by (dx, dy) pixels.
cv::Mat Texture(double dx, double dy, uint64_t noise_seed = 0) {
  cv::Mat image(128, 416, CV_8U);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const double x = u - dx, y = v - dy;
      const double value = 128 + 50 * std::sin(0.21 * x) * std::cos(0.17 * y) +
                           30 * std::sin(0.05 * x + 0.11 * y) + 20 * std::cos(0.33 * x - 0.07 * y);
      image.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(value);
    }
  }
  if (noise_seed != 0) {
    Rng rng(noise_seed);
    for (int i = 0; i < image.rows * image.cols; ++i) {
      image.data[i] = cv::saturate_cast<uint8_t>(image.data[i] + rng.Normal());
    }
  }
  return image;
}

class MedianFlow : public ::testing::TestWithParam<FlowMethod> {};

TEST_P(MedianFlow, IdenticalFramesHaveNoFlow) {
  const cv::Mat a = Texture(0, 0);
  EXPECT_LT(MedianFlowMagnitude(a, a, GetParam()), 1e-3);
}

TEST_P(MedianFlow, SensorNoiseStaysBelowTheStaticThreshold) {
  EXPECT_LT(MedianFlowMagnitude(Texture(0, 0, 1), Texture(0, 0, 2), GetParam()),
            StaticOptions{}.threshold_px);
}

TEST_P(MedianFlow, MeasuresAKnownShift) {
  for (double shift : {0.5, 1.5, 3.0}) {
    const double measured = MedianFlowMagnitude(Texture(0, 0), Texture(shift, 0), GetParam());
    EXPECT_NEAR(measured, shift, 0.15 * shift + 0.05) << EnumName(GetParam()) << " shift " << shift;
  }
  EXPECT_NEAR(MedianFlowMagnitude(Texture(0, 0), Texture(0.0, 2.0), GetParam()), 2.0, 0.35);
}

TEST_P(MedianFlow, IsRobustToAMovingObject) {
  // A still background with one moving patch (a car) covering 15 % of the image.
  cv::Mat a = Texture(0, 0), b = Texture(0, 0);
  cv::rectangle(a, cv::Rect(100, 40, 80, 40), cv::Scalar(30), cv::FILLED);
  cv::rectangle(b, cv::Rect(110, 40, 80, 40), cv::Scalar(30), cv::FILLED);
  EXPECT_LT(MedianFlowMagnitude(a, b, GetParam()), StaticOptions{}.threshold_px);
}

INSTANTIATE_TEST_SUITE_P(Methods, MedianFlow,
                         ::testing::Values(FlowMethod::kDis, FlowMethod::kFarneback),
                         [](const auto& info) { return EnumName(info.param); });

TEST(FlowMethodName, RoundTripsAndRejectsUnknown) {
  EXPECT_EQ(ParseFlowMethodName(EnumName(FlowMethod::kDis)), FlowMethod::kDis);
  EXPECT_EQ(ParseFlowMethodName("farneback"), FlowMethod::kFarneback);
  EXPECT_THROW(ParseFlowMethodName("lucas-kanade"), InputError);
}

}  // namespace
}  // namespace idvo::flow
