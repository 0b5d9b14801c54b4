#pragma once

#include "common/enum_names.h"
#include "common/geometry.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace idvo::ingest {

// One frame of a shot, before decoding.
// Where a shot comes from (the store's `kind` attribute).
IDVO_ENUM(ShotKind, (kKittiRaw, "kitti_raw"), (kKittiOdometry, "kitti_odometry"));

struct FrameSource {
  std::string image_path;
  int64_t frame_id = 0;                    // the frame's number in its drive or sequence
  double timestamp_s = 0.0;                // seconds from the drive's first frame
  Pose world_from_cam = Pose::Identity();  // ground truth when has_pose: camera at frame 0
  bool has_pose = false;
};

// A shot: the ordered frames of one camera of one drive (KITTI raw) or sequence (odometry),
// what the training store packs. The two colour cameras of a drive are two monocular shots.
struct ShotSource {
  std::string kind;   // a ShotKind's name
  std::string date;   // raw: 2011_09_26
  std::string drive;  // raw: 2011_09_26_drive_0002_sync; odometry: the sequence "09"
  int camera = 2;     // 2 or 3
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();  // P_rect_0x[:3,:3] (or P2/P3)
  int width = 0;  // image size of the calibration (S_rect_0x), 0 when unknown
  int height = 0;
  std::vector<FrameSource> frames;
};

struct RawListOptions {
  std::vector<int> cameras = {2, 3};
  // Drive names ("2011_09_26_drive_0117") to leave out: the Eigen test scenes by default.
  std::vector<std::string> exclude_scenes;
  // When not empty, only these drives (names with or without "_sync").
  std::vector<std::string> only_drives;
  bool with_poses = true;        // camera poses from OXTS (the devkit's conversion)
  bool skip_bad_frames = false;  // drop frames with a missing OXTS file instead of stopping
};

// The 28 drives of the Eigen test split (test_scenes_eigen.txt as SfMLearner publishes it),
// left out of training by default.
const std::vector<std::string>& EigenTestScenes();

// Every drive under `root` (<root>/<date>/<date>_drive_NNNN_sync), camera by camera, in name
// order. Checks what later stages rely on: image and timestamp counts agree, the day's
// calibration has P_rect_0x, R_rect_00, velo-to-cam and imu-to-velo, OXTS packets parse (one
// per image). Any problem throws InputError naming the file. `skipped` (optional) receives
// how many frames `skip_bad_frames` dropped.
std::vector<ShotSource> ListRawShots(const std::string& root, const RawListOptions& options,
                                     size_t* skipped = nullptr);

// KITTI odometry sequences `sequences` ("00".."08" by default in prepare) under `root`
// (<root>/sequences/NN, <root>/poses/NN.txt when present).
std::vector<ShotSource> ListOdometryShots(const std::string& root,
                                          const std::vector<std::string>& sequences,
                                          const std::vector<int>& cameras = {2, 3});

// The odometry benchmark's times.txt (seconds, increasing) and poses/NN.txt (12 numbers a
// line). Throw InputError with file and line on bad content.
std::vector<double> ReadOdometryTimes(const std::string& path);
std::vector<Pose> ReadOdometryPoses(const std::string& path);

}  // namespace idvo::ingest
