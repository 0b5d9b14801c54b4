#include "ingest/kitti_dataset.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/pose_text.h"
#include "common/text_parse.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::ingest {

const std::vector<std::string>& EigenTestScenes() {
  static const std::vector<std::string> scenes = {
      "2011_09_26_drive_0117", "2011_09_28_drive_0002", "2011_09_26_drive_0052",
      "2011_09_30_drive_0016", "2011_09_26_drive_0059", "2011_09_26_drive_0027",
      "2011_09_26_drive_0020", "2011_09_26_drive_0009", "2011_09_26_drive_0013",
      "2011_09_26_drive_0101", "2011_09_26_drive_0046", "2011_09_26_drive_0029",
      "2011_09_26_drive_0064", "2011_09_26_drive_0048", "2011_10_03_drive_0027",
      "2011_09_26_drive_0002", "2011_09_26_drive_0036", "2011_09_29_drive_0071",
      "2011_10_03_drive_0047", "2011_09_30_drive_0027", "2011_09_26_drive_0086",
      "2011_09_26_drive_0084", "2011_09_26_drive_0096", "2011_09_30_drive_0018",
      "2011_09_26_drive_0106", "2011_09_26_drive_0056", "2011_09_26_drive_0023",
      "2011_09_26_drive_0093"};
  return scenes;
}

namespace {

std::string StripSync(const std::string& name) {
  return name.size() > 5 && name.compare(name.size() - 5, 5, "_sync") == 0
             ? name.substr(0, name.size() - 5)
             : name;
}

bool IsDateDir(const std::string& name) {
  return name.size() == 10 && name[4] == '_' && name[7] == '_' &&
         std::all_of(name.begin(), name.end(),
                     [](char c) { return (c >= '0' && c <= '9') || c == '_'; });
}

std::vector<std::string> SortedSubdirs(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_directory()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> SortedFiles(const fs::path& dir, const std::string& extension) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == extension)
      names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

std::vector<double> ReadOdometryTimes(const std::string& path) { return ReadTimesFile(path); }

std::vector<Pose> ReadOdometryPoses(const std::string& path) {
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  std::vector<Pose> poses;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    SplitFields(line.text, &fields);
    if (fields.size() != 12) {
      throw InputError(
          path, line.number,
          "expected 12 numbers (a KITTI pose), found " + std::to_string(fields.size()));
    }
    poses.push_back(ParseKittiPose(fields, 0, path, line.number));
  }
  if (poses.empty()) throw InputError(path, 0, "contains no poses");
  return poses;
}

std::vector<ShotSource> ListRawShots(const std::string& root, const RawListOptions& options,
                                     size_t* skipped) {
  std::error_code ec;
  if (!fs::is_directory(root, ec))
    throw InputError(root, 0, "is not a folder (expected a KITTI raw root)");
  std::vector<ShotSource> shots;
  size_t dropped = 0;
  for (const std::string& date : SortedSubdirs(root)) {
    if (!IsDateDir(date)) continue;
    const fs::path date_dir = fs::path(root) / date;
    std::vector<std::string> drives;
    for (const std::string& name : SortedSubdirs(date_dir)) {
      if (name.rfind(date + "_drive_", 0) != 0) continue;
      const std::string scene = StripSync(name);
      const auto& excluded = options.exclude_scenes;
      if (std::find(excluded.begin(), excluded.end(), scene) != excluded.end()) continue;
      if (!options.only_drives.empty()) {
        bool wanted = false;
        for (const auto& d : options.only_drives) wanted = wanted || StripSync(d) == scene;
        if (!wanted) continue;
      }
      drives.push_back(name);
    }
    if (drives.empty()) continue;
    const RawCalibration calib = ReadRawCalibration(date_dir.string());
    for (const std::string& drive : drives) {
      const fs::path drive_dir = date_dir / drive;
      std::vector<Pose> imu_poses;
      std::vector<bool> has_oxts;
      for (int camera : options.cameras) {
        char cam_dir[16];
        std::snprintf(cam_dir, sizeof(cam_dir), "image_%02d", camera);
        const fs::path image_dir = drive_dir / cam_dir / "data";
        const std::vector<std::string> images = SortedFiles(image_dir, ".png");
        if (images.empty()) throw InputError(image_dir.string(), 0, "has no PNG images");
        const std::string stamps_path = (drive_dir / cam_dir / "timestamps.txt").string();
        const std::vector<TimestampNs> stamps = ReadKittiTimestamps(stamps_path);
        if (stamps.size() != images.size()) {
          throw InputError(stamps_path, 0,
                           "has " + std::to_string(stamps.size()) + " timestamps but " +
                               image_dir.string() + " has " + std::to_string(images.size()) +
                               " images (expected one per image)");
        }
        const std::vector<double> seconds = SecondsFromStart(stamps);
        if (options.with_poses && imu_poses.empty()) {
          // OXTS packet per frame; the devkit's conversion gives imu0_from_imu_k.
          std::vector<OxtsPacket> packets;
          for (size_t k = 0; k < images.size(); ++k) {
            const fs::path oxts =
                drive_dir / "oxts" / "data" / (fs::path(images[k]).stem().string() + ".txt");
            if (!fs::is_regular_file(oxts, ec)) {
              if (!options.skip_bad_frames) {
                throw InputError(oxts.string(), 0,
                                 "is missing (every image needs its OXTS packet; --skip-bad-frames "
                                 "drops such frames)");
              }
              has_oxts.push_back(false);
              continue;
            }
            if (options.skip_bad_frames) {
              // A truncated or malformed packet drops its frame (counted), as a missing one.
              try {
                packets.push_back(ReadOxtsPacket(oxts.string()));
              } catch (const InputError& e) {
                LogWarning(std::string(e.what()) + " (frame dropped)");
                has_oxts.push_back(false);
                continue;
              }
            } else {
              packets.push_back(ReadOxtsPacket(oxts.string()));
            }
            has_oxts.push_back(true);
          }
          const std::vector<Pose> relative = OxtsToPoses(packets);
          size_t j = 0;
          for (size_t k = 0; k < images.size(); ++k)
            imu_poses.push_back(has_oxts[k] ? relative[j++] : Pose::Identity());
        }
        ShotSource shot;
        shot.kind = EnumName(ShotKind::kKittiRaw);
        shot.date = date;
        shot.drive = drive;
        shot.camera = camera;
        shot.intrinsics = calib.Intrinsics(camera);
        shot.width = static_cast<int>(calib.s_rect[static_cast<size_t>(camera)].x());
        shot.height = static_cast<int>(calib.s_rect[static_cast<size_t>(camera)].y());
        const Pose cam_from_imu = calib.RectCamFromRect(camera) * calib.RectFromImu();
        for (size_t k = 0; k < images.size(); ++k) {
          if (!has_oxts.empty() && !has_oxts[k]) {
            ++dropped;
            continue;
          }
          FrameSource frame;
          frame.image_path = (image_dir / images[k]).string();
          frame.frame_id = FrameNumberOf(frame.image_path);
          frame.timestamp_s = seconds[k];
          if (options.with_poses) {
            frame.world_from_cam = cam_from_imu * imu_poses[k] * InverseRigid(cam_from_imu);
            frame.has_pose = true;
          }
          shot.frames.push_back(frame);
        }
        shots.push_back(std::move(shot));
      }
    }
  }
  if (skipped != nullptr) *skipped = dropped;
  return shots;
}

std::vector<ShotSource> ListOdometryShots(const std::string& root,
                                          const std::vector<std::string>& sequences,
                                          const std::vector<int>& cameras) {
  std::vector<ShotSource> shots;
  std::error_code ec;
  for (const std::string& seq : sequences) {
    const fs::path dir = fs::path(root) / "sequences" / seq;
    if (!fs::is_directory(dir, ec))
      throw InputError(dir.string(), 0, "is not a folder (expected a KITTI odometry sequence)");
    const OdometryCalibration calib = ReadOdometryCalibration((dir / "calib.txt").string());
    const std::vector<double> times = ReadOdometryTimes((dir / "times.txt").string());
    const fs::path poses_path = fs::path(root) / "poses" / (seq + ".txt");
    std::vector<Pose> cam0_poses;
    if (fs::is_regular_file(poses_path, ec)) {
      cam0_poses = ReadOdometryPoses(poses_path.string());
      if (cam0_poses.size() != times.size()) {
        throw InputError(poses_path.string(), 0,
                         "has " + std::to_string(cam0_poses.size()) + " poses but times.txt has " +
                             std::to_string(times.size()) + " frames");
      }
    }
    for (int camera : cameras) {
      const fs::path image_dir = dir / ("image_" + std::to_string(camera));
      const std::vector<std::string> images = SortedFiles(image_dir, ".png");
      if (images.size() != times.size()) {
        throw InputError(image_dir.string(), 0,
                         "has " + std::to_string(images.size()) + " images but " +
                             (dir / "times.txt").string() + " has " + std::to_string(times.size()) +
                             " times (expected one per image)");
      }
      ShotSource shot;
      shot.kind = EnumName(ShotKind::kKittiOdometry);
      shot.drive = seq;
      shot.camera = camera;
      shot.intrinsics = calib.Intrinsics(camera);
      // Camera k's rectified frame is camera 0's shifted by K^-1 P_k[:, 3].
      Pose cam_from_cam0 = Pose::Identity();
      cam_from_cam0.topRightCorner<3, 1>() =
          shot.intrinsics.inverse() * calib.p[static_cast<size_t>(camera)].col(3);
      for (size_t k = 0; k < images.size(); ++k) {
        FrameSource frame;
        frame.image_path = (image_dir / images[k]).string();
        frame.frame_id = FrameNumberOf(frame.image_path);
        frame.timestamp_s = times[k] - times.front();
        if (!cam0_poses.empty()) {
          frame.world_from_cam = cam_from_cam0 * cam0_poses[k] * InverseRigid(cam_from_cam0);
          frame.has_pose = true;
        }
        shot.frames.push_back(frame);
      }
      shots.push_back(std::move(shot));
    }
  }
  return shots;
}

}  // namespace idvo::ingest
