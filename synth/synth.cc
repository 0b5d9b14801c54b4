#include "synth/synth.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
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

#include <atomic>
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
  CheckFields(*this);  // --out given, the ranges
  if (test_drives > drives) throw InputError("--test-drives must be between 0 and --drives");
  if (test_drives > kTestSceneCount) {
    throw InputError("--test-drives can be at most " + std::to_string(kTestSceneCount));
  }
  if (!camera_02 && !camera_03 && !velodyne) throw InputError("--sensors selects nothing to write");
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

namespace {

// The drives to write, with their seeds (the first --test-drives are test scenes).
std::vector<DriveJob> PlanDrives(const SynthOptions& options, bool raw) {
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
  return jobs;
}

// One calibration per date folder (raw layout).
void WriteDayCalibrations(const std::vector<DriveJob>& jobs,
                          const ingest::RawCalibration& calibration, StagedDirectory* out) {
  std::vector<std::string> dates;
  for (const auto& job : jobs) {
    if (std::find(dates.begin(), dates.end(), job.date) == dates.end()) dates.push_back(job.date);
  }
  for (const auto& date : dates) {
    out->Write(date + "/calib_cam_to_cam.txt", ingest::FormatCamToCam(calibration));
    out->Write(date + "/calib_velo_to_cam.txt", ingest::FormatVeloToCam(calibration));
    out->Write(date + "/calib_imu_to_velo.txt", ingest::FormatImuToVelo(calibration));
  }
}

MotionOptions MotionOptionsOf(const SynthOptions& options) {
  MotionOptions o;
  o.stop_interval_s = options.stop_interval_s;
  return o;
}

SceneOptions SceneOptionsOf(const SynthOptions& options) {
  SceneOptions o;
  o.moving_cars = options.moving_cars;
  return o;
}

// What every frame of one drive shares: its motion, world, file layout and clock. Built in
// place and never moved: the world refers to the motion's path.
struct Drive {
  Drive(const SynthOptions& o, const ingest::RawCalibration& c, const DriveJob& j, bool raw_layout)
      : options(o),
        calibration(c),
        job(j),
        raw(raw_layout),
        rng(j.seed),
        motion_seed(rng.Next()),
        world_seed(rng.Next()),
        time_seed(rng.Next()),
        times(FrameTimes(static_cast<size_t>(o.frames), time_seed)),
        motion(DriveMotion::Generate(times.back() + 1.0, motion_seed, MotionOptionsOf(o))),
        world(World::Build(motion, SceneOptionsOf(o), world_seed)),
        base(raw ? j.date + "/" + j.name + "/" : "sequences/" + j.name + "/"),
        frame_pattern(raw ? "%010lld" : "%06lld"),
        cam_dir{raw ? "image_02" : "image_2", raw ? "image_03" : "image_3"},
        use_cam{o.camera_02, o.camera_03} {
    // The start of the drive: its date at a plausible time of day.
    int year = 2011, month = 9, day = 26;
    if (raw) std::sscanf(j.date.c_str(), "%d_%d_%d", &year, &month, &day);
    t0_ns = DaysFromCivil(year, month, day) * 86400LL * 1000000000LL +
            static_cast<int64_t>(rng.Uniform(10.0, 17.0) * 3600.0 * 1e9);
    lat0 = rng.Uniform(48.9, 49.1);
    lon0 = rng.Uniform(8.3, 8.5);
    alt0 = rng.Uniform(110.0, 120.0);
  }
  Drive(const Drive&) = delete;
  Drive& operator=(const Drive&) = delete;

  const SynthOptions& options;
  const ingest::RawCalibration& calibration;
  const DriveJob& job;
  bool raw;
  Rng rng;  // the drive's: its seeds, then its start
  uint64_t motion_seed, world_seed, time_seed;
  std::vector<double> times;
  DriveMotion motion;
  World world;
  std::string base;           // the drive's folder
  const char* frame_pattern;  // file names of frame k
  std::string cam_dir[2];     // image_02 / image_03 (raw) or image_2 / image_3
  bool use_cam[2];
  int cam_index[2] = {2, 3};
  ingest::TimestampNs t0_ns = 0;
  double lat0 = 0, lon0 = 0, alt0 = 0;
};

// One frame in flight through the pipeline.
struct Frame {
  int k = 0;
  VehicleState state;  // at the frame's time, for rendering and for the records
  std::vector<Box> cars;
  View views[2];
  std::string png[2], depth_png[2], scan_bin;
};

// The parallel stage: both cameras and the scan of a frame, rendered, noised and encoded.
void RenderFrame(const Drive& d, Frame* frame) {
  const SynthOptions& options = d.options;
  const Pose world_from_imu = frame->state.WorldFromImu();
  auto render_camera = [&](int c) {
    if (!d.use_cam[c]) return;
    Camera camera;
    camera.k = d.calibration.Intrinsics(d.cam_index[c]);
    camera.width = options.width;
    camera.height = options.height;
    camera.world_from_cam = WorldFromCamera(d.calibration, world_from_imu, d.cam_index[c]);
    View& view = frame->views[c];
    RenderView(d.world, frame->cars, camera, &view);
    if (options.noise_sigma > 0) {
      AddSensorNoise(&view.bgr, options.noise_sigma,
                     d.job.seed ^ (static_cast<uint64_t>(frame->k) * 4 + static_cast<uint64_t>(c)));
    }
    frame->png[c] = EncodeCameraPng(view.bgr);
    if (options.depth) frame->depth_png[c] = EncodeDepthPng(view.depth);
  };
  tbb::parallel_invoke([&] { render_camera(0); }, [&] { render_camera(1); },
                       [&] {
                         if (!options.velodyne) return;
                         frame->scan_bin = ingest::FormatVelodyneScan(ScanVelodyne(
                             d.world, frame->cars, WorldFromVelodyne(d.calibration, world_from_imu),
                             options.velodyne_model));
                       });
}

// What a drive's frames add up to, in frame order: timestamps, poses, static frames.
struct DriveRecords {
  std::string cam_stamps, velo_stamps, velo_start, velo_end, oxts_stamps, times_txt;
  std::string poses_cam[2];
  std::string poses_cam0;
  Pose first_cam[2] = {Pose::Identity(), Pose::Identity()};
  Pose first_cam0 = Pose::Identity();
  Pose previous_imu = Pose::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<int> static_list;
  std::string static_frames;  // static_frames.txt lines
};

// The serial stage: a rendered frame's files written and its records added, in order.
void RecordFrame(const Drive& d, const Frame& rendered, DriveRecords* r, DriveSummary* summary,
                 StagedDirectory* out) {
  const SynthOptions& options = d.options;
  const int k = rendered.k;
  const double t = d.times[static_cast<size_t>(k)];
  const VehicleState& state = rendered.state;
  const Pose world_from_imu = state.WorldFromImu();
  if (k == 0) r->origin = state.position;
  summary->max_speed_mps = std::max(summary->max_speed_mps, state.speed_mps);
  const std::string frame = Format(d.frame_pattern, k);
  for (int c = 0; c < 2; ++c) {
    if (!d.use_cam[c]) continue;
    out->Write(d.base + d.cam_dir[c] + (d.raw ? "/data/" : "/") + frame + ".png", rendered.png[c]);
    if (options.depth) {
      out->Write(d.base + "proj_depth/groundtruth/" + d.cam_dir[c] + "/" + frame + ".png",
                 rendered.depth_png[c]);
    }
  }
  if (options.velodyne) {
    out->Write(d.base + (d.raw ? "velodyne_points/data/" : "velodyne/") + frame + ".bin",
               rendered.scan_bin);
  }
  // Poses of each camera in its own first frame, and camera 0 for the odometry layout.
  for (int c = 0; c < 2; ++c) {
    const Pose world_from_cam = WorldFromCamera(d.calibration, world_from_imu, d.cam_index[c]);
    if (k == 0) r->first_cam[c] = world_from_cam;
    r->poses_cam[c] += FormatPoseLine(InverseRigid(r->first_cam[c]) * world_from_cam, "%.12e");
  }
  const Pose world_from_cam0 = WorldFromCamera(d.calibration, world_from_imu, 0);
  if (k == 0) r->first_cam0 = world_from_cam0;
  r->poses_cam0 += FormatPoseLine(InverseRigid(r->first_cam0) * world_from_cam0, "%e");
  // Static: the vehicle has not moved since the previous frame.
  if (k > 0 && (world_from_imu - r->previous_imu).cwiseAbs().maxCoeff() < 1e-9) {
    r->static_list.push_back(k);
    r->static_frames +=
        (d.raw ? d.job.date + " " + d.job.name : "sequences " + d.job.name) + " " + frame + "\n";
  }
  r->previous_imu = world_from_imu;

  const ingest::TimestampNs stamp = d.t0_ns + static_cast<int64_t>(std::llround(t * 1e9));
  r->cam_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
  r->velo_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
  r->velo_start += ingest::FormatKittiTimestamp(stamp - 51800000) + "\n";
  r->velo_end += ingest::FormatKittiTimestamp(stamp + 51800000) + "\n";
  r->oxts_stamps += ingest::FormatKittiTimestamp(stamp) + "\n";
  char seconds[32];
  std::snprintf(seconds, sizeof(seconds), "%e\n", t - d.times.front());
  r->times_txt += seconds;
  if (d.raw) {
    out->Write(d.base + "oxts/data/" + frame + ".txt",
               ingest::FormatOxtsPacket(MakeOxts(state, r->origin, d.lat0, d.lon0, d.alt0)));
  }
}

// Every frame of the drive through a pipeline: rendered in parallel (both cameras and the scan
// of a frame at once, and the next frame while this one is written), then written and recorded
// in order. A few frames in flight keep both cores busy; frames are recycled, so their image
// buffers are reused rather than faulted in afresh for every frame.
void RenderDrive(const Drive& d, DriveRecords* records, DriveSummary* summary, StagedDirectory* out,
                 Progress* progress) {
  tbb::concurrent_queue<std::shared_ptr<Frame>> spare_frames;
  // Only the serial input filter touches it, one call at a time, but on whichever thread TBB
  // picks: the hand-over between those calls happens inside libtbb, which ThreadSanitizer cannot
  // see, so the counter is an atomic (free here) rather than a suppression.
  std::atomic<int> next_frame{0};
  tbb::parallel_pipeline(
      /*max_number_of_live_tokens=*/3,
      tbb::make_filter<void, std::shared_ptr<Frame>>(
          tbb::filter_mode::serial_in_order,
          [&](tbb::flow_control& control) -> std::shared_ptr<Frame> {
            if (next_frame.load() == d.options.frames) {
              control.stop();
              return nullptr;
            }
            std::shared_ptr<Frame> frame;
            if (!spare_frames.try_pop(frame)) frame = std::make_shared<Frame>();
            frame->k = next_frame.fetch_add(1);
            const double t = d.times[static_cast<size_t>(frame->k)];
            frame->state = d.motion.At(t);
            frame->cars = d.world.CarsAt(t);
            return frame;
          }) &
          tbb::make_filter<std::shared_ptr<Frame>, std::shared_ptr<Frame>>(
              tbb::filter_mode::parallel,
              [&](const std::shared_ptr<Frame>& frame) {
                RenderFrame(d, frame.get());
                return frame;
              }) &
          tbb::make_filter<std::shared_ptr<Frame>, void>(
              tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<Frame>& rendered) {
                RecordFrame(d, *rendered, records, summary, out);
                progress->Advance();
                spare_frames.push(rendered);
              }));
}

// The drive's per-drive files (timestamps, poses, calibration of the odometry layout) and its
// lines of the Eigen test lists.
void WriteDriveFiles(const Drive& d, const DriveRecords& r, StagedDirectory* out,
                     std::string* test_files, std::string* test_scenes) {
  const SynthOptions& options = d.options;
  if (!d.raw) {
    out->Write(d.base + "calib.txt",
               ingest::FormatOdometryCalibration(OdometryCalibrationOf(d.calibration)));
    out->Write(d.base + "times.txt", r.times_txt);
    out->Write("poses/" + d.job.name + ".txt", r.poses_cam0);
    return;
  }
  for (int c = 0; c < 2; ++c) {
    if (d.use_cam[c]) out->Write(d.base + d.cam_dir[c] + "/timestamps.txt", r.cam_stamps);
    out->Write(d.base + "poses/" + d.cam_dir[c] + ".txt", r.poses_cam[c]);
  }
  if (options.velodyne) {
    out->Write(d.base + "velodyne_points/timestamps.txt", r.velo_stamps);
    out->Write(d.base + "velodyne_points/timestamps_start.txt", r.velo_start);
    out->Write(d.base + "velodyne_points/timestamps_end.txt", r.velo_end);
  }
  out->Write(d.base + "oxts/timestamps.txt", r.oxts_stamps);
  out->Write(d.base + "oxts/dataformat.txt", kOxtsDataFormat);
  if (!d.job.test) return;
  *test_scenes += d.job.name.substr(0, d.job.name.size() - 5) + "\n";
  const int n = std::min(options.test_frames_per_drive, options.frames);
  for (int i = 0; i < n; ++i) {
    const long long frame = static_cast<long long>((2 * i + 1) * options.frames / (2 * n));
    *test_files +=
        d.job.date + "/" + d.job.name + "/image_02/data/" + Format("%010lld", frame) + ".png\n";
  }
}

// synth.json: the options and, per drive, what was generated.
nlohmann::json SynthProvenance(const SynthOptions& options, const nlohmann::json& drives) {
  return {{"tool", {{"name", "idvo"}, {"version", kVersion}, {"command", "synth"}}},
          {"options", FieldsToJson(options)},
          {"drives", drives}};
}

}  // namespace

SynthSummary RunSynth(const SynthOptions& options) {
  options.Check();
  CheckOutputPath(options.output_dir, options.force);
  const auto start = std::chrono::steady_clock::now();
  StagedDirectory out(options.output_dir, options.force);
  const ingest::RawCalibration calibration = KittiLikeCalibration(options.width, options.height);
  const bool raw = options.layout == Layout::kRaw;
  const std::vector<DriveJob> jobs = PlanDrives(options, raw);
  if (raw) WriteDayCalibrations(jobs, calibration, &out);

  SynthSummary summary;
  std::string static_frames, test_files, test_scenes;
  nlohmann::json drives_json = nlohmann::json::array();
  Progress progress("synth", static_cast<size_t>(options.frames) * jobs.size());
  for (const DriveJob& job : jobs) {
    const Drive drive(options, calibration, job, raw);
    DriveSummary drive_summary;
    drive_summary.name = job.name;
    drive_summary.date = job.date;
    drive_summary.test_drive = job.test;
    drive_summary.frames = options.frames;
    drive_summary.stops = static_cast<int>(drive.motion.stops().size());
    DriveRecords records;
    RenderDrive(drive, &records, &drive_summary, &out, &progress);
    drive_summary.static_frames = static_cast<int>(records.static_list.size());
    drive_summary.length_m =
        drive.motion.At(drive.times.back()).s_m - drive.motion.At(drive.times.front()).s_m;
    static_frames += records.static_frames;
    WriteDriveFiles(drive, records, &out, &test_files, &test_scenes);
    nlohmann::json stops = nlohmann::json::array();
    for (const StopInterval& stop : drive.motion.stops())
      stops.push_back({stop.begin_s, stop.end_s});
    drives_json.push_back({{"name", job.name},
                           {"date", job.date},
                           {"test_drive", job.test},
                           {"frames", options.frames},
                           {"static_frames", records.static_list},
                           {"stops_s", stops},
                           {"length_m", drive_summary.length_m},
                           {"objects", drive.world.object_count()}});
    summary.drives.push_back(drive_summary);
  }
  progress.Finish();
  out.Write("static_frames.txt", static_frames);
  if (raw) {
    out.Write("test_files_eigen.txt", test_files);
    out.Write("test_scenes_eigen.txt", test_scenes);
  }
  out.Write("synth.json", DumpJson(SynthProvenance(options, drives_json), 2) + "\n");
  out.Commit();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace idvo::synth
