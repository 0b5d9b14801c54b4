#pragma once

#include "common/geometry.h"
#include "synth/random.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace idvo::synth {

// The vehicle's path: a smooth plane curve built from straights, gentle curves and junction
// turns joined by clothoid ramps (curvature continuous, so yaw rate is continuous), with a
// gentle meander (a few long sinusoids in curvature, as roads and lane keeping are never
// quite straight), sampled every `kPathSpacingM` of arc length. World frame: x east, y north,
// z up (a local tangent plane); the path is the ground track of the OXTS/IMU point.
struct PathPoint {
  double s_m = 0.0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;  // 0 = east, counter-clockwise positive (as OXTS yaw)
  double curvature = 0.0;    // 1/m, positive = turning left
};

inline constexpr double kPathSpacingM = 0.1;

// A sinusoid in arc length: amplitude * sin(wave_number * s + phase) (the road's meander, the
// wandering speed, road roughness).
struct ArcWave {
  double amplitude = 0.0;
  double wave_number = 0.0;  // rad/m
  double phase = 0.0;
};

// Defaults fitted to KITTI odometry ground truth (sequences 00-10; bench/motion_stats.py):
// mean speed ~9-10 m/s, a quarter of the frames turning faster than 5 deg/s.
struct PathOptions {
  double junction_share = 0.5;  // share of bends that are 90 deg junction turns
  double junction_radius_min_m = 7.0;
  double junction_radius_max_m = 14.0;
  double curve_angle_min_deg = 10.0;  // the other bends
  double curve_angle_max_deg = 90.0;
  double curve_radius_min_m = 15.0;  // log-uniform
  double curve_radius_max_m = 250.0;
  double curve_arc_max_m = 100.0;         // wide curves turn less: angle <= this / radius
  double max_heading_change_deg = 100.0;  // from the first heading, either way
  double straight_min_m = 25.0;
  double straight_max_m = 65.0;
  // Cruise speed of each stretch: urban, or (`fast_share` of the stretches) an arterial
  // road, with a long straight and a wide bend.
  double cruise_min_mps = 10.5;
  double cruise_max_mps = 15.5;
  double slow_share = 0.08;  // and `slow_share` a congested or narrow one
  double slow_cruise_min_mps = 4.0;
  double slow_cruise_max_mps = 7.0;
  double fast_share = 0.07;
  double fast_cruise_min_mps = 18.0;
  double fast_cruise_max_mps = 25.0;
  double fast_curve_radius_min_m = 300.0;
  double fast_curve_radius_max_m = 900.0;
  // The meander: rms curvature (1/m) of three sinusoids in arc length; 0 = none.
  double meander_curvature = 0.002;
  double meander_wavelength_min_m = 40.0;
  double meander_wavelength_max_m = 200.0;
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
  double max_speed_mps = 25.0;
  double accel_limit_mps2 = 2.5;          // longitudinal, both signs
  double lateral_accel_limit_mps2 = 3.0;  // in curves: v^2 * curvature
  double jerk_limit_mps3 = 1.5;
  // The speed wanders around each stretch's cruise speed: relative rms of two sinusoids in
  // arc length with wavelengths in the range (city traffic never holds a speed for long).
  double speed_fluctuation = 0.12;
  double speed_wavelength_min_m = 30.0;
  double speed_wavelength_max_m = 120.0;
  double stop_interval_s = 300.0;  // mean driving time between stops; 0 = no stops
  double stop_min_s = 2.0;         // stop duration range (static frames)
  double stop_max_s = 7.0;
  double imu_height_m = 0.93;             // OXTS unit above the road (KITTI's rig)
  double start_s_m = 60.0;                // the path begins this far behind the start, so
                                          // that the scene exists behind the vehicle too
  double pitch_per_accel = 0.006;         // rad per m/s^2: the body dips forward when braking
  double roll_per_lateral_accel = 0.008;  // rad per m/s^2: the body rolls out of a turn
  // Road roughness: body pitch and roll (rms, rad) as sinusoids in arc length with
  // wavelengths of a few metres, so that they shake faster with speed and freeze at a stop.
  double pitch_roughness_rad = 0.0012;
  double roll_roughness_rad = 0.0008;
  double roughness_wavelength_min_m = 3.0;
  double roughness_wavelength_max_m = 12.0;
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
  std::vector<ArcWave> pitch_waves_, roll_waves_;  // road roughness
};

// Camera frame times at KITTI's ~10 Hz: a period of 0.1036 s with Gaussian jitter
// (sigma 0.4 ms), strictly increasing, starting at 0.
std::vector<double> FrameTimes(size_t count, uint64_t seed);

}  // namespace idvo::synth
