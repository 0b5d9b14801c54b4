#include "flow/travel_direction.h"

#include "common/geometry.h"
#include "synth/motion.h"
#include "synth/render.h"
#include "synth/rig.h"
#include "synth/world.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

namespace idvo::flow {
namespace {

// Consecutive frames of a generated drive (KITTI's rig: camera 2 pitched about 1 degree below
// the direction of travel), rendered at 416x128 and stored at 208x64 as `idvo prepare` does
// (INTER_AREA), with the true translation direction of each pair.
struct Pair {
  cv::Mat a, b;
  std::array<double, 3> truth;
};

std::vector<Pair> GeneratedPairs(int count, cv::Matx33d* k) {
  synth::MotionOptions motion_options;
  motion_options.stop_interval_s = 0;
  const synth::DriveMotion motion = synth::DriveMotion::Generate(70.0, 5, motion_options);
  const synth::World world = synth::World::Build(motion, synth::SceneOptions{}, 55);
  const int width = 416, height = 128;
  const ingest::RawCalibration calib = synth::KittiLikeCalibration(width, height);
  const Eigen::Matrix3d intrinsics = calib.Intrinsics(2);
  // Halved as prepare scales it (SfMLearner's fx, cx *= w / W).
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*k)(r, c) = intrinsics(r, c) * (r < 2 ? 0.5 : 1.0);
  auto view = [&](double t, Pose* world_from_cam) {
    synth::Camera c;
    c.k = intrinsics;
    c.width = width;
    c.height = height;
    c.world_from_cam = synth::WorldFromCamera(calib, motion.At(t).WorldFromImu(), 2);
    *world_from_cam = c.world_from_cam;
    cv::Mat small, gray;
    cv::resize(synth::RenderView(world, world.CarsAt(t), c).bgr, small, cv::Size(208, 64), 0, 0,
               cv::INTER_AREA);
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    return gray;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < count; ++i) {
    const double t = 2.0 + 0.33 * i;
    Pose pa, pb;
    Pair p;
    p.a = view(t, &pa);
    p.b = view(t + 0.1036, &pb);
    const Pose rel = InverseRigid(pa) * pb;  // prev_from_curr
    p.truth = {rel(0, 3), rel(1, 3), rel(2, 3)};
    pairs.push_back(p);
  }
  return pairs;
}

// The estimate finds the camera's downward look (ty/tz ~ -0.019) that a network starting
// "straight ahead" misses: within 0.004 of the truth's median, and far from 0.
TEST(TravelDirection, RecoversTheCamerasPitchOnTheRigFromImagesAlone) {
  cv::Matx33d k;
  const std::vector<Pair> pairs = GeneratedPairs(200, &k);
  std::vector<std::array<double, 3>> estimates, truths;
  for (const Pair& p : pairs) {
    const auto d = PairTravelDirection(p.a, p.b, k, TravelDirectionOptions{});
    if (!d) continue;
    EXPECT_NEAR(std::hypot(std::hypot((*d)[0], (*d)[1]), (*d)[2]), 1.0, 1e-9);
    EXPECT_GT((*d)[2], 0.0);
    estimates.push_back(*d);
    truths.push_back(p.truth);
  }
  ASSERT_GE(estimates.size(), 10u) << "too few pairs gave a direction";
  const TravelDirection estimate = MedianTravelDirection(estimates);
  const TravelDirection truth = MedianTravelDirection(truths);
  EXPECT_LT(truth.y_over_z, -0.01) << "the rig is expected to look below the travel direction";
  std::printf("direction of travel over %zu pairs: tx/tz %.4f ty/tz %.4f (truth %.4f %.4f)\n",
              estimates.size(), estimate.x_over_z, estimate.y_over_z, truth.x_over_z,
              truth.y_over_z);
  EXPECT_NEAR(estimate.y_over_z, truth.y_over_z, 0.004);
  EXPECT_NEAR(estimate.x_over_z, truth.x_over_z, 0.01);
  EXPECT_EQ(estimate.pairs, estimates.size());
}

TEST(TravelDirection, GivesNothingWithoutMotionOrTexture) {
  cv::Matx33d k;
  const std::vector<Pair> pairs = GeneratedPairs(1, &k);
  EXPECT_FALSE(PairTravelDirection(pairs[0].a, pairs[0].a, k, TravelDirectionOptions{}));
  const cv::Mat flat(64, 208, CV_8U, cv::Scalar(90));  // no corners
  EXPECT_FALSE(PairTravelDirection(flat, flat, k, TravelDirectionOptions{}));
}

TEST(TravelDirection, MedianIsPerComponentAndEmptyMeansStraightAhead) {
  const TravelDirection none = MedianTravelDirection({});
  EXPECT_EQ(none.pairs, 0u);
  EXPECT_EQ(none.x_over_z, 0.0);
  EXPECT_EQ(none.y_over_z, 0.0);
  // tx/tz 0.1, 0.2, 0.9 (an outlier) -> 0.2; ty/tz -0.02, -0.01, -1 -> -0.02; an even count
  // takes the mean of the middle two.
  const TravelDirection three =
      MedianTravelDirection({{0.1, -0.02, 1}, {0.4, -0.02, 2}, {0.9, -1, 1}});
  EXPECT_DOUBLE_EQ(three.x_over_z, 0.2);
  EXPECT_DOUBLE_EQ(three.y_over_z, -0.02);
  const TravelDirection four =
      MedianTravelDirection({{0, -0.02, 1}, {0, -0.01, 1}, {0, -0.5, 1}, {0, -0.03, 1}});
  EXPECT_DOUBLE_EQ(four.y_over_z, -0.025);
  EXPECT_EQ(four.pairs, 4u);
}

}  // namespace
}  // namespace idvo::flow
