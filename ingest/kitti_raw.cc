#include "ingest/kitti_raw.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "ReadVelodyneScan copies little-endian float32 as stored by KITTI; add a byte swap here"
#endif

namespace idvo::ingest {
namespace {

constexpr int64_t kNsPerSecond = 1000000000;
constexpr const char* kTimestampExample = "2011-09-26 13:02:25.961661696";

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

bool AllDigits(std::string_view text) {
  if (text.empty()) return false;
  for (char c : text) {
    if (!IsDigit(c)) return false;
  }
  return true;
}

// The value of the decimal digits text[pos, pos + count) (caller checked they are digits).
int64_t Digits(std::string_view text, size_t pos, size_t count) {
  int64_t value = 0;
  for (size_t i = pos; i < pos + count; ++i) value = value * 10 + (text[i] - '0');
  return value;
}

std::string_view TrimSpaces(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

bool IsLeapYear(int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int DaysInMonth(int64_t y, int64_t m) {
  static const int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && IsLeapYear(y) ? 29 : kDays[m - 1];
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
int64_t DaysFromCivil(int64_t y, int64_t m, int64_t d) {
  y -= m <= 2 ? 1 : 0;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;                                    // [0, 399]
  const int64_t doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;  // [0, 365]
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;            // [0, 146096]
  return era * 146097 + doe - 719468;
}

// The inverse of DaysFromCivil (civil_from_days).
void CivilFromDays(int64_t z, int64_t* y, int64_t* m, int64_t* d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;                                       // [0, 146096]
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;  // [0, 399]
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);                // [0, 365]
  const int64_t mp = (5 * doy + 2) / 153;                                     // [0, 11]
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = yoe + era * 400 + (*m <= 2 ? 1 : 0);
}

// ---- OXTS fields, in file order (oxts/dataformat.txt).

constexpr size_t kOxtsFields = 30;
constexpr size_t kOxtsDoubles = 25;
constexpr const char* kOxtsNames[kOxtsFields] = {
    "lat",          "lon",     "alt",     "roll",    "pitch",   "yaw",    "vn", "ve",
    "vf",           "vl",      "vu",      "ax",      "ay",      "az",     "af", "al",
    "au",           "wx",      "wy",      "wz",      "wf",      "wl",     "wu", "pos_accuracy",
    "vel_accuracy", "navstat", "numsats", "posmode", "velmode", "orimode"};
constexpr double OxtsPacket::*kOxtsDoubleFields[kOxtsDoubles] = {
    &OxtsPacket::lat,         &OxtsPacket::lon, &OxtsPacket::alt, &OxtsPacket::roll,
    &OxtsPacket::pitch,       &OxtsPacket::yaw, &OxtsPacket::vn,  &OxtsPacket::ve,
    &OxtsPacket::vf,          &OxtsPacket::vl,  &OxtsPacket::vu,  &OxtsPacket::ax,
    &OxtsPacket::ay,          &OxtsPacket::az,  &OxtsPacket::af,  &OxtsPacket::al,
    &OxtsPacket::au,          &OxtsPacket::wx,  &OxtsPacket::wy,  &OxtsPacket::wz,
    &OxtsPacket::wf,          &OxtsPacket::wl,  &OxtsPacket::wu,  &OxtsPacket::pos_accuracy,
    &OxtsPacket::vel_accuracy};
constexpr int OxtsPacket::*kOxtsIntFields[kOxtsFields - kOxtsDoubles] = {
    &OxtsPacket::navstat, &OxtsPacket::numsats, &OxtsPacket::posmode, &OxtsPacket::velmode,
    &OxtsPacket::orimode};

std::string OxtsExpected() {
  std::string names;
  for (const char* name : kOxtsNames) names += std::string(names.empty() ? "" : " ") + name;
  return "expected one line of 30 numbers (" + names + "; see oxts/dataformat.txt)";
}

// ---- Split lists.

// "2011_09_26"
bool IsDate(std::string_view text) {
  if (text.size() != 10 || text[4] != '_' || text[7] != '_') return false;
  return AllDigits(text.substr(0, 4)) && AllDigits(text.substr(5, 2)) &&
         AllDigits(text.substr(8, 2));
}

bool ParseFrameNumber(std::string_view text, int64_t* frame) {
  return AllDigits(text) && text.size() <= 18 && TryParseInt64(text, frame);
}

std::string Quoted(std::string_view text) { return "\"" + std::string(text) + "\""; }

// Splits at every '/', keeping empty items (so "a//b" has three).
void SplitPath(std::string_view text, std::vector<std::string_view>* parts) {
  parts->clear();
  size_t start = 0;
  while (true) {
    const size_t slash = text.find('/', start);
    parts->push_back(text.substr(start, slash == std::string_view::npos ? slash : slash - start));
    if (slash == std::string_view::npos) return;
    start = slash + 1;
  }
}

template <typename Fn>
void ForEachDataLine(const std::string& path, Fn&& fn) {
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    fn(TrimSpaces(line.text), line.number);
  }
}

}  // namespace

bool IsDriveName(std::string_view text) {
  constexpr std::string_view kDrive = "_drive_";
  if (text.size() < 10 + kDrive.size() + 4 || !IsDate(text.substr(0, 10)) ||
      text.substr(10, kDrive.size()) != kDrive || !AllDigits(text.substr(10 + kDrive.size(), 4))) {
    return false;
  }
  const std::string_view suffix = text.substr(10 + kDrive.size() + 4);
  return suffix.empty() || suffix == "_sync" || suffix == "_extract";
}

// ---- Timestamps

bool ParseKittiTimestamp(std::string_view text, TimestampNs* ns) {
  // YYYY-MM-DD HH:MM:SS.nnnnnnnnn
  // 0    5  8  11 14 17 20
  if (text.size() != 29) return false;
  static constexpr char kLayout[] = "dddd-dd-dd dd:dd:dd.ddddddddd";
  for (size_t i = 0; i < text.size(); ++i) {
    if (kLayout[i] == 'd' ? !IsDigit(text[i]) : text[i] != kLayout[i]) return false;
  }
  const int64_t year = Digits(text, 0, 4), month = Digits(text, 5, 2), day = Digits(text, 8, 2);
  const int64_t hour = Digits(text, 11, 2), minute = Digits(text, 14, 2);
  const int64_t second = Digits(text, 17, 2), fraction = Digits(text, 20, 9);
  if (month < 1 || month > 12 || day < 1 || day > DaysInMonth(year, month)) return false;
  if (hour > 23 || minute > 59 || second > 59) return false;
  const int64_t seconds =
      DaysFromCivil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second;
  // int64 nanoseconds span the years 1677..2262; anything outside does not fit.
  // Before 1970 the sum is formed from (seconds + 1) so that the earliest representable
  // instant (1677-09-21 00:12:43.145224192) does not overflow on the way.
  const bool borrow = seconds < 0 && fraction > 0;
  int64_t value = 0;
  if (__builtin_mul_overflow(borrow ? seconds + 1 : seconds, kNsPerSecond, &value) ||
      __builtin_add_overflow(value, borrow ? fraction - kNsPerSecond : fraction, &value)) {
    return false;
  }
  *ns = value;
  return true;
}

std::string FormatKittiTimestamp(TimestampNs ns) {
  int64_t seconds = ns / kNsPerSecond;
  int64_t fraction = ns % kNsPerSecond;
  if (fraction < 0) {  // floor division for stamps before 1970
    fraction += kNsPerSecond;
    seconds -= 1;
  }
  int64_t days = seconds / 86400;
  int64_t in_day = seconds % 86400;
  if (in_day < 0) {
    in_day += 86400;
    days -= 1;
  }
  int64_t year = 0, month = 0, day = 0;
  CivilFromDays(days, &year, &month, &day);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%04lld-%02lld-%02lld %02lld:%02lld:%02lld.%09lld",
                static_cast<long long>(year), static_cast<long long>(month),
                static_cast<long long>(day), static_cast<long long>(in_day / 3600),
                static_cast<long long>(in_day / 60 % 60), static_cast<long long>(in_day % 60),
                static_cast<long long>(fraction));
  return buffer;
}

std::vector<TimestampNs> ReadKittiTimestamps(const std::string& path) {
  const std::string content = ReadTextFile(path);
  std::vector<TimestampNs> stamps;
  LineReader reader(content);
  TextLine line;
  int blank_line = 0;  // the first blank line; only trailing blank lines are allowed
  int previous_line = 0;
  while (reader.Next(&line)) {
    const std::string_view text = TrimSpaces(line.text);
    if (text.empty()) {
      if (blank_line == 0) blank_line = line.number;
      continue;
    }
    // Line i is frame i: a blank line inside the file would shift every later frame.
    const int bad_line = blank_line != 0 ? blank_line : line.number;
    TimestampNs ns = 0;
    if (blank_line != 0 || !ParseKittiTimestamp(text, &ns)) {
      throw InputError(path, bad_line,
                       std::string("expected a timestamp like ") + kTimestampExample + ", found " +
                           Quoted(blank_line != 0 ? std::string_view() : text));
    }
    if (!stamps.empty() && ns < stamps.back()) {
      throw InputError(path, line.number,
                       "timestamp " + std::string(text) + " is earlier than the one on line " +
                           std::to_string(previous_line) + " (" +
                           FormatKittiTimestamp(stamps.back()) + "); timestamps must not decrease");
    }
    stamps.push_back(ns);
    previous_line = line.number;
  }
  if (stamps.empty()) {
    throw InputError(
        path, 0,
        std::string("no timestamps (empty file), expected one a line like ") + kTimestampExample);
  }
  return stamps;
}

std::vector<double> SecondsFromStart(const std::vector<TimestampNs>& stamps) {
  std::vector<double> seconds;
  seconds.reserve(stamps.size());
  // The difference is an exact integer; one division rounds it to the nearest double, so
  // spans up to 2^53 ns (104 days) keep every nanosecond.
  for (TimestampNs ns : stamps) {
    seconds.push_back(static_cast<double>(ns - stamps.front()) / static_cast<double>(kNsPerSecond));
  }
  return seconds;
}

// ---- OXTS

OxtsPacket ParseOxtsPacket(std::string_view content, const std::string& path) {
  LineReader reader(content);
  TextLine line;
  TextLine data;
  while (reader.Next(&line)) {
    if (TrimSpaces(line.text).empty()) continue;
    if (data.number != 0) {
      throw InputError(path, line.number, OxtsExpected() + ", found a second line");
    }
    data = line;
  }
  if (data.number == 0) {
    throw InputError(path, 0, "empty (a truncated file?), " + OxtsExpected());
  }
  std::vector<std::string_view> fields;
  SplitFields(data.text, &fields);
  if (fields.size() != kOxtsFields) {
    throw InputError(path, data.number,
                     OxtsExpected() + ", found " + std::to_string(fields.size()) +
                         (fields.size() < kOxtsFields ? " (a truncated file?)" : ""));
  }
  OxtsPacket packet;
  for (size_t i = 0; i < kOxtsDoubles; ++i) {
    double& value = packet.*kOxtsDoubleFields[i];
    if (!TryParseDouble(fields[i], &value)) {
      ParseDouble(fields[i], path, data.number,
                  "field " + std::to_string(i + 1) + " (" + kOxtsNames[i] + ")");
    }
  }
  for (size_t i = kOxtsDoubles; i < kOxtsFields; ++i) {
    const std::string what = "field " + std::to_string(i + 1) + " (" + kOxtsNames[i] + ")";
    const int64_t value = ParseInt64(fields[i], path, data.number, what);
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
      throw InputError(path, data.number,
                       what + ": " + std::string(fields[i]) + " is out of range");
    }
    packet.*kOxtsIntFields[i - kOxtsDoubles] = static_cast<int>(value);
  }
  return packet;
}

OxtsPacket ReadOxtsPacket(const std::string& path) {
  return ParseOxtsPacket(ReadTextFile(path), path);
}

std::string FormatOxtsPacket(const OxtsPacket& packet) {
  std::string out;
  char buffer[40];
  for (size_t i = 0; i < kOxtsDoubles; ++i) {
    std::snprintf(buffer, sizeof(buffer), "%.14g ", packet.*kOxtsDoubleFields[i]);
    out += buffer;
  }
  for (size_t i = 0; i < kOxtsFields - kOxtsDoubles; ++i) {
    std::snprintf(buffer, sizeof(buffer), i + 1 < kOxtsFields - kOxtsDoubles ? "%d " : "%d\n",
                  packet.*kOxtsIntFields[i]);
    out += buffer;
  }
  return out;
}

std::vector<Pose> OxtsToPoses(const std::vector<OxtsPacket>& packets) {
  std::vector<Pose> poses;
  if (packets.empty()) return poses;
  poses.reserve(packets.size());
  const double scale = std::cos(packets.front().lat * kPi / 180.0);
  auto world_from_imu = [scale](const OxtsPacket& p) {
    const Eigen::Vector3d t(
        scale * p.lon * kPi * kEarthRadiusM / 180.0,
        scale * kEarthRadiusM * std::log(std::tan((90.0 + p.lat) * kPi / 360.0)), p.alt);
    const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    return MakePose(rotation, t);
  };
  const Pose world_from_imu0 = world_from_imu(packets.front());
  const Eigen::Matrix3d imu0_from_world = world_from_imu0.topLeftCorner<3, 3>().transpose();
  for (const OxtsPacket& packet : packets) {
    const Pose world_from_imu_i = world_from_imu(packet);
    // inv(T_0) T_i, with the translation difference taken before the rotation: Mercator
    // coordinates are ~1e6 m, and subtracting them first keeps sub-micrometre accuracy.
    poses.push_back(MakePose(imu0_from_world * world_from_imu_i.topLeftCorner<3, 3>(),
                             imu0_from_world * (world_from_imu_i.topRightCorner<3, 1>() -
                                                world_from_imu0.topRightCorner<3, 1>())));
  }
  return poses;
}

// ---- Velodyne

static_assert(sizeof(VelodynePoint) == 16, "VelodynePoint must be 4 packed float32");

std::vector<VelodynePoint> ReadVelodyneScan(const std::string& path) {
  const std::string bytes = ReadTextFile(path);
  if (bytes.size() % sizeof(VelodynePoint) != 0) {
    throw InputError(path, 0,
                     "truncated: " + std::to_string(bytes.size()) +
                         " bytes is not a multiple of 16 (float32 x y z reflectance per point)");
  }
  std::vector<VelodynePoint> points(bytes.size() / sizeof(VelodynePoint));
  if (!points.empty()) std::memcpy(points.data(), bytes.data(), bytes.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const VelodynePoint& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(p.reflectance)) {
      throw InputError(path, 0,
                       "point " + std::to_string(i) + " (byte offset " + std::to_string(16 * i) +
                           ") has a NaN or infinite value; expected finite float32 x y z "
                           "reflectance");
    }
  }
  return points;
}

std::string FormatVelodyneScan(const std::vector<VelodynePoint>& points) {
  std::string bytes(points.size() * sizeof(VelodynePoint), '\0');
  if (!points.empty()) std::memcpy(bytes.data(), points.data(), bytes.size());
  return bytes;
}

// ---- Splits

std::vector<std::string> ReadSceneList(const std::string& path) {
  std::vector<std::string> scenes;
  ForEachDataLine(path, [&](std::string_view text, int number) {
    if (!IsDriveName(text)) {
      throw InputError(path, number,
                       "expected a drive name like 2011_09_26_drive_0117, found " + Quoted(text));
    }
    scenes.emplace_back(text);
  });
  return scenes;
}

std::vector<ImageRef> ReadImageList(const std::string& path) {
  std::vector<ImageRef> refs;
  std::vector<std::string_view> parts;
  ForEachDataLine(path, [&](std::string_view text, int number) {
    SplitPath(text, &parts);
    ImageRef ref;
    const bool ok = parts.size() == 5 && IsDate(parts[0]) && IsDriveName(parts[1]) &&
                    parts[1].substr(0, 10) == parts[0] && parts[2].size() == 8 &&
                    parts[2].substr(0, 7) == "image_0" && parts[2][7] >= '0' &&
                    parts[2][7] <= '3' && parts[3] == "data" && parts[4].size() > 4 &&
                    parts[4].substr(parts[4].size() - 4) == ".png" &&
                    ParseFrameNumber(parts[4].substr(0, parts[4].size() - 4), &ref.frame);
    if (!ok) {
      throw InputError(
          path, number,
          "expected an image like "
          "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png, found " +
              Quoted(text));
    }
    ref.date = std::string(parts[0]);
    ref.drive = std::string(parts[1]);
    ref.camera = parts[2][7] - '0';
    refs.push_back(std::move(ref));
  });
  return refs;
}

std::string FormatImageRef(const ImageRef& ref) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "/image_%02d/data/%010lld.png", ref.camera,
                static_cast<long long>(ref.frame));
  return ref.date + "/" + ref.drive + buffer;
}

std::vector<FrameRef> ReadFrameList(const std::string& path) {
  std::vector<FrameRef> refs;
  std::vector<std::string_view> fields;
  ForEachDataLine(path, [&](std::string_view text, int number) {
    SplitFields(text, &fields);
    FrameRef ref;
    const bool raw = fields.size() == 3 && IsDate(fields[0]) && IsDriveName(fields[1]) &&
                     fields[1].substr(0, 10) == fields[0] &&
                     ParseFrameNumber(fields[2], &ref.frame);
    // The odometry form idvo synth writes: "sequences 09 000386".
    const bool odometry = fields.size() == 3 && fields[0] == "sequences" && AllDigits(fields[1]) &&
                          fields[1].size() == 2 && ParseFrameNumber(fields[2], &ref.frame);
    if (!raw && !odometry) {
      throw InputError(path, number,
                       "expected \"date drive frame\" like "
                       "\"2011_09_26 2011_09_26_drive_0009_sync 0000000386\" (or \"sequences 09 "
                       "000386\"), found " +
                           Quoted(text));
    }
    ref.date = std::string(fields[0]);
    ref.drive = std::string(fields[1]);
    refs.push_back(std::move(ref));
  });
  return refs;
}

std::string FormatFrameRef(const FrameRef& ref) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), " %010lld", static_cast<long long>(ref.frame));
  return ref.date + " " + ref.drive + buffer;
}

}  // namespace idvo::ingest
