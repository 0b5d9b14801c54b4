#pragma once

#include "common/geometry.h"
#include "synth/random.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace idvo::synth {

// The vehicle's path: a smooth plane curve built from straights, gentle curves and junction
// turns joined by clothoid ramps (curvature continuous, so yaw rate is continuous), sampled
// every `kPathSpacingM` of arc length. World frame: x east, y north, z up (a local tangent
// plane); the path is the ground track of the OXTS/IMU point.
struct PathPoint {
  double s_m = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;  // 0 = east, counter-clockwise positive (as OXTS yaw)
  double curvature = 0.0;    // 1/m, positive = turning left
};

inline constexpr double kPathSpacingM = 0.1;

struct PathOptions {
  double junction_share = 0.35;  // share of bends that are 90 deg junction turns
  double junction_radius_min_m = 11.0;
  double junction_radius_max_m = 16.0;
  double curve_radius_min_m = 50.0;
  double curve_radius_max_m = 250.0;
  double straight_min_m = 40.0;
  double straight_max_m = 200.0;
};

class Path {
 public:
  // A path of at least `length_m`, deterministic for `rng`.
  static Path Generate(double length_m, const PathOptions& options, Rng* rng);
  // A straight path along +x (tests).
  static Path Straight(double length_m);

  // Linear interpolation between samples; s is clamped to [0, length].
  PathPoint At(double s_m) const;
  double length_m() const { return points_.empty() ? 0.0 : points_.back().s_m; }
  const std::vector<PathPoint>& points() const { return points_; }
  // The cruise speed chosen for the stretch containing s (m/s), and the arc lengths at
  // which junction turns begin (for stops and scene layout).
  double CruiseSpeed(double s_m) const;
  const std::vector<double>& junction_starts() const { return junction_starts_; }

 private:
  std::vector<PathPoint> points_;
  std::vector<double> cruise_;  // per sample
  std::vector<double> junction_starts_;
};

struct MotionOptions {
  double max_speed_mps = 15.0;
  double min_cruise_mps = 7.0;
  double accel_limit_mps2 = 2.5;          // longitudinal, both signs
  double lateral_accel_limit_mps2 = 2.0;  // in curves: v^2 * curvature
  double jerk_limit_mps3 = 1.5;
  double stop_interval_s = 40.0;  // mean driving time between stops; 0 = no stops
  double stop_min_s = 3.0;        // stop duration range (static frames)
  double stop_max_s = 6.0;
  double imu_height_m = 0.93;             // OXTS unit above the road (KITTI's rig)
  double start_s_m = 60.0;                // the path begins this far behind the start, so
                                          // that the scene exists behind the vehicle too
  double pitch_per_accel = 0.006;         // rad per m/s^2: the body dips forward when braking
  double roll_per_lateral_accel = 0.008;  // rad per m/s^2: the body rolls out of a turn
  PathOptions path;
};

// The vehicle at one instant. Pose: world_from_imu = [Rz(yaw) Ry(pitch) Rx(roll) | p], the
// OXTS convention (yaw 0 = east; pitch positive = front down; roll positive = left side up).
struct VehicleState {
  double t_s = 0.0;
  double s_m = 0.0;
  double speed_mps = 0.0;
  double accel_mps2 = 0.0;  // dv/dt along the path
  double jerk_mps3 = 0.0;
  double curvature = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // IMU point, world
  double yaw = 0.0, pitch = 0.0, roll = 0.0;
  Eigen::Vector3d velocity_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_world = Eigen::Vector3d::Zero();        // kinematic, without gravity
  Eigen::Vector3d angular_rate_body = Eigen::Vector3d::Zero();  // rad/s in the IMU frame
  bool stopped = false;

  Eigen::Matrix3d Rotation() const;
  Pose WorldFromImu() const;
};

struct StopInterval {
  double begin_s = 0.0;
  double end_s = 0.0;
};

// A drive: the path and the speed profile along it, simulated at 10 ms with a jerk-limited,
// critically damped longitudinal controller (continuous jerk), braking ahead of curves and
// stops with a backward-pass speed limit.
class DriveMotion {
 public:
  static DriveMotion Generate(double duration_s, uint64_t seed, const MotionOptions& options);
  // For tests: a given path, no randomness in the speed plan beyond `seed`.
  static DriveMotion Simulate(Path path, double duration_s, uint64_t seed,
                              const MotionOptions& options);

  // Interpolated state at time t (cubic in s, linear in v and a).
  VehicleState At(double t_s) const;
  const Path& path() const { return path_; }
  double duration_s() const { return duration_s_; }
  const std::vector<StopInterval>& stops() const { return stops_; }
  bool IsStopped(double t_s) const;
  const MotionOptions& options() const { return options_; }

 private:
  VehicleState Kinematics(double t_s) const;  // At() without the angular rate

  Path path_;
  MotionOptions options_;
  double duration_s_ = 0.0;
  double dt_s_ = 0.01;
  std::vector<double> s_, v_, a_, j_;  // fine samples at dt
  std::vector<StopInterval> stops_;
};

// Camera frame times at KITTI's ~10 Hz: a period of 0.1036 s with Gaussian jitter
// (sigma 0.4 ms), strictly increasing, starting at 0.
std::vector<double> FrameTimes(size_t count, uint64_t seed);

}  // namespace idvo::synth
