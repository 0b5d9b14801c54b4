#include "evaluate/trajectory_io.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/pose_text.h"
#include "common/text_parse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::evaluate {

TrajectoryFormat ParseFormatName(const std::string& name) {
  return ParseEnumName<TrajectoryFormat>(name, "trajectory format");
}

namespace {

constexpr const char* kColumnsExpected =
    "expected 12 numbers (KITTI), 13 (KITTI with a leading frame index) or 8 (TUM: timestamp "
    "tx ty tz qx qy qz qw)";

size_t ColumnsOf(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti:
      return 12;
    case TrajectoryFormat::kKittiIndexed:
      return 13;
    case TrajectoryFormat::kTum:
      return 8;
    default:
      return 0;
  }
}

std::string Describe(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti:
      return "12 numbers (KITTI)";
    case TrajectoryFormat::kKittiIndexed:
      return "13 numbers (KITTI with frame index)";
    case TrajectoryFormat::kTum:
      return "8 numbers (TUM: timestamp tx ty tz qx qy qz qw)";
    default:
      return "?";
  }
}

TrajectoryFormat FormatFromColumns(size_t columns, const std::string& path, int line) {
  if (columns == 12) return TrajectoryFormat::kKitti;
  if (columns == 13) return TrajectoryFormat::kKittiIndexed;
  if (columns == 8) return TrajectoryFormat::kTum;
  throw InputError(path, line,
                   std::string(kColumnsExpected) + ", found " + std::to_string(columns));
}

// Parses a TUM line `t tx ty tz qx qy qz qw` (fields already split).
Pose ParseTumPose(const std::vector<std::string_view>& fields, const std::string& path, int line,
                  double* timestamp) {
  double v[8];
  static const char* kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  for (int i = 0; i < 8; ++i) v[i] = ParseDouble(fields[i], path, line, kNames[i]);
  const double norm = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
  if (!(std::abs(norm - 1.0) <= 1e-2)) {
    char message[160];
    std::snprintf(message, sizeof(message),
                  "quaternion (qx qy qz qw) has norm %.4g, expected a unit quaternion", norm);
    throw InputError(path, line, message);
  }
  *timestamp = v[0];
  return MakePose(RotationFromQuaternion(v[4], v[5], v[6], v[7]),
                  Eigen::Vector3d(v[1], v[2], v[3]));
}

int64_t ParseFrameIndex(std::string_view token, const std::string& path, int line) {
  int64_t index = 0;
  if (!TryParseInt64(token, &index)) {
    double value = 0;
    if (!TryParseDouble(token, &value) || value != std::floor(value) || std::abs(value) > 1e15) {
      throw InputError(
          path, line,
          "column 1: expected a frame index (integer), found \"" + std::string(token) + "\"");
    }
    index = static_cast<int64_t>(value);
  }
  if (index < 0) {
    throw InputError(path, line, "frame index " + std::to_string(index) + " is negative");
  }
  return index;
}

// Parses a trajectory file line by line (from a buffer, or from a file read in chunks).
class TrajectoryParser {
 public:
  TrajectoryParser(const std::string& path, TrajectoryFormat format, size_t expected_lines)
      : format_(format) {
    trajectory_.path = path;
    trajectory_.world_from_cam.reserve(expected_lines);
    trajectory_.frame_ids.reserve(expected_lines);
    if (format == TrajectoryFormat::kTum || format == TrajectoryFormat::kAuto)
      trajectory_.timestamps_s.reserve(expected_lines);
  }

  void Add(const TextLine& line) {
    if (IsBlankOrComment(line.text)) return;
    const std::string& path = trajectory_.path;
    Trajectory& trajectory = trajectory_;
    SplitFields(line.text, &fields_);
    if (format_ == TrajectoryFormat::kAuto) {
      format_ = FormatFromColumns(fields_.size(), path, line.number);
    }
    if (first_line_ == 0) first_line_ = line.number;
    if (fields_.size() != ColumnsOf(format_)) {
      throw InputError(path, line.number,
                       "expected " + Describe(format_) + " as on line " +
                           std::to_string(first_line_) + ", found " +
                           std::to_string(fields_.size()) + " fields");
    }
    switch (format_) {
      case TrajectoryFormat::kKitti:
        trajectory.frame_ids.push_back(static_cast<int64_t>(trajectory.size()));
        trajectory.world_from_cam.push_back(ParseKittiPose(fields_, 0, path, line.number));
        break;
      case TrajectoryFormat::kKittiIndexed: {
        const int64_t index = ParseFrameIndex(fields_[0], path, line.number);
        if (!trajectory.frame_ids.empty() && index <= trajectory.frame_ids.back()) {
          throw InputError(path, line.number,
                           "frame index " + std::to_string(index) +
                               " does not increase (previous " +
                               std::to_string(trajectory.frame_ids.back()) + ")");
        }
        trajectory.frame_ids.push_back(index);
        trajectory.world_from_cam.push_back(ParseKittiPose(fields_, 1, path, line.number));
        break;
      }
      case TrajectoryFormat::kTum: {
        double stamp = 0;
        Pose pose = ParseTumPose(fields_, path, line.number, &stamp);
        if (!trajectory.timestamps_s.empty() && stamp <= trajectory.timestamps_s.back()) {
          char message[128];
          std::snprintf(message, sizeof(message),
                        "timestamp %.9g does not increase (previous %.9g)", stamp,
                        trajectory.timestamps_s.back());
          throw InputError(path, line.number, message);
        }
        trajectory.frame_ids.push_back(static_cast<int64_t>(trajectory.size()));
        trajectory.timestamps_s.push_back(stamp);
        trajectory.world_from_cam.push_back(pose);
        break;
      }
      default:
        throw InputError(path, 0, "is a snippet folder format, not a trajectory file");
    }
  }

  Trajectory Finish() {
    if (trajectory_.world_from_cam.empty()) {
      throw InputError(trajectory_.path, 0,
                       std::string("contains no poses (") + kColumnsExpected + ")");
    }
    trajectory_.format = format_;
    if (trajectory_.timestamps_s.empty()) trajectory_.timestamps_s.shrink_to_fit();
    return std::move(trajectory_);
  }

 private:
  Trajectory trajectory_;
  TrajectoryFormat format_;
  std::vector<std::string_view> fields_;
  int first_line_ = 0;
};

Trajectory ParseTrajectory(std::string_view content, const std::string& path,
                           TrajectoryFormat format) {
  // One pose a line at most: reserved, so that 4541 poses are not copied a dozen times over.
  const size_t lines = static_cast<size_t>(std::count(content.begin(), content.end(), '\n')) + 1;
  TrajectoryParser parser(path, format, lines);
  LineReader reader(content);
  TextLine line;
  while (reader.Next(&line)) parser.Add(line);
  return parser.Finish();
}

}  // namespace

TrajectoryFormat DetectFormat(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return TrajectoryFormat::kSnippets;
  // The first data line decides: read the file's start, and all of it only when that holds
  // no complete data line (a long comment header).
  constexpr size_t kPrefix = 1 << 16;
  std::string content = ReadTextPrefix(path, kPrefix);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool whole = content.size() < kPrefix || attempt == 1;
    LineReader reader(content);
    TextLine line;
    std::vector<std::string_view> fields;
    while (reader.Next(&line)) {
      if (IsBlankOrComment(line.text)) continue;
      // A line cut by the prefix is not known whole: read the whole file.
      const bool cut =
          !whole && line.text.data() + line.text.size() == content.data() + content.size();
      if (cut) break;
      SplitFields(line.text, &fields);
      return FormatFromColumns(fields.size(), path, line.number);
    }
    if (whole) break;
    content = ReadTextFile(path);
  }
  throw InputError(path, 0, std::string("contains no poses (") + kColumnsExpected + ")");
}

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  return ReadTrajectory(path, format, nullptr);
}

Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format, uint64_t* fnv1a64) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError(path, 0,
                     "is a folder; a full trajectory file was expected here (snippet folders "
                     "are read as predictions for the snippet ATE)");
  }
  if (format == TrajectoryFormat::kSnippets) {
    throw InputError(path, 0, "--format snippets needs a folder of %06d.txt snippet files");
  }
  // Read in chunks and parsed as they come: the file is never held whole (its pages would be
  // faulted in only to be parsed once). Lines of at least ~40 bytes: the poses' estimate (at
  // most a million reserved; a longer file grows them).
  const auto size = fs::file_size(path, ec);
  const size_t expected = ec ? 0 : std::min<size_t>(static_cast<size_t>(size / 40 + 1), 1 << 20);
  TrajectoryParser parser(path, format, expected);
  uint64_t hash = kFnv1a64Basis;
  ReadFileLines(
      path, [&](const TextLine& line) { parser.Add(line); },
      [&](std::string_view bytes) { hash = Fnv1a64(hash, bytes); });
  if (fnv1a64 != nullptr) *fnv1a64 = hash;
  return parser.Finish();
}

void CheckTrajectory(const Trajectory& t) {
  const std::string& path = t.path;
  if (t.format != TrajectoryFormat::kKitti && t.format != TrajectoryFormat::kKittiIndexed &&
      t.format != TrajectoryFormat::kTum) {
    throw InputError(path, 0,
                     "has format " + EnumName(t.format) + " (expected kitti, kitti13 or tum)");
  }
  if (t.world_from_cam.empty()) throw InputError(path, 0, "contains no poses");
  if (t.frame_ids.size() != t.size()) {
    throw InputError(path, 0,
                     "has " + std::to_string(t.frame_ids.size()) + " frame ids for " +
                         std::to_string(t.size()) + " poses (expected one per pose)");
  }
  const bool stamped = t.format == TrajectoryFormat::kTum || !t.timestamps_s.empty();
  if (stamped && t.timestamps_s.size() != t.size()) {
    throw InputError(path, 0,
                     "has " + std::to_string(t.timestamps_s.size()) + " timestamps for " +
                         std::to_string(t.size()) + " poses (expected one per pose)");
  }
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string pose = "pose " + std::to_string(i);
    const Pose& p = t.world_from_cam[i];
    if (!p.allFinite()) throw InputError(path, 0, pose + " holds a NaN or infinite number");
    if (p(3, 0) != 0 || p(3, 1) != 0 || p(3, 2) != 0 || p(3, 3) != 1)
      throw InputError(path, 0, pose + ": its last row is not 0 0 0 1");
    CheckRotation(p.block<3, 3>(0, 0), path, 0, pose + ": the 3x3 part");
    if (t.frame_ids[i] < 0)
      throw InputError(path, 0,
                       pose + ": frame id " + std::to_string(t.frame_ids[i]) + " is negative");
    if (i > 0 && t.frame_ids[i] <= t.frame_ids[i - 1])
      throw InputError(path, 0,
                       pose + ": frame id " + std::to_string(t.frame_ids[i]) +
                           " does not increase (previous " + std::to_string(t.frame_ids[i - 1]) +
                           ")");
    if (t.format == TrajectoryFormat::kKitti && t.frame_ids[i] != static_cast<int64_t>(i))
      throw InputError(path, 0,
                       pose + ": frame id " + std::to_string(t.frame_ids[i]) +
                           " is not its index (expected format kitti13)");
    if (stamped && !std::isfinite(t.timestamps_s[i]))
      throw InputError(path, 0, pose + ": its timestamp is not a finite number");
    if (stamped && i > 0 && t.timestamps_s[i] <= t.timestamps_s[i - 1]) {
      char message[128];
      std::snprintf(message, sizeof(message), ": timestamp %.9g does not increase (previous %.9g)",
                    t.timestamps_s[i], t.timestamps_s[i - 1]);
      throw InputError(path, 0, pose + message);
    }
  }
}

SnippetSet ReadSnippetFolder(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(folder, 0, "is not a folder (expected SfMLearner snippet files %06d.txt)");
  }
  SnippetSet set;
  set.path = folder;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".txt") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), ::isdigit)) continue;
    const std::string path = entry.path().string();
    Trajectory poses = ParseTrajectory(ReadTextFile(path), path, TrajectoryFormat::kTum);
    Snippet snippet;
    snippet.first_frame = FrameNumberOf(path);
    snippet.timestamps_s = std::move(poses.timestamps_s);
    snippet.first_from_cam = std::move(poses.world_from_cam);
    snippet.path = path;
    set.snippets.push_back(std::move(snippet));
  }
  if (set.snippets.empty()) {
    throw InputError(folder, 0, "contains no snippet files (expected %06d.txt in TUM format)");
  }
  std::sort(set.snippets.begin(), set.snippets.end(),
            [](const Snippet& a, const Snippet& b) { return a.first_frame < b.first_frame; });
  return set;
}

std::vector<double> ReadTimes(const std::string& path) { return ReadTimesFile(path); }

std::string FormatKitti(const Trajectory& trajectory, bool with_index) {
  std::string out;
  out.reserve(trajectory.size() * 12 * 26);
  char buffer[40];
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (with_index) {
      out += std::to_string(trajectory.frame_ids.empty() ? static_cast<int64_t>(i)
                                                         : trajectory.frame_ids[i]);
      out += ' ';
    }
    const Pose& pose = trajectory.world_from_cam[i];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buffer, sizeof(buffer), "%.17g", pose(r, c));
        out += buffer;
        out += (r == 2 && c == 3) ? '\n' : ' ';
      }
    }
  }
  return out;
}

std::string FormatTum(const Trajectory& trajectory) {
  std::string out;
  char buffer[256];
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Pose& pose = trajectory.world_from_cam[i];
    Eigen::Quaterniond q(Eigen::Matrix3d(pose.topLeftCorner<3, 3>()));
    q.normalize();
    const double stamp =
        trajectory.timestamps_s.empty() ? static_cast<double>(i) * 0.1 : trajectory.timestamps_s[i];
    std::snprintf(buffer, sizeof(buffer), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  stamp, pose(0, 3), pose(1, 3), pose(2, 3), q.x(), q.y(), q.z(), q.w());
    out += buffer;
  }
  return out;
}

}  // namespace idvo::evaluate
