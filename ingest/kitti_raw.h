#pragma once

#include "common/geometry.h"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace idvo::ingest {

// ---- Timestamps: `YYYY-MM-DD HH:MM:SS.nnnnnnnnn` (image_0x/timestamps.txt, oxts/, velodyne)

// Nanoseconds since 1970-01-01 00:00:00 (the clock is taken as UTC; KITTI writes local time
// without a zone, and only differences matter).
using TimestampNs = int64_t;

// Parses one timestamp string; false when it does not have exactly the KITTI form.
bool ParseKittiTimestamp(std::string_view text, TimestampNs* ns);
// The KITTI form of `ns` (always 9 fractional digits).
std::string FormatKittiTimestamp(TimestampNs ns);
// Reads a timestamps.txt: one stamp per line, non-decreasing. Throws InputError
// `path:line: expected a timestamp like 2011-09-26 13:02:25.961661696, found "..."`.
std::vector<TimestampNs> ReadKittiTimestamps(const std::string& path);
// Seconds relative to the first stamp (what the trainer and the evaluators use).
std::vector<double> SecondsFromStart(const std::vector<TimestampNs>& stamps);

// ---- OXTS packets: oxts/data/%010d.txt, 30 numbers (see oxts/dataformat.txt)

struct OxtsPacket {
  double lat = 0, lon = 0, alt = 0;     // deg, deg, m
  double roll = 0, pitch = 0, yaw = 0;  // rad; yaw 0 = east, counter-clockwise
  double vn = 0, ve = 0;                // m/s north, east
  double vf = 0, vl = 0, vu = 0;        // m/s forward, left, up (earth-surface frame)
  double ax = 0, ay = 0, az = 0;        // m/s^2, vehicle frame (x front, y left, z up)
  double af = 0, al = 0, au = 0;        // m/s^2, earth-surface frame
  double wx = 0, wy = 0, wz = 0;        // rad/s, vehicle frame
  double wf = 0, wl = 0, wu = 0;        // rad/s, earth-surface frame
  double pos_accuracy = 0, vel_accuracy = 0;
  int navstat = 0, numsats = 0, posmode = 0, velmode = 0, orimode = 0;
};

// Reads one packet; throws InputError naming the file and what is wrong (not 30 numbers,
// a bad number, a truncated file).
OxtsPacket ReadOxtsPacket(const std::string& path);
OxtsPacket ParseOxtsPacket(std::string_view content, const std::string& path);
// One line in the real files' form: doubles with up to 14 significant digits, the last five
// fields as integers, `\n`.
std::string FormatOxtsPacket(const OxtsPacket& packet);

// The KITTI devkit's conversion (convertOxtsToPose.m): Mercator scale from the first
// packet's latitude, t = (s lon pi r / 180, s r ln(tan((90 + lat) pi / 360)), alt) with
// r = 6378137 m, R = Rz(yaw) Ry(pitch) Rx(roll); poses relative to the first:
// imu0_from_imu_i = inv(T_0) T_i.
std::vector<Pose> OxtsToPoses(const std::vector<OxtsPacket>& packets);
inline constexpr double kEarthRadiusM = 6378137.0;

// ---- Velodyne scans: velodyne_points/data/%010d.bin, float32 x y z reflectance

struct VelodynePoint {
  float x = 0, y = 0, z = 0, reflectance = 0;
};
// Throws InputError when the size is not a multiple of 16 bytes (a truncated scan).
std::vector<VelodynePoint> ReadVelodyneScan(const std::string& path);
std::string FormatVelodyneScan(const std::vector<VelodynePoint>& points);

// ---- Splits (SfMLearner / Eigen): shared/data/kitti/splits

// "2011_09_26_drive_0117", optionally with KITTI's "_sync" or "_extract" suffix.
bool IsDriveName(std::string_view text);

// test_scenes_eigen.txt: drive names such as "2011_09_26_drive_0117".
std::vector<std::string> ReadSceneList(const std::string& path);
// test_files_eigen.txt: "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png".
struct ImageRef {
  std::string date;   // 2011_09_26
  std::string drive;  // 2011_09_26_drive_0002_sync
  int camera = 2;     // from image_0x
  int64_t frame = 0;  // 69
};
std::vector<ImageRef> ReadImageList(const std::string& path);
std::string FormatImageRef(const ImageRef& ref);
// static_frames.txt: "2011_09_26 2011_09_26_drive_0009_sync 0000000386" (date, drive, frame);
// for odometry sequences idvo writes "sequences 09 000386" (date = "sequences", drive = "09").
struct FrameRef {
  std::string date;
  std::string drive;
  int64_t frame = 0;
};
std::vector<FrameRef> ReadFrameList(const std::string& path);
std::string FormatFrameRef(const FrameRef& ref);

}  // namespace idvo::ingest
