#pragma once

#include "common/enum_names.h"
#include "common/fields.h"
#include "synth/render.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::synth {

IDVO_ENUM(Layout, (kRaw, "raw"),   // KITTI raw: <date>/<date>_drive_NNNN_sync
          (kOdometry, "odometry")  // KITTI odometry: sequences/NN, poses/NN.txt
);

// Everything `idvo synth` needs; the CLI binds flags to these fields.
struct SynthOptions {
  std::string output_dir;        // created whole at the end (never half-written)
  Layout layout = Layout::kRaw;  // KITTI raw (<date>/<date>_drive_NNNN_sync) or odometry
  uint64_t seed = 1;             // same seed, same bytes
  int drives = 2;                // raw drives, or odometry sequences
  int test_drives = 1;           // raw: how many take Eigen test-scene names
  int frames = 100;              // per drive
  int width = 1242;              // image size in pixels; intrinsics scale with it
  int height = 375;
  bool camera_02 = true;  // colour left
  bool camera_03 = true;  // colour right
  bool velodyne = true;
  bool depth = true;  // dense ground-truth depth PNGs per camera
  VelodyneModel velodyne_model;
  int moving_cars = 4;
  double noise_sigma = 1.0;        // camera noise, grey levels (standard deviation); 0: none
  double stop_interval_s = 300.0;  // mean driving time between stops (KITTI-like); 0: no stops
  int test_frames_per_drive = 25;  // frames of each test drive in test_files_eigen.txt
  bool force = false;              // replace an existing output folder

  // The cameras, the Velodyne and the depth maps are one flag, --sensors (cli/synth_command.cc).
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = SynthOptions;
    v(IDVO_FIELD(S, output_dir)
          .Flag("--out")
          .Required()
          .NotRecorded()
          .Help("Output folder (must not exist unless --force)"));
    v(IDVO_FIELD(S, layout).Help("raw (<date>/<date>_drive_NNNN_sync) or odometry (sequences/NN)"));
    v(IDVO_FIELD(S, seed).Help("Random seed: the same seed gives byte-identical output"));
    v(IDVO_FIELD(S, drives).AtLeast(1).Help("Number of drives (raw) or sequences (odometry)"));
    v(IDVO_FIELD(S, test_drives)
          .AtLeast(0)
          .Help("Raw: drives named after KITTI Eigen test scenes"));
    v(IDVO_FIELD(S, frames).AtLeast(2).Help("Frames per drive (~10 Hz)"));
    v(IDVO_FIELD(S, width).Range(16, 8192).Unit("px").Help(
        "Image width (intrinsics scale with it)"));
    v(IDVO_FIELD(S, height).Range(16, 8192).Unit("px").Help("Image height"));
    v(IDVO_FIELD(S, camera_02).NoFlag());
    v(IDVO_FIELD(S, camera_03).NoFlag());
    v(IDVO_FIELD(S, velodyne).NoFlag());
    v(IDVO_FIELD(S, depth).NoFlag());
    v(IDVO_FIELD(S, velodyne_model).Inline());
    v(IDVO_FIELD(S, moving_cars).Range(0, 50).Help("Moving cars per drive"));
    v(IDVO_FIELD(S, noise_sigma)
          .Flag("--noise")
          .Range(0.0, 50.0)
          .Unit("grey levels")
          .Help("Camera noise, standard deviation (0: none)"));
    v(IDVO_FIELD(S, stop_interval_s)
          .Flag("--stop-interval")
          .AtLeast(0.0)
          .Unit("s")
          .Help("Mean driving time between stops (0: never stop)"));
    v(IDVO_FIELD(S, test_frames_per_drive)
          .Flag("--test-frames")
          .AtLeast(1)
          .Help("Frames per test drive listed in test_files_eigen.txt"));
    v(IDVO_FIELD(S, force).NotRecorded().Help("Replace an existing output folder"));
  }

  // Throws InputError naming the offending option.
  void Check() const;
};

struct DriveSummary {
  std::string name;  // 2011_09_26_drive_0002_sync, or sequence 00
  std::string date;  // raw only
  bool test_drive = false;
  int frames = 0;
  int static_frames = 0;
  int stops = 0;
  double length_m = 0.0;
  double max_speed_mps = 0.0;
};

struct SynthSummary {
  std::vector<DriveSummary> drives;
  double seconds = 0.0;
};

// Generates the drives and writes them (see README: layouts and ground truth). Throws
// InputError for bad options or an output that exists without `force`.
SynthSummary RunSynth(const SynthOptions& options);

// The per-frame steps of RunSynth after rendering (exposed for tests and the benchmark):
// camera sensor noise (zero-mean, Gaussian-like, sigma in grey levels, deterministic for the
// seed), the camera image's PNG, and the KITTI depth PNG of a depth map in metres (CV_32F;
// uint16, metres x 256, 0 = none, also beyond 255.99 m).
void AddSensorNoise(cv::Mat* bgr, double sigma, uint64_t seed);
std::string EncodeCameraPng(const cv::Mat& bgr);
cv::Mat DepthToPng(const cv::Mat& depth_m);
std::string EncodeDepthPng(const cv::Mat& depth_m);

// The drive names used for a given option set (raw: "<date>_drive_<NNNN>_sync"; test drives
// take names of KITTI's Eigen test scenes), in generation order.
std::vector<std::pair<std::string, std::string>> DriveNames(const SynthOptions& options);

}  // namespace idvo::synth
