#include "synth/motion.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>

namespace idvo::synth {
namespace {

constexpr double kDegToRadS = 3.14159265358979323846 / 180.0;

// `count` sinusoids whose sum has rms `rms`, wavelengths uniform in [min_m, max_m].
std::vector<ArcWave> RandomWaves(int count, double rms, double min_m, double max_m, Rng* rng) {
  std::vector<ArcWave> waves;
  if (rms <= 0.0) return waves;
  for (int i = 0; i < count; ++i) {
    ArcWave w;
    w.amplitude = rms * std::sqrt(2.0 / count);
    w.wave_number = 2.0 * kPi / rng->Uniform(min_m, max_m);
    w.phase = rng->Uniform(0.0, 2.0 * kPi);
    waves.push_back(w);
  }
  return waves;
}

double WaveSum(const std::vector<ArcWave>& waves, double s) {
  double sum = 0.0;
  for (const ArcWave& w : waves) sum += w.amplitude * std::sin(w.wave_number * s + w.phase);
  return sum;
}

// Appends samples with curvature k(u) + meander(s) for `length` metres; `curvature_at(u)`
// gets the distance u into the piece.
template <typename Fn>
void Extend(std::vector<PathPoint>* points, std::vector<double>* cruise,
            const std::vector<ArcWave>& meander, double length, double cruise_mps,
            Fn&& curvature_at) {
  const int steps = std::max(1, static_cast<int>(std::lround(length / kPathSpacingM)));
  const double s0 = points->back().s_m;
  for (int i = 1; i <= steps; ++i) {
    const PathPoint& prev = points->back();
    const double u_mid = (i - 0.5) * kPathSpacingM;
    const double k_mid = curvature_at(u_mid) + WaveSum(meander, s0 + u_mid);
    PathPoint next;
    next.s_m = prev.s_m + kPathSpacingM;
    // Midpoint rule on the heading: exact for constant curvature to O(ds^3).
    const double heading_mid = prev.heading_rad + 0.5 * kPathSpacingM * k_mid;
    next.heading_rad = prev.heading_rad + kPathSpacingM * k_mid;
    next.xy =
        prev.xy + kPathSpacingM * Eigen::Vector2d(std::cos(heading_mid), std::sin(heading_mid));
    next.curvature = curvature_at(i * kPathSpacingM) + WaveSum(meander, next.s_m);
    points->push_back(next);
    cruise->push_back(cruise_mps);
  }
}

// A bend turning by `angle` (signed) at radius `radius`, with clothoid ramps of `ramp` m.
void AddBend(std::vector<PathPoint>* points, std::vector<double>* cruise,
             const std::vector<ArcWave>& meander, double angle, double radius, double ramp,
             double cruise_mps) {
  const double k = (angle > 0 ? 1.0 : -1.0) / radius;
  // Two ramps turn by k * ramp together; the arc does the rest.
  ramp = std::min(ramp, std::abs(angle) * radius);
  const double arc = std::abs(angle) * radius - ramp;
  const double total = 2.0 * ramp + arc;
  Extend(points, cruise, meander, total, cruise_mps, [=](double u) {
    if (u < ramp) return k * u / ramp;
    if (u > ramp + arc) return k * std::max(0.0, total - u) / ramp;
    return k;
  });
}

}  // namespace

Path Path::Generate(double length_m, const PathOptions& options, Rng* rng) {
  const PathOptions& o = options;
  Path path;
  const std::vector<ArcWave> meander = RandomWaves(
      3, o.meander_curvature, o.meander_wavelength_min_m, o.meander_wavelength_max_m, rng);
  path.points_.push_back(PathPoint{});
  path.points_.front().heading_rad = rng->Uniform(-3.14159, 3.14159);
  path.points_.front().curvature = WaveSum(meander, 0.0);
  bool fast = false;
  auto draw_cruise = [&] {
    const double u = rng->Uniform();
    fast = u < o.fast_share;
    if (fast) return rng->Uniform(o.fast_cruise_min_mps, o.fast_cruise_max_mps);
    if (u < o.fast_share + o.slow_share) {
      return rng->Uniform(o.slow_cruise_min_mps, o.slow_cruise_max_mps);
    }
    return rng->Uniform(o.cruise_min_mps, o.cruise_max_mps);
  };
  double cruise = draw_cruise();
  path.cruise_.push_back(cruise);
  // A first straight long enough for the stretch behind the start (MotionOptions::start_s_m).
  Extend(&path.points_, &path.cruise_, meander, rng->Uniform(62.0, 85.0), cruise,
         [](double) { return 0.0; });
  // The bends turn either way, but the heading stays within `max_heading_change_deg` of the
  // first one (a bend that would leave that range turns the other way), so that the path
  // never winds back onto itself.
  const double heading0 = path.points_.front().heading_rad;
  const double max_turn = o.max_heading_change_deg * kDegToRadS;
  while (path.length_m() < length_m) {
    double sign = rng->Chance(0.5) ? 1.0 : -1.0;
    double angle = 0.0, radius = 0.0, ramp = 0.0;
    const bool junction = !fast && rng->Chance(o.junction_share);
    if (fast) {  // an arterial road bends wide
      angle = rng->Uniform(5.0, 30.0) * kDegToRadS;
      radius = rng->Uniform(o.fast_curve_radius_min_m, o.fast_curve_radius_max_m);
      ramp = 40.0;
    } else if (junction) {
      angle = 90.0 * kDegToRadS;
      radius = rng->Uniform(o.junction_radius_min_m, o.junction_radius_max_m);
      ramp = 6.0;
    } else {
      angle = rng->Uniform(o.curve_angle_min_deg, o.curve_angle_max_deg) * kDegToRadS;
      radius =
          std::exp(rng->Uniform(std::log(o.curve_radius_min_m), std::log(o.curve_radius_max_m)));
      angle = std::min(angle, o.curve_arc_max_m / radius);
      ramp = 20.0;
    }
    const double heading = path.points_.back().heading_rad - heading0;
    if (std::abs(heading + sign * angle) > max_turn) sign = -sign;
    if (junction) path.junction_starts_.push_back(path.length_m());
    AddBend(&path.points_, &path.cruise_, meander, sign * angle, radius, ramp, cruise);
    cruise = draw_cruise();
    const double straight = rng->Uniform(o.straight_min_m, o.straight_max_m);
    Extend(&path.points_, &path.cruise_, meander, fast ? 3.0 * straight : straight, cruise,
           [](double) { return 0.0; });
  }
  return path;
}

Path Path::Straight(double length_m) {
  Path path;
  path.points_.push_back(PathPoint{});
  path.cruise_.push_back(12.0);
  Extend(&path.points_, &path.cruise_, {}, length_m, 12.0, [](double) { return 0.0; });
  return path;
}

PathPoint Path::At(double s_m) const {
  assert(!points_.empty());
  const double u = std::clamp(s_m, 0.0, length_m()) / kPathSpacingM;
  const size_t i = std::min(static_cast<size_t>(u), points_.size() - 2);
  const double f = u - static_cast<double>(i);
  const PathPoint& a = points_[i];
  const PathPoint& b = points_[i + 1];
  PathPoint p;
  p.s_m = a.s_m + f * (b.s_m - a.s_m);
  p.xy = a.xy + f * (b.xy - a.xy);
  p.heading_rad = a.heading_rad + f * (b.heading_rad - a.heading_rad);
  p.curvature = a.curvature + f * (b.curvature - a.curvature);
  return p;
}

double Path::CruiseSpeed(double s_m) const {
  const size_t i =
      std::min(static_cast<size_t>(std::max(0.0, s_m) / kPathSpacingM), cruise_.size() - 1);
  return cruise_[i];
}

Eigen::Matrix3d VehicleState::Rotation() const {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Pose VehicleState::WorldFromImu() const { return MakePose(Rotation(), position); }

DriveMotion DriveMotion::Generate(double duration_s, uint64_t seed, const MotionOptions& options) {
  Rng rng(seed);
  Rng path_rng = rng.Fork();
  // Long enough for the drive at full speed plus what the cameras see beyond its end.
  Path path = Path::Generate(options.start_s_m + options.max_speed_mps * duration_s + 400.0,
                             options.path, &path_rng);
  return Simulate(std::move(path), duration_s, rng.Next(), options);
}

namespace {

// Where to stop: about every `stop_interval_s` of driving (at ~9.5 m/s on average); a stop
// that falls shortly before a junction turn moves to its stop line, the others stand for
// traffic lights and crossings. Returns (s, duration) pairs.
std::vector<std::pair<double, double>> PlanStops(const Path& p, const MotionOptions& options,
                                                 Rng* rng) {
  std::vector<std::pair<double, double>> stops;
  if (options.stop_interval_s <= 0) return stops;
  const double spacing_m = options.stop_interval_s * 9.5;
  std::vector<double> candidates;
  for (double s = options.start_s_m + rng->Uniform(0.15, 1.0) * spacing_m; s < p.length_m() - 300.0;
       s += spacing_m * rng->Uniform(0.6, 1.4)) {
    double at = s;
    for (double junction : p.junction_starts()) {
      if (junction - 6.0 >= s && junction - 6.0 < s + 80.0) {
        at = junction - 6.0;
        break;
      }
    }
    candidates.push_back(at);
  }
  double last = -1e9;
  for (double s : candidates) {
    if (s < options.start_s_m + 25.0 || s - last < 60.0) continue;
    stops.emplace_back(s, rng->Uniform(options.stop_min_s, options.stop_max_s));
    last = s;
  }
  return stops;
}

// Speed limits along the path: the stretch's cruise speed, wandering by `speed_fluctuation`,
// and curves (v^2 k <= a_lat, with a margin for the controller's lag); a backward pass makes
// the profile reachable with comfortable braking.
class SpeedLimits {
 public:
  SpeedLimits(const Path& p, const MotionOptions& options, Rng* rng)
      : n_(p.points().size()), a_brake_(0.6 * options.accel_limit_mps2), limit_(n_) {
    const std::vector<ArcWave> wander =
        RandomWaves(2, options.speed_fluctuation, options.speed_wavelength_min_m,
                    options.speed_wavelength_max_m, rng);
    for (size_t i = 0; i < n_; ++i) {
      const PathPoint& point = p.points()[i];
      const double k = std::abs(point.curvature);
      const double curve = k > 1e-6 ? std::sqrt(0.8 * options.lateral_accel_limit_mps2 / k) : 1e9;
      const double cruise =
          p.CruiseSpeed(point.s_m) * std::max(0.3, 1.0 + WaveSum(wander, point.s_m));
      // 3 % below the maximum: the jerk-limited response may still overshoot a little.
      limit_[i] = std::min({0.97 * options.max_speed_mps, cruise, curve});
    }
    local_limit_ = limit_;  // before the backward pass
    for (size_t i = n_ - 1; i-- > 0;) {
      limit_[i] = std::min(
          limit_[i], std::sqrt(limit_[i + 1] * limit_[i + 1] + 2.0 * a_brake_ * kPathSpacingM));
    }
  }

  double a_brake() const { return a_brake_; }

  // The deceleration needed now to be down to every local limit ahead by the time it is
  // reached (v^2 - limit^2) / 2d, over the distance such a braking could take: a feed-forward
  // term, so that the lagging, jerk-limited response still brakes in time for a bend.
  double BrakingNeeded(double s, double v) const {
    const size_t i0 = Index(s);
    const double horizon = v * v / (2.0 * 0.5 * a_brake_) + 5.0;
    const size_t i1 = std::min(n_ - 1, i0 + static_cast<size_t>(horizon / kPathSpacingM));
    double needed = 0.0;
    for (size_t i = i0 + 1; i <= i1; i += 2) {
      const double d = static_cast<double>(i - i0) * kPathSpacingM;
      needed = std::max(needed, (v * v - local_limit_[i] * local_limit_[i]) / (2.0 * d));
    }
    return needed;
  }

  // The lowest limit between here and `ahead` metres on: never speed up while a slower
  // stretch (the rest of a curve) is still ahead.
  double LimitOver(double s, double ahead) const {
    const size_t i0 = Index(s);
    const size_t i1 = Index(s + ahead);
    double lowest = limit_[i0];
    for (size_t i = i0 + 1; i <= i1; ++i) lowest = std::min(lowest, limit_[i]);
    return lowest;
  }

 private:
  size_t Index(double s) const {
    return std::min(n_ - 1, static_cast<size_t>(std::max(0.0, s) / kPathSpacingM));
  }

  size_t n_;
  double a_brake_;
  std::vector<double> limit_, local_limit_;
};

// A stop as one smooth manoeuvre: a quintic s(u) = c1 u + ... + c5 u^5 from the current
// (s, v, a) to rest `distance` on (v = a = 0) in `duration`.
struct StopProfile {
  double c[6] = {0, 0, 0, 0, 0, 0};
  double duration = 0.0;

  // s0 + s(u), summed from s0 on.
  double Position(double s0, double u) const {
    return s0 + c[1] * u + c[2] * u * u + c[3] * u * u * u + c[4] * u * u * u * u +
           c[5] * u * u * u * u * u;
  }
  double Speed(double u) const {
    return c[1] + 2 * c[2] * u + 3 * c[3] * u * u + 4 * c[4] * u * u * u + 5 * c[5] * u * u * u * u;
  }
  double Accel(double u) const {
    return 2 * c[2] + 6 * c[3] * u + 12 * c[4] * u * u + 20 * c[5] * u * u * u;
  }
  double Jerk(double u) const { return 6 * c[3] + 24 * c[4] * u + 60 * c[5] * u * u; }
};

// The stop profile of the gentlest jerk that never goes backwards, stays within the
// acceleration limit and is never faster than a bend on the way allows; none if none does.
std::optional<StopProfile> PlanStopProfile(double s, double v, double a, double distance,
                                           const SpeedLimits& limits,
                                           const MotionOptions& options) {
  double best_jerk = 1e9;
  StopProfile best;
  for (double factor = 1.4; factor <= 6.0; factor += 0.05) {
    const double T = factor * distance / std::max(v, 0.1);
    // s = c0 + c1 u + ... + c5 u^5 with c0 = 0, c1 = v, c2 = a / 2; end: s = D, s' = s'' = 0.
    const double c1 = v, c2 = 0.5 * a;
    const double r0 = distance - c1 * T - c2 * T * T, r1 = -c1 - 2 * c2 * T, r2 = -2 * c2;
    const double T3 = T * T * T, T4 = T3 * T, T5 = T4 * T;
    const double c3 = (10 * r0 - 4 * r1 * T + 0.5 * r2 * T * T) / T3;
    const double c4 = (-15 * r0 + 7 * r1 * T - r2 * T * T) / T4;
    const double c5 = (6 * r0 - 3 * r1 * T + 0.5 * r2 * T * T) / T5;
    double max_jerk = 0.0, max_accel = 0.0, min_speed = 1e9;
    bool within_limits = true;  // never faster than a bend on the way allows
    for (int k = 0; k <= 100; ++k) {
      const double u = T * k / 100.0;
      const double speed =
          c1 + 2 * c2 * u + 3 * c3 * u * u + 4 * c4 * u * u * u + 5 * c5 * u * u * u * u;
      const double at =
          s + c1 * u + c2 * u * u + c3 * u * u * u + c4 * u * u * u * u + c5 * u * u * u * u * u;
      min_speed = std::min(min_speed, speed);
      within_limits = within_limits && speed <= limits.LimitOver(at, 0.0) + 0.05;
      max_accel = std::max(max_accel,
                           std::abs(2 * c2 + 6 * c3 * u + 12 * c4 * u * u + 20 * c5 * u * u * u));
      max_jerk = std::max(max_jerk, std::abs(6 * c3 + 24 * c4 * u + 60 * c5 * u * u));
    }
    if (min_speed < -1e-9 || max_accel > 0.9 * options.accel_limit_mps2 || !within_limits) {
      continue;
    }
    if (max_jerk < best_jerk) {
      best_jerk = max_jerk;
      best.duration = T;
      const double c[6] = {0.0, c1, c2, c3, c4, c5};
      std::copy(c, c + 6, best.c);
    }
  }
  if (best_jerk < 1e9) return best;
  return std::nullopt;
}

}  // namespace

DriveMotion DriveMotion::Simulate(Path path, double duration_s, uint64_t seed,
                                  const MotionOptions& options) {
  DriveMotion drive;
  drive.path_ = std::move(path);
  drive.options_ = options;
  drive.duration_s_ = duration_s;
  Rng rng(seed);
  {
    Rng roughness = rng.Fork();
    drive.pitch_waves_ =
        RandomWaves(3, options.pitch_roughness_rad, options.roughness_wavelength_min_m,
                    options.roughness_wavelength_max_m, &roughness);
    drive.roll_waves_ =
        RandomWaves(3, options.roll_roughness_rad, options.roughness_wavelength_min_m,
                    options.roughness_wavelength_max_m, &roughness);
  }
  const std::vector<std::pair<double, double>> stops = PlanStops(drive.path_, options, &rng);
  const SpeedLimits limits(drive.path_, options, &rng);

  const double dt = drive.dt_s_;
  const double omega = 2.2;  // rad/s: bandwidth of the acceleration response
  // The drive starts at cruising speed (a recording starts with the car already moving), slow
  // enough for a bend just ahead.
  double s = options.start_s_m, v = limits.LimitOver(s, 60.0) * rng.Uniform(0.85, 1.0);
  double a = 0.0, j = 0.0;
  size_t next_stop = 0;
  double stopped_until = -1.0;
  std::optional<StopProfile> braking;  // the stop manoeuvre under way
  double brake_t0 = 0.0, brake_s0 = 0.0;

  const size_t steps = static_cast<size_t>(std::ceil((duration_s + 1.0) / dt)) + 1;
  for (size_t step = 0; step < steps; ++step) {
    const double t = static_cast<double>(step) * dt;
    drive.s_.push_back(s);
    drive.v_.push_back(v);
    drive.a_.push_back(a);
    drive.j_.push_back(j);
    if (t < stopped_until) continue;  // standing still: s, v, a, j stay as they are (0)
    if (stopped_until >= 0.0) {
      stopped_until = -1.0;
      ++next_stop;
    }
    const double t_next = t + dt;
    if (braking) {
      const double u = std::min(t_next - brake_t0, braking->duration);
      s = braking->Position(brake_s0, u);
      v = braking->Speed(u);
      a = braking->Accel(u);
      j = braking->Jerk(u);
      if (t_next - brake_t0 >= braking->duration) {
        braking.reset();
        v = a = j = 0.0;
        const double duration = stops[next_stop].second;
        drive.stops_.push_back({t_next, t_next + duration});
        stopped_until = t_next + duration;
      }
      continue;
    }
    if (next_stop < stops.size()) {
      // Start braking where a gentle (~0.8 m/s^2 on average) stop needs the remaining distance.
      const double distance = stops[next_stop].first - s;
      if (distance <= v * v / 1.6 + 1.2 * v + 4.0 && distance > 0.5) {
        braking = PlanStopProfile(s, v, a, distance, limits, options);
        brake_t0 = t;
        brake_s0 = s;
      }
      if (braking) {
        --step;  // redo this step on the planned profile (the sample was already pushed)
        drive.s_.pop_back();
        drive.v_.pop_back();
        drive.a_.pop_back();
        drive.j_.pop_back();
        continue;
      }
      if (distance <= 0.5) ++next_stop;  // passed it (planning failed): skip this stop
    }
    // Look ahead by the response time so braking for curves starts early enough.
    double target = limits.LimitOver(s, v * 2.0);
    // Ease off before a stop so that its braking manoeuvre does not begin mid-acceleration.
    if (next_stop < stops.size())
      target = std::min(target, std::sqrt(2.0 * std::max(0.0, stops[next_stop].first - s)));
    // Aim with the speed the vehicle will have once its acceleration has been ramped to zero
    // at the jerk limit (v + a|a| / 2j), so that it does not overshoot the target.
    const double settled = v + a * std::abs(a) / (2.0 * options.jerk_limit_mps3);
    double desired = 0.9 * (target - settled);
    const double needed = limits.BrakingNeeded(s, v);
    if (needed > 0.5 * limits.a_brake()) desired = std::min(desired, -1.3 * needed);
    desired = std::clamp(desired, -options.accel_limit_mps2, options.accel_limit_mps2);
    const double snap = omega * omega * (desired - a) - 2.0 * omega * j;
    j = std::clamp(j + snap * dt, -options.jerk_limit_mps3, options.jerk_limit_mps3);
    a = std::clamp(a + j * dt, -options.accel_limit_mps2, options.accel_limit_mps2);
    v += a * dt;
    s += v * dt;
    if (v < 0.0) {
      v = 0.0;
      a = std::max(a, 0.0);
      j = std::max(j, 0.0);
    }
  }
  return drive;
}

bool DriveMotion::IsStopped(double t_s) const {
  for (const StopInterval& stop : stops_) {
    if (t_s >= stop.begin_s && t_s < stop.end_s) return true;
  }
  return false;
}

VehicleState DriveMotion::At(double t_s) const {
  VehicleState state = Kinematics(t_s);
  // Body angular rate by a central difference of the attitude (O(h^2), h = 1 ms).
  const double h = 1e-3;
  const Eigen::Matrix3d before = Kinematics(t_s - h).Rotation();
  const Eigen::Matrix3d after = Kinematics(t_s + h).Rotation();
  state.angular_rate_body = RotationLog(before.transpose() * after) / (2.0 * h);
  return state;
}

VehicleState DriveMotion::Kinematics(double t_s) const {
  VehicleState state;
  state.t_s = t_s;
  const double u = std::clamp(t_s / dt_s_, 0.0, static_cast<double>(s_.size() - 2));
  const size_t i = static_cast<size_t>(u);
  const double f = u - static_cast<double>(i);
  // Cubic Hermite in s (with v as its slope); linear in v, a, j.
  const double h = dt_s_;
  const double f2 = f * f, f3 = f2 * f;
  // Written relative to s_i so that a standing vehicle (equal s, zero v) stays exactly put.
  state.s_m = s_[i] + (-2 * f3 + 3 * f2) * (s_[i + 1] - s_[i]) +
              h * ((f3 - 2 * f2 + f) * v_[i] + (f3 - f2) * v_[i + 1]);
  state.speed_mps = v_[i] + f * (v_[i + 1] - v_[i]);
  state.accel_mps2 = a_[i] + f * (a_[i + 1] - a_[i]);
  state.jerk_mps3 = j_[i] + f * (j_[i + 1] - j_[i]);
  state.stopped = IsStopped(t_s);
  if (state.stopped) state.speed_mps = state.accel_mps2 = state.jerk_mps3 = 0.0;

  const PathPoint point = path_.At(state.s_m);
  state.curvature = point.curvature;
  state.position = Eigen::Vector3d(point.xy.x(), point.xy.y(), options_.imu_height_m);
  state.yaw = point.heading_rad;
  const double lateral = state.speed_mps * state.speed_mps * point.curvature;
  state.pitch = -options_.pitch_per_accel * state.accel_mps2 + WaveSum(pitch_waves_, state.s_m);
  state.roll = options_.roll_per_lateral_accel * lateral + WaveSum(roll_waves_, state.s_m);
  const Eigen::Vector2d tangent(std::cos(point.heading_rad), std::sin(point.heading_rad));
  const Eigen::Vector2d normal(-tangent.y(), tangent.x());
  state.velocity_world << state.speed_mps * tangent, 0.0;
  state.accel_world << state.accel_mps2 * tangent + lateral * normal, 0.0;
  return state;
}

std::vector<double> FrameTimes(size_t count, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> times(count);
  for (size_t k = 0; k < count; ++k) {
    const double jitter = k == 0 ? 0.0 : std::clamp(0.0004 * rng.Normal(), -0.0015, 0.0015);
    times[k] = 0.1036 * static_cast<double>(k) + jitter;
  }
  return times;
}

}  // namespace idvo::synth
