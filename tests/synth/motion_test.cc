#include "synth/motion.h"

#include "common/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo::synth {
namespace {

TEST(Path, CurvatureIsContinuousAndTurnsAreRealistic) {
  Rng rng(3);
  const Path path = Path::Generate(3000.0, PathOptions{}, &rng);
  ASSERT_GE(path.length_m(), 3000.0);
  double max_jump = 0.0, max_curvature = 0.0;
  for (size_t i = 1; i < path.points().size(); ++i) {
    max_jump =
        std::max(max_jump, std::abs(path.points()[i].curvature - path.points()[i - 1].curvature));
    max_curvature = std::max(max_curvature, std::abs(path.points()[i].curvature));
    // Arc length and position agree: samples are kPathSpacingM apart.
    EXPECT_NEAR((path.points()[i].xy - path.points()[i - 1].xy).norm(), kPathSpacingM, 1e-9);
  }
  // Clothoid ramps: the curvature changes by at most (1/11 m) / 6 m per metre.
  EXPECT_LE(max_jump, kPathSpacingM / (11.0 * 6.0) + 1e-12);
  EXPECT_LE(max_curvature, 1.0 / 11.0 + 1e-12);
  EXPECT_FALSE(path.junction_starts().empty());
}

TEST(Path, HeadingFollowsTheCurvature) {
  Rng rng(4);
  const Path path = Path::Generate(1500.0, PathOptions{}, &rng);
  for (size_t i = 1; i < path.points().size(); i += 37) {
    const auto& a = path.points()[i - 1];
    const auto& b = path.points()[i];
    const Eigen::Vector2d step = (b.xy - a.xy) / kPathSpacingM;
    EXPECT_NEAR(std::atan2(step.y(), step.x()),
                std::remainder(0.5 * (a.heading_rad + b.heading_rad), 2 * kPi), 1e-6);
  }
}

class DriveMotionBounds : public ::testing::TestWithParam<uint64_t> {};

TEST_P(DriveMotionBounds, SpeedAccelerationJerkAndYawRateStayRoadLike) {
  const DriveMotion drive = DriveMotion::Generate(150.0, GetParam(), MotionOptions{});
  double max_speed = 0, max_accel = 0, max_lateral = 0, max_jerk = 0, max_yaw_rate = 0;
  double previous_accel = 0;
  for (double t = 0.0; t <= 150.0; t += 0.01) {
    const VehicleState s = drive.At(t);
    EXPECT_GE(s.speed_mps, 0.0);
    max_speed = std::max(max_speed, s.speed_mps);
    max_accel = std::max(max_accel, std::abs(s.accel_mps2));
    max_lateral = std::max(max_lateral, std::abs(s.speed_mps * s.speed_mps * s.curvature));
    max_yaw_rate = std::max(max_yaw_rate, std::abs(s.angular_rate_body.z()));
    // Jerk from the sampled acceleration (includes the small step where a stop begins).
    if (t > 0) max_jerk = std::max(max_jerk, std::abs(s.accel_mps2 - previous_accel) / 0.01);
    previous_accel = s.accel_mps2;
  }
  EXPECT_LE(max_speed, 15.0);
  EXPECT_GT(max_speed, 7.0);
  EXPECT_LE(max_accel, 3.0);
  EXPECT_LE(max_lateral, 2.5);
  EXPECT_LE(max_jerk, 2.0);
  EXPECT_LE(max_yaw_rate, 0.6);  // rad/s: ~34 deg/s at most, a tight urban turn
  EXPECT_GE(drive.stops().size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DriveMotionBounds, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(DriveMotion, StopsLastSeveralSecondsAndAreStatic) {
  const DriveMotion drive = DriveMotion::Generate(200.0, 11, MotionOptions{});
  ASSERT_GE(drive.stops().size(), 2u);
  for (const StopInterval& stop : drive.stops()) {
    EXPECT_GE(stop.end_s - stop.begin_s, 3.0);
    EXPECT_LE(stop.end_s - stop.begin_s, 6.0);
    const Pose at_start = drive.At(stop.begin_s + 1e-6).WorldFromImu();
    for (double t = stop.begin_s + 0.05; t < stop.end_s; t += 0.1) {
      EXPECT_EQ(drive.At(t).WorldFromImu(), at_start) << t;
      EXPECT_EQ(drive.At(t).speed_mps, 0.0);
    }
    // And the vehicle really moves again afterwards.
    EXPECT_GT(drive.At(stop.end_s + 3.0).speed_mps, 0.5);
  }
}

TEST(DriveMotion, JunctionTurnsReachUrbanYawRates) {
  // A drive whose path has a junction turn within reach: its yaw rate peaks well above a
  // gentle curve's.
  for (uint64_t seed = 1; seed < 40; ++seed) {
    const DriveMotion drive = DriveMotion::Generate(120.0, seed, MotionOptions{});
    const double end_s = drive.At(120.0).s_m;
    bool junction = false;
    for (double s : drive.path().junction_starts())
      junction = junction || (s > drive.options().start_s_m + 20 && s + 30 < end_s);
    if (!junction) continue;
    double max_yaw_rate = 0;
    for (double t = 0; t < 120.0; t += 0.05)
      max_yaw_rate = std::max(max_yaw_rate, std::abs(drive.At(t).angular_rate_body.z()));
    EXPECT_GT(max_yaw_rate, 0.2) << "seed " << seed;
    return;
  }
  FAIL() << "no seed produced a junction turn";
}

TEST(DriveMotion, StateIsConsistentWithItsDerivatives) {
  const DriveMotion drive = DriveMotion::Generate(60.0, 21, MotionOptions{});
  for (double t = 1.0; t < 59.0; t += 2.3) {
    const VehicleState s = drive.At(t);
    const double h = 1e-3;
    const VehicleState a = drive.At(t - h), b = drive.At(t + h);
    // Velocity is the derivative of position; yaw rate of the heading.
    const Eigen::Vector3d velocity = (b.position - a.position) / (2 * h);
    EXPECT_NEAR((velocity - s.velocity_world).norm(), 0.0, 2e-2) << t;
    EXPECT_NEAR((b.speed_mps - a.speed_mps) / (2 * h), s.accel_mps2, 5e-2) << t;
  }
}

TEST(DriveMotion, SameSeedSameDrive) {
  const DriveMotion a = DriveMotion::Generate(30.0, 5, MotionOptions{});
  const DriveMotion b = DriveMotion::Generate(30.0, 5, MotionOptions{});
  const DriveMotion c = DriveMotion::Generate(30.0, 6, MotionOptions{});
  EXPECT_EQ(a.At(17.3).WorldFromImu(), b.At(17.3).WorldFromImu());
  EXPECT_NE(a.At(17.3).WorldFromImu(), c.At(17.3).WorldFromImu());
}

TEST(DriveMotion, NoStopsWhenDisabled) {
  MotionOptions options;
  options.stop_interval_s = 0;
  EXPECT_TRUE(DriveMotion::Generate(100.0, 3, options).stops().empty());
}

TEST(FrameTimes, TenHertzWithKittiLikeJitter) {
  const std::vector<double> t = FrameTimes(2000, 9);
  double sum = 0, sum2 = 0;
  for (size_t k = 1; k < t.size(); ++k) {
    const double dt = t[k] - t[k - 1];
    EXPECT_GT(dt, 0.1);
    EXPECT_LT(dt, 0.108);
    sum += dt;
    sum2 += dt * dt;
  }
  const double n = static_cast<double>(t.size() - 1);
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.1036, 1e-4);
  EXPECT_GT(sd, 2e-4);
  EXPECT_LT(sd, 1e-3);
  EXPECT_EQ(t.front(), 0.0);
}

}  // namespace
}  // namespace idvo::synth
