#include "synth/synth.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/progress.h"
#include "common/version.h"
#include "image/image_io.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"
#include "synth/motion.h"
#include "synth/rig.h"
#include "synth/world.h"

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/concurrent_queue.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace idvo::synth {
namespace {

// Drive names of KITTI's Eigen test scenes that generated test drives take (so that split
// handling sees real names), and recording days for the others.
const char* const kTestScenes[] = {"2011_09_26_drive_0002", "2011_09_26_drive_0009",
                                   "2011_09_26_drive_0013", "2011_09_26_drive_0020",
                                   "2011_09_28_drive_0002", "2011_09_29_drive_0071",
                                   "2011_09_30_drive_0016", "2011_10_03_drive_0047"};
const char* const kDates[] = {"2011_09_26", "2011_09_28", "2011_09_29", "2011_09_30", "2011_10_03"};
constexpr int kTestSceneCount = 8;

uint64_t Mix(uint64_t seed, uint64_t salt) {
  Rng rng(seed ^ (salt * 0x9E3779B97F4A7C15ULL));
  return rng.Next();
}

std::string Format(const char* pattern, long long value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), pattern, value);
  return buffer;
}

std::string FormatPoseLine(const Pose& pose, const char* format) {
  std::string line;
  char buffer[48];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buffer, sizeof(buffer), format, pose(r, c));
      line += buffer;
      line += (r == 2 && c == 3) ? '\n' : ' ';
    }
  }
  return line;
}

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
int64_t DaysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

// OXTS packet for a vehicle state; positions enter the local tangent plane whose origin is
// the first frame's position at (lat0, lon0, alt0), inverting the devkit's Mercator mapping.
ingest::OxtsPacket MakeOxts(const VehicleState& state, const Eigen::Vector3d& origin_world,
                            double lat0, double lon0, double alt0) {
  const double r = ingest::kEarthRadiusM;
  const double scale = std::cos(lat0 * kPi / 180.0);
  const double mx0 = scale * lon0 * kPi * r / 180.0;
  const double my0 = scale * r * std::log(std::tan((90.0 + lat0) * kPi / 360.0));
  const Eigen::Vector3d local = state.position - origin_world;
  const double mx = mx0 + local.x(), my = my0 + local.y();
  ingest::OxtsPacket p;
  p.lon = mx * 180.0 / (kPi * r * scale);
  p.lat = 360.0 / kPi * std::atan(std::exp(my / (scale * r))) - 90.0;
  p.alt = alt0 + local.z();
  p.roll = state.roll;
  p.pitch = state.pitch;
  p.yaw = state.yaw;
  p.vn = state.velocity_world.y();
  p.ve = state.velocity_world.x();
  const Eigen::Matrix3d yaw_only =
      Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d v_surface = yaw_only.transpose() * state.velocity_world;
  p.vf = v_surface.x();
  p.vl = v_surface.y();
  p.vu = v_surface.z();
  // Accelerometers measure specific force: kinematic acceleration plus gravity's reaction.
  const Eigen::Vector3d specific = state.accel_world + Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Vector3d a_body = state.Rotation().transpose() * specific;
  const Eigen::Vector3d a_surface = yaw_only.transpose() * specific;
  p.ax = a_body.x();
  p.ay = a_body.y();
  p.az = a_body.z();
  p.af = a_surface.x();
  p.al = a_surface.y();
  p.au = a_surface.z();
  const Eigen::Vector3d w_surface =
      yaw_only.transpose() * state.Rotation() * state.angular_rate_body;
  p.wx = state.angular_rate_body.x();
  p.wy = state.angular_rate_body.y();
  p.wz = state.angular_rate_body.z();
  p.wf = w_surface.x();
  p.wl = w_surface.y();
  p.wu = w_surface.z();
  p.pos_accuracy = 0.02;
  p.vel_accuracy = 0.01;
  p.navstat = 4;
  p.numsats = 11;
  p.posmode = 6;
  p.velmode = 6;
  p.orimode = 6;
  return p;
}

const char* kOxtsDataFormat =
    "lat:   latitude of the oxts-unit (deg)\n"
    "lon:   longitude of the oxts-unit (deg)\n"
    "alt:   altitude of the oxts-unit (m)\n"
    "roll:  roll angle (rad),    0 = level, positive = left side up,      range: -pi   .. +pi\n"
    "pitch: pitch angle (rad),   0 = level, positive = front down,        range: -pi/2 .. +pi/2\n"
    "yaw:   heading (rad),       0 = east,  positive = counter clockwise, range: -pi   .. +pi\n"
    "vn:    velocity towards north (m/s)\n"
    "ve:    velocity towards east (m/s)\n"
    "vf:    forward velocity, i.e. parallel to earth-surface (m/s)\n"
    "vl:    leftward velocity, i.e. parallel to earth-surface (m/s)\n"
    "vu:    upward velocity, i.e. perpendicular to earth-surface (m/s)\n"
    "ax:    acceleration in x, i.e. in direction of vehicle front (m/s^2)\n"
    "ay:    acceleration in y, i.e. in direction of vehicle left (m/s^2)\n"
    "az:    acceleration in z, i.e. in direction of vehicle top (m/s^2)\n"
    "af:    forward acceleration (m/s^2)\n"
    "al:    leftward acceleration (m/s^2)\n"
    "au:    upward acceleration (m/s^2)\n"
    "wx:    angular rate around x (rad/s)\n"
    "wy:    angular rate around y (rad/s)\n"
    "wz:    angular rate around z (rad/s)\n"
    "wf:    angular rate around forward axis (rad/s)\n"
    "wl:    angular rate around leftward axis (rad/s)\n"
    "wu:    angular rate around upward axis (rad/s)\n"
    "pos_accuracy:  position accuracy (north/east in m)\n"
    "vel_accuracy:  velocity accuracy (north/east in m/s)\n"
    "navstat:       navigation status\n"
    "numsats:       number of satellites tracked by primary GPS receiver\n"
    "posmode:       position mode of primary GPS receiver\n"
    "velmode:       velocity mode of primary GPS receiver\n"
    "orimode:       orientation mode of primary GPS receiver\n";

struct DriveJob {
  std::string name;  // raw: 2011_09_26_drive_0002_sync; odometry: 00
  std::string date;
  bool test = false;
  uint64_t seed = 0;
};

}  // namespace

// KITTI depth PNG: uint16, metres x 256, 0 = no depth (also beyond 255.99 m).
cv::Mat DepthToPng(const cv::Mat& depth) {
  cv::Mat out(depth.rows, depth.cols, CV_16U);
  for (int v = 0; v < depth.rows; ++v) {
    const float* in = depth.ptr<float>(v);
    uint16_t* o = out.ptr<uint16_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const double scaled = std::round(static_cast<double>(in[u]) * 256.0);
      o[u] = (in[u] > 0.0f && scaled <= 65535.0) ? static_cast<uint16_t>(scaled) : 0;
    }
  }
  return out;
}

// Camera sensor noise: zero-mean, Gaussian-like (sum of uniforms), independent per pixel,
// channel and frame, deterministic for the seed. Static frames then differ as real ones do.
void AddSensorNoise(cv::Mat* bgr, double sigma, uint64_t seed) {
  // Rows in parallel: each row has its own generator, so the bytes do not depend on threads.
  const int values = bgr->cols * bgr->channels();
  const double scale = sigma * 1.7320508075688772 / 65536.0;
  auto noise_rows = [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      uint8_t* row = bgr->ptr<uint8_t>(v);
      Rng rng(seed * 0x9E3779B97F4A7C15ULL + static_cast<uint64_t>(v));
      for (int i = 0; i < values; ++i) {
        // Irwin-Hall with 4 uniforms: variance 4/12, scaled to sigma.
        const uint64_t r = rng.Next();
        const uint64_t sum = (r & 0xFFFF) + ((r >> 16) & 0xFFFF) + ((r >> 32) & 0xFFFF) + (r >> 48);
        const double value = row[i] + (static_cast<double>(sum) - 131072.0) * scale;
        // Rounds as lround: the value is not negative.
        row[i] = static_cast<uint8_t>(std::clamp(value, 0.0, 255.0) + 0.5);  // NOLINT
      }
    }
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, bgr->rows), noise_rows);
}

// Camera images: noisy textures, which Paeth rows with Huffman coding alone compress best and
// fastest (a KITTI-sized frame: 600 KB, 1.6x faster than libpng's adaptive filters with
// LZ77, which give 700 KB). Depth maps are smooth: Paeth rows with LZ77.
std::string EncodeCameraPng(const cv::Mat& image) {
  image::PngEncoding encoding;
  encoding.filter = image::PngEncoding::Filter::kPaeth;
  encoding.strategy = image::PngEncoding::Strategy::kHuffmanOnly;
  return image::EncodePng(image, encoding);
}
std::string EncodeDepthPng(const cv::Mat& depth_m) {
  image::PngEncoding encoding;
  encoding.filter = image::PngEncoding::Filter::kPaeth;
  return image::EncodePng(DepthToPng(depth_m), encoding);
}

void SynthOptions::Check() const {
  if (output_dir.empty()) throw InputError("--out is required");
  if (drives < 1) throw InputError("--drives must be at least 1");
  if (frames < 2) throw InputError("--frames must be at least 2");
  if (test_drives < 0 || test_drives > drives)
    throw InputError("--test-drives must be between 0 and --drives");
  if (test_drives > kTestSceneCount) {
    throw InputError("--test-drives can be at most " + std::to_string(kTestSceneCount));
  }
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw InputError("--width and --height must be between 16 and 8192 pixels");
  }
  if (!camera_02 && !camera_03 && !velodyne) throw InputError("--sensors selects nothing to write");
  if (!(velodyne_model.azimuth_step_deg > 0.0 && velodyne_model.azimuth_step_deg <= 10.0)) {
    throw InputError("--velodyne-azimuth-step must be in (0, 10] degrees");
  }
  if (velodyne_model.beam_step < 1 || velodyne_model.beam_step > 64) {
    throw InputError("--velodyne-beam-step must be between 1 and 64");
  }
  if (moving_cars < 0 || moving_cars > 50)
    throw InputError("--moving-cars must be between 0 and 50");
  if (!(stop_interval_s >= 0.0)) throw InputError("--stop-interval must not be negative");
  if (!(noise_sigma >= 0.0 && noise_sigma <= 50.0))
    throw InputError("--noise must be between 0 and 50");
  if (test_frames_per_drive < 1) throw InputError("--test-frames must be at least 1");
}

std::vector<std::pair<std::string, std::string>> DriveNames(const SynthOptions& options) {
  std::vector<std::pair<std::string, std::string>> names;  // (date, name)
  for (int d = 0; d < options.drives; ++d) {
    if (options.layout == Layout::kOdometry) {
      names.emplace_back("", Format("%02lld", d));
      continue;
    }
    if (d < options.test_drives) {
      const std::string scene = kTestScenes[d];
      names.emplace_back(scene.substr(0, 10), scene + "_sync");
    } else {
      // Drive numbers 0001, 0005, 0011, ...: not among the test scenes (those above).
      const std::string date = kDates[(d - options.test_drives) % 5];
      names.emplace_back(
          date, date + Format("_drive_%04lld_sync", 1 + 4 * (d - options.test_drives) +
                                                        (d - options.test_drives) / 5 * 100 + 900));
    }
  }
  return names;
}

SynthSummary RunSynth(const SynthOptions& options) {
  options.Check();
  CheckOutputPath(options.output_dir, options.force);
  const auto start = std::chrono::steady_clock::now();
  StagedDirectory out(options.output_dir, options.force);
  const ingest::RawCalibration calibration = KittiLikeCalibration(options.width, options.height);
  const bool raw = options.layout == Layout::kRaw;

  std::vector<DriveJob> jobs;
  int index = 0;
  for (const auto& [date, name] : DriveNames(options)) {
    DriveJob job;
    job.date = date;
    job.name = name;
    job.test = raw && index < options.test_drives;
    job.seed = Mix(options.seed, static_cast<uint64_t>(index) + 1);
    jobs.push_back(job);
    ++index;
  }
  if (raw) {
    std::vector<std::string> dates;
    for (const auto& job : jobs) {
      if (std::find(dates.begin(), dates.end(), job.date) == dates.end()) dates.push_back(job.date);
    }
    for (const auto& date : dates) {
      out.Write(date + "/calib_cam_to_cam.txt", ingest::FormatCamToCam(calibration));
      out.Write(date + "/calib_velo_to_cam.txt", ingest::FormatVeloToCam(calibration));
      out.Write(date + "/calib_imu_to_velo.txt", ingest::FormatImuToVelo(calibration));
    }
  }

  MotionOptions motion_options;
  motion_options.stop_interval_s = options.stop_interval_s;
  SceneOptions scene_options;
  scene_options.moving_cars = options.moving_cars;

  SynthSummary summary;
  std::string static_frames;
  std::string test_files;
  std::string test_scenes;
  nlohmann::json drives_json = nlohmann::json::array();
  Progress progress("synth", static_cast<size_t>(options.frames) * jobs.size());
  for (const DriveJob& job : jobs) {
    Rng rng(job.seed);
    const uint64_t motion_seed = rng.Next(), world_seed = rng.Next(), time_seed = rng.Next();
    const std::vector<double> times = FrameTimes(static_cast<size_t>(options.frames), time_seed);
    const DriveMotion motion =
        DriveMotion::Generate(times.back() + 1.0, motion_seed, motion_options);
    const World world = World::Build(motion, scene_options, world_seed);

    const std::string base = raw ? job.date + "/" + job.name + "/" : "sequences/" + job.name + "/";
    const char* frame_pattern = raw ? "%010lld" : "%06lld";
    const std::string cam_dir[2] = {raw ? "image_02" : "image_2", raw ? "image_03" : "image_3"};
    const bool use_cam[2] = {options.camera_02, options.camera_03};
    const int cam_index[2] = {2, 3};
    // Start of the drive: its date at a plausible time of day.
    int year = 2011, month = 9, day = 26;
    if (raw) std::sscanf(job.date.c_str(), "%d_%d_%d", &year, &month, &day);
    const ingest::TimestampNs t0_ns = DaysFromCivil(year, month, day) * 86400LL * 1000000000LL +
                                      static_cast<int64_t>(rng.Uniform(10.0, 17.0) * 3600.0 * 1e9);
    const double lat0 = rng.Uniform(48.9, 49.1), lon0 = rng.Uniform(8.3, 8.5),
                 alt0 = rng.Uniform(110.0, 120.0);

    std::string cam_stamps, velo_stamps, velo_start, velo_end, oxts_stamps, times_txt;
    std::string poses_cam[2];
    std::string poses_cam0;
    Pose first_cam[2] = {Pose::Identity(), Pose::Identity()};
    Pose first_cam0 = Pose::Identity();
    Pose previous_imu = Pose::Identity();
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    DriveSummary drive_summary;
    drive_summary.name = job.name;
    drive_summary.date = job.date;
    drive_summary.test_drive = job.test;
    drive_summary.frames = options.frames;
    drive_summary.stops = static_cast<int>(motion.stops().size());
    std::vector<int> static_list;
    // Frames flow through a pipeline: rendered, noised and encoded in parallel (both cameras
    // and the scan of a frame at once, and the next frame while this one is written), then
    // written and recorded in order. A few frames in flight keep both cores busy.
    // Frames are recycled (at most as many as are in flight), so their image buffers are
    // reused rather than faulted in afresh for every frame.
    struct Frame {
      int k = 0;
      VehicleState state;  // at the frame's time, for rendering and for the records
      std::vector<Box> cars;
      View views[2];
      std::string png[2], depth_png[2], scan_bin;
    };
    tbb::concurrent_queue<std::shared_ptr<Frame>> spare_frames;
    int next_frame = 0;
    tbb::parallel_pipeline(
        /*max_number_of_live_tokens=*/3,
        tbb::make_filter<void, std::shared_ptr<Frame>>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& control) -> std::shared_ptr<Frame> {
              if (next_frame == options.frames) {
                control.stop();
                return nullptr;
              }
              std::shared_ptr<Frame> frame;
              if (!spare_frames.try_pop(frame)) frame = std::make_shared<Frame>();
              frame->k = next_frame++;
              const double t = times[static_cast<size_t>(frame->k)];
              frame->state = motion.At(t);
              frame->cars = world.CarsAt(t);
              return frame;
            }) &
            tbb::make_filter<std::shared_ptr<Frame>, std::shared_ptr<Frame>>(
                tbb::filter_mode::parallel,
                [&](const std::shared_ptr<Frame>& frame) {
                  const int k = frame->k;
                  const Pose world_from_imu = frame->state.WorldFromImu();
                  const std::vector<Box>& cars = frame->cars;
                  auto render_camera = [&](int c) {
                    if (!use_cam[c]) return;
                    Camera camera;
                    camera.k = calibration.Intrinsics(cam_index[c]);
                    camera.width = options.width;
                    camera.height = options.height;
                    camera.world_from_cam =
                        WorldFromCamera(calibration, world_from_imu, cam_index[c]);
                    View& view = frame->views[c];
                    RenderView(world, cars, camera, &view);
                    if (options.noise_sigma > 0) {
                      AddSensorNoise(
                          &view.bgr, options.noise_sigma,
                          job.seed ^ (static_cast<uint64_t>(k) * 4 + static_cast<uint64_t>(c)));
                    }
                    frame->png[c] = EncodeCameraPng(view.bgr);
                    if (options.depth) frame->depth_png[c] = EncodeDepthPng(view.depth);
                  };
                  tbb::parallel_invoke(
                      [&] { render_camera(0); }, [&] { render_camera(1); },
                      [&] {
                        if (!options.velodyne) return;
                        frame->scan_bin = ingest::FormatVelodyneScan(ScanVelodyne(
                            world, cars, WorldFromVelodyne(calibration, world_from_imu),
                            options.velodyne_model));
                      });
                  return frame;
                }) &
            tbb::make_filter<std::shared_ptr<Frame>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<Frame>& rendered) {
                  const int k = rendered->k;
                  const double t = times[static_cast<size_t>(k)];
                  const VehicleState& state = rendered->state;
                  const Pose world_from_imu = state.WorldFromImu();
                  if (k == 0) origin = state.position;
                  drive_summary.max_speed_mps =
                      std::max(drive_summary.max_speed_mps, state.speed_mps);
                  const std::string frame = Format(frame_pattern, k);
                  for (int c = 0; c < 2; ++c) {
                    if (!use_cam[c]) continue;
                    out.Write(base + cam_dir[c] + (raw ? "/data/" : "/") + frame + ".png",
                              rendered->png[c]);
                    if (options.depth) {
                      out.Write(
                          base + "proj_depth/groundtruth/" + cam_dir[c] + "/" + frame + ".png",
                          rendered->depth_png[c]);
                    }
                  }
                  if (options.velodyne) {
                    out.Write(base + (raw ? "velodyne_points/data/" : "velodyne/") + frame + ".bin",
                              rendered->scan_bin);
                  }
                  // Poses of each camera in its own first frame, and camera 0 for the odometry
                  // layout.
                  for (int c = 0; c < 2; ++c) {
                    const Pose world_from_cam =
                        WorldFromCamera(calibration, world_from_imu, cam_index[c]);
                    if (k == 0) first_cam[c] = world_from_cam;
                    poses_cam[c] +=
                        FormatPoseLine(InverseRigid(first_cam[c]) * world_from_cam, "%.12e");
                  }
                  const Pose world_from_cam0 = WorldFromCamera(calibration, world_from_imu, 0);
                  if (k == 0) first_cam0 = world_from_cam0;
                  poses_cam0 += FormatPoseLine(InverseRigid(first_cam0) * world_from_cam0, "%e");
                  // Static: the vehicle has not moved since the previous frame.
                  if (k > 0 && (world_from_imu - previous_imu).cwiseAbs().maxCoeff() < 1e-9) {
                    static_list.push_back(k);
                    static_frames += (raw ? job.date + " " + job.name : "sequences " + job.name) +
                                     " " + frame + "\n";
                  }
                  previous_imu = world_from_imu;

                  const ingest::TimestampNs stamp =
                      t0_ns + static_cast<int64_t>(std::llround(t * 1e9));
                  cam_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
                  velo_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
                  velo_start += ingest::FormatKittiTimestamp(stamp - 51800000) + "\n";
                  velo_end += ingest::FormatKittiTimestamp(stamp + 51800000) + "\n";
                  oxts_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
                  char seconds[32];
                  std::snprintf(seconds, sizeof(seconds), "%e\n", t - times.front());
                  times_txt += seconds;
                  if (raw) {
                    out.Write(base + "oxts/data/" + frame + ".txt",
                              ingest::FormatOxtsPacket(MakeOxts(state, origin, lat0, lon0, alt0)));
                  }
                  progress.Advance();
                  spare_frames.push(rendered);
                }));
    drive_summary.static_frames = static_cast<int>(static_list.size());
    drive_summary.length_m = motion.At(times.back()).s_m - motion.At(times.front()).s_m;

    if (raw) {
      for (int c = 0; c < 2; ++c) {
        if (use_cam[c]) out.Write(base + cam_dir[c] + "/timestamps.txt", cam_stamps);
        out.Write(base + "poses/" + cam_dir[c] + ".txt", poses_cam[c]);
      }
      if (options.velodyne) {
        out.Write(base + "velodyne_points/timestamps.txt", velo_stamps);
        out.Write(base + "velodyne_points/timestamps_start.txt", velo_start);
        out.Write(base + "velodyne_points/timestamps_end.txt", velo_end);
      }
      out.Write(base + "oxts/timestamps.txt", oxts_stamps);
      out.Write(base + "oxts/dataformat.txt", kOxtsDataFormat);
      if (job.test) {
        test_scenes += job.name.substr(0, job.name.size() - 5) + "\n";
        const int n = std::min(options.test_frames_per_drive, options.frames);
        for (int i = 0; i < n; ++i) {
          const long long frame = static_cast<long long>((2 * i + 1) * options.frames / (2 * n));
          test_files +=
              job.date + "/" + job.name + "/image_02/data/" + Format("%010lld", frame) + ".png\n";
        }
      }
    } else {
      out.Write(base + "calib.txt",
                ingest::FormatOdometryCalibration(OdometryCalibrationOf(calibration)));
      out.Write(base + "times.txt", times_txt);
      out.Write("poses/" + job.name + ".txt", poses_cam0);
    }
    nlohmann::json stops = nlohmann::json::array();
    for (const StopInterval& stop : motion.stops()) stops.push_back({stop.begin_s, stop.end_s});
    drives_json.push_back({{"name", job.name},
                           {"date", job.date},
                           {"test_drive", job.test},
                           {"frames", options.frames},
                           {"static_frames", static_list},
                           {"stops_s", stops},
                           {"length_m", drive_summary.length_m},
                           {"objects", world.object_count()}});
    summary.drives.push_back(drive_summary);
  }
  progress.Finish();
  out.Write("static_frames.txt", static_frames);
  if (raw) {
    out.Write("test_files_eigen.txt", test_files);
    out.Write("test_scenes_eigen.txt", test_scenes);
  }
  const nlohmann::json provenance = {
      {"tool", {{"name", "idvo"}, {"version", kVersion}, {"command", "synth"}}},
      {"options",
       {{"layout", raw ? "raw" : "odometry"},
        {"seed", options.seed},
        {"drives", options.drives},
        {"test_drives", options.test_drives},
        {"frames", options.frames},
        {"width", options.width},
        {"height", options.height},
        {"camera_02", options.camera_02},
        {"camera_03", options.camera_03},
        {"velodyne", options.velodyne},
        {"depth", options.depth},
        {"velodyne_azimuth_step_deg", options.velodyne_model.azimuth_step_deg},
        {"velodyne_beam_step", options.velodyne_model.beam_step},
        {"moving_cars", options.moving_cars},
        {"noise_sigma", options.noise_sigma},
        {"stop_interval_s", options.stop_interval_s},
        {"test_frames_per_drive", options.test_frames_per_drive}}},
      {"drives", drives_json}};
  out.Write("synth.json", provenance.dump(2) + "\n");
  out.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace idvo::synth
