#include "synth/motion.h"

#include "common/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace idvo::synth {
namespace {

TEST(Path, CurvatureIsContinuousAndTurnsAreRealistic) {
  Rng rng(3);
  const PathOptions o;
  const Path path = Path::Generate(3000.0, o, &rng);
  ASSERT_GE(path.length_m(), 3000.0);
  double max_jump = 0.0, max_curvature = 0.0;
  for (size_t i = 1; i < path.points().size(); ++i) {
    max_jump =
        std::max(max_jump, std::abs(path.points()[i].curvature - path.points()[i - 1].curvature));
    max_curvature = std::max(max_curvature, std::abs(path.points()[i].curvature));
    // Arc length and position agree: samples are kPathSpacingM apart.
    EXPECT_NEAR((path.points()[i].xy - path.points()[i - 1].xy).norm(), kPathSpacingM, 1e-9);
  }
  // The meander's three sinusoids: at most sqrt(2/3) * rms each, and as steep as the shortest
  // wavelength makes them.
  const double meander = 3.0 * std::sqrt(2.0 / 3.0) * o.meander_curvature;
  const double meander_slope = meander * 2.0 * kPi / o.meander_wavelength_min_m;
  // Clothoid ramps: the curvature changes by at most (1/7 m) / 6 m per metre, plus the meander.
  EXPECT_LE(max_jump, kPathSpacingM * (1.0 / (o.junction_radius_min_m * 6.0) + meander_slope));
  EXPECT_LE(max_curvature, 1.0 / o.junction_radius_min_m + meander + 1e-12);
  EXPECT_GT(max_curvature, 1.0 / o.junction_radius_max_m);
  EXPECT_FALSE(path.junction_starts().empty());
}

// The heading stays within max_heading_change_deg of the first one, so that the street never
// winds back onto itself: points far apart along the path are far apart in the plane too.
TEST(Path, NeverWindsBackOntoItself) {
  const PathOptions o;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    Rng rng(seed);
    const Path path = Path::Generate(2000.0, o, &rng);
    const auto& p = path.points();
    double max_turn = 0.0;
    for (const PathPoint& q : p)
      max_turn = std::max(max_turn, std::abs(q.heading_rad - p[0].heading_rad));
    // The meander adds a few degrees to the bends' headings.
    EXPECT_LE(max_turn * kRadToDeg, o.max_heading_change_deg + 10.0) << "seed " << seed;
    double closest = 1e9;
    for (size_t i = 0; i < p.size(); i += 20) {
      for (size_t j = i + 1500; j < p.size(); j += 20) {  // 150 m or more further on
        closest = std::min(closest, (p[i].xy - p[j].xy).norm());
      }
    }
    EXPECT_GT(closest, 40.0) << "seed " << seed;
  }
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
  MotionOptions options;
  options.stop_interval_s = 40.0;  // a few stops within the drive
  const DriveMotion drive = DriveMotion::Generate(150.0, GetParam(), options);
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
  EXPECT_LE(max_speed, 25.0);
  EXPECT_GT(max_speed, 9.0);
  EXPECT_LE(max_accel, 2.6);
  EXPECT_LE(max_lateral, 3.0);
  EXPECT_LE(max_jerk, 2.0);
  EXPECT_LE(max_yaw_rate, 0.7);  // rad/s: ~40 deg/s at most, a tight urban corner
  EXPECT_GE(drive.stops().size(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DriveMotionBounds, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(DriveMotion, StopsLastSeveralSecondsAndAreStatic) {
  MotionOptions options;
  options.stop_interval_s = 40.0;
  const DriveMotion drive = DriveMotion::Generate(200.0, 11, options);
  ASSERT_GE(drive.stops().size(), 2u);
  for (const StopInterval& stop : drive.stops()) {
    EXPECT_GE(stop.end_s - stop.begin_s, options.stop_min_s);
    EXPECT_LE(stop.end_s - stop.begin_s, options.stop_max_s);
    const Pose at_start = drive.At(stop.begin_s + 1e-6).WorldFromImu();
    for (double t = stop.begin_s + 0.05; t < stop.end_s; t += 0.1) {
      EXPECT_EQ(drive.At(t).WorldFromImu(), at_start) << t;
      EXPECT_EQ(drive.At(t).speed_mps, 0.0);
    }
    // And the vehicle really moves again afterwards.
    EXPECT_GT(drive.At(stop.end_s + 3.0).speed_mps, 0.5);
  }
}

// The defaults were fitted to KITTI odometry ground truth (sequences 00-10, measured with
// bench/motion_stats.py from the poses at 0.1036 s): mean speed 9.2 m/s (95th percentile
// 14.5, highway stretches up to 26), mean |a| 0.66 m/s^2 over 0.5 s, yaw-rate spread
// 9.6 deg/s with 27 % of the frames turning faster than 5 deg/s, 1 % of the frames
// stationary. Sampled like KITTI, eight drives of 300 s stay in bands around those figures
// (these eight: mean speed 7.9 m/s with 1.9 % stationary; the demo's 200-frame drives of
// seeds 7 and 8-27: 8.9 m/s).
TEST(DriveMotion, DefaultsGiveKittiLikeStatistics) {
  std::vector<double> speed, yaw_rate_deg, accel;
  size_t stationary = 0;
  double max_speed = 0.0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const DriveMotion drive = DriveMotion::Generate(300.0, seed, MotionOptions{});
    double previous = -1.0;
    for (double t = 0.0; t < 300.0; t += 0.1036) {
      const VehicleState s = drive.At(t);
      speed.push_back(s.speed_mps);
      yaw_rate_deg.push_back(s.angular_rate_body.z() * kRadToDeg);
      max_speed = std::max(max_speed, s.speed_mps);
      stationary += s.speed_mps < 0.5;
      if (previous >= 0.0) accel.push_back(std::abs(s.speed_mps - previous) / 0.1036);
      previous = s.speed_mps;
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  std::vector<double> sorted = speed;
  std::sort(sorted.begin(), sorted.end());
  const double p95 = sorted[sorted.size() * 95 / 100];
  double yaw_sum2 = 0.0;
  size_t turning = 0;
  for (double w : yaw_rate_deg) {
    yaw_sum2 += w * w;
    turning += std::abs(w) > 5.0;
  }
  const double n = static_cast<double>(speed.size());
  const double yaw_rate_sd = std::sqrt(yaw_sum2 / n - std::pow(mean(yaw_rate_deg), 2));
  EXPECT_GT(mean(speed), 7.5);
  EXPECT_LT(mean(speed), 11.0);
  EXPECT_GT(p95, 12.5);
  EXPECT_LT(p95, 18.0);
  EXPECT_LE(max_speed, 25.0);
  EXPECT_GT(max_speed, 18.0);  // arterial stretches
  EXPECT_GT(mean(accel), 0.45);
  EXPECT_LT(mean(accel), 1.0);
  EXPECT_GT(yaw_rate_sd, 7.0);
  EXPECT_LT(yaw_rate_sd, 13.0);
  EXPECT_GT(static_cast<double>(turning) / n, 0.18);
  EXPECT_LT(static_cast<double>(turning) / n, 0.36);
  EXPECT_GT(static_cast<double>(stationary) / n, 0.002);
  EXPECT_LT(static_cast<double>(stationary) / n, 0.04);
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
    // Velocity is the derivative of position; yaw rate of the heading. The path is linear
    // between samples 0.1 m apart, its heading too: in the tightest turns (1/7 m) the chord
    // and the interpolated heading differ by up to 0.007 rad.
    const Eigen::Vector3d velocity = (b.position - a.position) / (2 * h);
    EXPECT_NEAR((velocity - s.velocity_world).norm(), 0.0, 0.01 + 0.008 * s.speed_mps) << t;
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
