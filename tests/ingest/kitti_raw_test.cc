#include "ingest/kitti_raw.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace idvo::ingest {
namespace {

using testing::EigenNear;
using testing::ExpectInputError;
using testing::TempDir;

std::string Drive(const std::string& data) {
  return data + "/kitti/raw_samples/2011_09_26/2011_09_26_drive_0001_sync";
}

std::vector<std::string> Lines(const std::string& content) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < content.size()) {
    const size_t end = content.find('\n', start);
    lines.push_back(content.substr(start, end - start));
    start = end == std::string::npos ? content.size() : end + 1;
  }
  return lines;
}

// ---- Timestamps

TEST(ParseKittiTimestamp, ParsesToNanosecondsSinceTheEpoch) {
  TimestampNs ns = -7;
  ASSERT_TRUE(ParseKittiTimestamp("1970-01-01 00:00:00.000000000", &ns));
  EXPECT_EQ(ns, 0);
  ASSERT_TRUE(ParseKittiTimestamp("1970-01-01 00:00:01.000000001", &ns));
  EXPECT_EQ(ns, 1000000001);
  ASSERT_TRUE(ParseKittiTimestamp("1969-12-31 23:59:59.999999999", &ns));
  EXPECT_EQ(ns, -1);
  // calendar.timegm(2011-09-26 13:02:25) * 10^9 + 961661696
  ASSERT_TRUE(ParseKittiTimestamp("2011-09-26 13:02:25.961661696", &ns));
  EXPECT_EQ(ns, 1317042145961661696);
  ASSERT_TRUE(ParseKittiTimestamp("2012-02-29 00:00:00.000000000", &ns));
  ASSERT_TRUE(ParseKittiTimestamp("2000-02-29 23:59:59.500000000", &ns));
  EXPECT_EQ(FormatKittiTimestamp(ns), "2000-02-29 23:59:59.500000000");
}

TEST(ParseKittiTimestamp, RejectsAnythingButTheExactForm) {
  TimestampNs ns = 0;
  for (const char* bad : {
           "",
           "2011-09-26 13:02:25.96166169",    // 8 fractional digits
           "2011-09-26 13:02:25.9616616960",  // 10
           "2011-09-26 13:02:25",             // none
           "2011-09-26T13:02:25.961661696",   // ISO separator
           "2011-09-26 13:02:25.961661696 ",  // trailing space
           " 2011-09-26 13:02:25.961661696",  // leading space
           "2011-9-26 13:02:25.9616616960",   // one-digit month
           "2011-13-26 13:02:25.961661696",   // month 13
           "2011-00-26 13:02:25.961661696",   // month 0
           "2011-09-31 13:02:25.961661696",   // 31 September
           "2011-02-29 13:02:25.961661696",   // not a leap year
           "1900-02-29 13:02:25.961661696",   // not a leap year either
           "2011-09-00 13:02:25.961661696",   // day 0
           "2011-09-26 24:02:25.961661696",   // hour 24
           "2011-09-26 13:60:25.961661696",   // minute 60
           "2011-09-26 13:02:60.961661696",   // second 60
           "2011-09-26 13:02:25,961661696",   // comma
           "2011-09-26 13:02:2a.961661696",   // letter
           "+011-09-26 13:02:25.961661696",   // sign
           "2262-04-12 00:00:00.000000000",   // beyond int64 nanoseconds
           "1677-09-21 00:12:43.145224191",   // before int64 nanoseconds
       }) {
    EXPECT_FALSE(ParseKittiTimestamp(bad, &ns)) << '"' << bad << '"';
  }
}

TEST(FormatKittiTimestamp, CoversTheWholeInt64Range) {
  const TimestampNs max = std::numeric_limits<int64_t>::max();
  const TimestampNs min = std::numeric_limits<int64_t>::min();
  EXPECT_EQ(FormatKittiTimestamp(max), "2262-04-11 23:47:16.854775807");
  EXPECT_EQ(FormatKittiTimestamp(min), "1677-09-21 00:12:43.145224192");
  EXPECT_EQ(FormatKittiTimestamp(-1), "1969-12-31 23:59:59.999999999");
  TimestampNs ns = 0;
  ASSERT_TRUE(ParseKittiTimestamp(FormatKittiTimestamp(max), &ns));
  EXPECT_EQ(ns, max);
  ASSERT_TRUE(ParseKittiTimestamp(FormatKittiTimestamp(min), &ns));
  EXPECT_EQ(ns, min);
}

// The civil-date arithmetic agrees with the C library (timegm / gmtime_r on UTC) and Format
// and Parse are inverse, on random instants between 1700 and 2250.
TEST(FormatKittiTimestamp, AgreesWithGmtimeAndRoundTrips) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> seconds_dist(-8'520'000'000LL, 8'830'000'000LL);
  std::uniform_int_distribution<int64_t> fraction_dist(0, 999'999'999);
  for (int i = 0; i < 20000; ++i) {
    const int64_t seconds = seconds_dist(rng);
    const int64_t fraction = fraction_dist(rng);
    const TimestampNs ns = seconds * 1'000'000'000 + fraction;
    const std::string text = FormatKittiTimestamp(ns);
    const std::time_t t = static_cast<std::time_t>(seconds);
    std::tm tm{};
    ASSERT_NE(gmtime_r(&t, &tm), nullptr);
    char expected[64];
    std::strftime(expected, sizeof(expected), "%Y-%m-%d %H:%M:%S", &tm);
    char fraction_text[16];
    std::snprintf(fraction_text, sizeof(fraction_text), ".%09lld",
                  static_cast<long long>(fraction));
    ASSERT_EQ(text, std::string(expected) + fraction_text) << ns;
    TimestampNs back = 0;
    ASSERT_TRUE(ParseKittiTimestamp(text, &back)) << text;
    ASSERT_EQ(back, ns) << text;
  }
}

TEST(ReadKittiTimestampsRealData, EveryLineFormatsBackIdentically) {
  IDVO_REQUIRE_SHARED_DATA(data);
  for (const char* name :
       {"image_02/timestamps.txt", "oxts/timestamps.txt", "velodyne_points/timestamps.txt",
        "velodyne_points/timestamps_start.txt", "velodyne_points/timestamps_end.txt"}) {
    SCOPED_TRACE(name);
    const std::string path = Drive(data) + "/" + name;
    const std::vector<TimestampNs> stamps = ReadKittiTimestamps(path);
    const std::vector<std::string> lines = Lines(testing::ReadAll(path));
    ASSERT_EQ(stamps.size(), 108u);
    ASSERT_EQ(lines.size(), stamps.size());
    std::string out;
    for (size_t i = 0; i < stamps.size(); ++i) {
      EXPECT_EQ(FormatKittiTimestamp(stamps[i]), lines[i]);
      out += FormatKittiTimestamp(stamps[i]) + "\n";
    }
    EXPECT_EQ(out, testing::ReadAll(path));
  }
}

TEST(ReadKittiTimestampsRealData, DifferencesAreExactToTheNanosecond) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::vector<TimestampNs> image =
      ReadKittiTimestamps(Drive(data) + "/image_02/timestamps.txt");
  EXPECT_EQ(image.front(), 1317042145961661696);
  // 13:02:26.064785152 - 13:02:25.961661696; 13:02:36.998492672 - 13:02:25.961661696
  EXPECT_EQ(image[1] - image[0], 103123456);
  EXPECT_EQ(image.back() - image.front(), 11036830976);
  const std::vector<double> seconds = SecondsFromStart(image);
  ASSERT_EQ(seconds.size(), image.size());
  EXPECT_EQ(seconds[0], 0.0);
  EXPECT_EQ(seconds[1], 0.103123456);
  EXPECT_EQ(seconds.back(), 11.036830976);
  for (size_t i = 1; i < seconds.size(); ++i) {
    EXPECT_GT(seconds[i], seconds[i - 1]);
    EXPECT_EQ(std::llround(seconds[i] * 1e9), image[i] - image[0]);
  }
  const std::vector<double> oxts =
      SecondsFromStart(ReadKittiTimestamps(Drive(data) + "/oxts/timestamps.txt"));
  EXPECT_EQ(oxts.back(), 11.04046554);
  const std::vector<double> velo =
      SecondsFromStart(ReadKittiTimestamps(Drive(data) + "/velodyne_points/timestamps.txt"));
  EXPECT_EQ(velo.back(), 11.036835479);
}

TEST(SecondsFromStart, EmptyAndSingle) {
  EXPECT_TRUE(SecondsFromStart({}).empty());
  EXPECT_EQ(SecondsFromStart({42}), std::vector<double>{0.0});
}

TEST(ReadKittiTimestamps, AcceptsCrlfAndTrailingBlankLines) {
  TempDir dir;
  const std::string path =
      dir.Write("t.txt", "2011-09-26 13:02:25.961661696\r\n2011-09-26 13:02:25.961661696\r\n\n\n");
  EXPECT_EQ(ReadKittiTimestamps(path).size(), 2u);  // equal stamps are non-decreasing
}

TEST(ReadKittiTimestamps, RejectsMalformedStampNamingFileAndLine) {
  TempDir dir;
  const std::string path =
      dir.Write("t.txt", "2011-09-26 13:02:25.961661696\n2011-09-26 13:02:26.06478515\n");
  ExpectInputError([&] { ReadKittiTimestamps(path); }, path + ":2: ",
                   "expected a timestamp like 2011-09-26 13:02:25.961661696, found "
                   "\"2011-09-26 13:02:26.06478515\"");
}

TEST(ReadKittiTimestamps, RejectsBlankLineInsideDecreasingStampsAndEmptyFile) {
  TempDir dir;
  const std::string gap =
      dir.Write("gap.txt", "2011-09-26 13:02:25.961661696\n\n2011-09-26 13:02:26.064785152\n");
  ExpectInputError([&] { ReadKittiTimestamps(gap); }, gap + ":2: ", "found \"\"");
  const std::string back =
      dir.Write("back.txt", "2011-09-26 13:02:26.064785152\n2011-09-26 13:02:25.961661696\n");
  ExpectInputError([&] { ReadKittiTimestamps(back); },
                   back + ":2: ", "earlier than the one on line 1");
  const std::string empty = dir.Write("empty.txt", "");
  ExpectInputError([&] { ReadKittiTimestamps(empty); }, empty + ": ", "no timestamps");
  ExpectInputError([&] { ReadKittiTimestamps(dir.File("none.txt")); }, dir.File("none.txt") + ": ",
                   "cannot open");
}

// ---- OXTS

TEST(ReadOxtsPacketRealData, ReadsAndFormatsBackByteForByte) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = Drive(data) + "/oxts/data/0000000000.txt";
  const OxtsPacket p = ReadOxtsPacket(path);
  EXPECT_EQ(p.lat, 49.015003823272);
  EXPECT_EQ(p.lon, 8.4342971002335);
  EXPECT_EQ(p.alt, 116.43032836914);
  EXPECT_EQ(p.roll, 0.035752);
  EXPECT_EQ(p.pitch, 0.00903);
  EXPECT_EQ(p.yaw, -2.6087069803847);
  EXPECT_EQ(p.vn, -6.811441479104);
  EXPECT_EQ(p.az, 10.209865300506);
  EXPECT_EQ(p.wu, -0.018809330937153);
  EXPECT_EQ(p.pos_accuracy, 0.027658633371879);
  EXPECT_EQ(p.vel_accuracy, 0.012727922061358);
  EXPECT_EQ(p.navstat, 4);
  EXPECT_EQ(p.numsats, 11);
  EXPECT_EQ(p.posmode, 6);
  EXPECT_EQ(p.velmode, 6);
  EXPECT_EQ(p.orimode, 6);
  EXPECT_EQ(FormatOxtsPacket(p), testing::ReadAll(path));
}

TEST(FormatOxtsPacket, RoundTripsFourteenDigitValues) {
  OxtsPacket p;
  p.lat = 48.98254523586;
  p.lon = -8.3945137442;
  p.alt = 1e-5;
  p.yaw = kPi;
  p.wz = -1.2345678901234e-07;
  p.navstat = 4;
  p.numsats = -1;
  const std::string line = FormatOxtsPacket(p);
  EXPECT_EQ(line.rfind("48.98254523586 -8.3945137442 1e-05 0 0 3.1415926535898 ", 0), 0u) << line;
  EXPECT_NE(line.find(" -1.2345678901234e-07 "), std::string::npos) << line;
  EXPECT_EQ(line.substr(line.size() - 12), " 4 -1 0 0 0\n") << line;
  const OxtsPacket back = ParseOxtsPacket(line, "p.txt");
  EXPECT_EQ(back.lat, p.lat);
  EXPECT_EQ(back.wz, p.wz);
  EXPECT_NEAR(back.yaw, kPi, 1e-13);
  EXPECT_EQ(back.numsats, -1);
  EXPECT_EQ(FormatOxtsPacket(back), line);
}

std::string OxtsLine(size_t fields) {
  std::string line;
  for (size_t i = 0; i < fields; ++i) line += (i ? " " : "") + std::to_string(i % 7);
  return line + "\n";
}

TEST(ParseOxtsPacket, RejectsWrongFieldCounts) {
  EXPECT_EQ(ParseOxtsPacket(OxtsLine(30), "o.txt").orimode, 1);  // field 30 = 29 % 7
  ExpectInputError([] { ParseOxtsPacket(OxtsLine(29), "o.txt"); },
                   "o.txt:1: ", "expected one line of 30 numbers (lat lon alt");
  ExpectInputError([] { ParseOxtsPacket(OxtsLine(29), "o.txt"); },
                   "o.txt:1: ", "found 29 (a truncated file?)");
  ExpectInputError([] { ParseOxtsPacket(OxtsLine(31), "o.txt"); }, "o.txt:1: ", "found 31");
  ExpectInputError([] { ParseOxtsPacket(OxtsLine(30) + OxtsLine(30), "o.txt"); },
                   "o.txt:2: ", "found a second line");
}

TEST(ParseOxtsPacket, RejectsEmptyFile) {
  ExpectInputError([] { ParseOxtsPacket("", "o.txt"); }, "o.txt: ", "empty (a truncated file?)");
  ExpectInputError([] { ParseOxtsPacket("\n  \n", "o.txt"); }, "o.txt: ", "empty");
  TempDir dir;
  const std::string path = dir.Write("0000000000.txt", "");
  ExpectInputError([&] { ReadOxtsPacket(path); }, path + ": ", "empty (a truncated file?)");
}

TEST(ParseOxtsPacket, RejectsBadNumbers) {
  std::string line = OxtsLine(30);
  line.replace(line.find(" 3 "), 3, " x ");  // field 4, roll
  ExpectInputError([&] { ParseOxtsPacket(line, "o.txt"); },
                   "o.txt:1: ", "field 4 (roll): expected a finite number, found \"x\"");
  std::string nan_line = "nan" + OxtsLine(30).substr(1);
  ExpectInputError([&] { ParseOxtsPacket(nan_line, "o.txt"); }, "o.txt:1: ", "field 1 (lat)");
  std::string fractional = OxtsLine(29) + " 6.5\n";
  fractional.erase(fractional.find('\n'), 1);
  ExpectInputError([&] { ParseOxtsPacket(fractional, "o.txt"); },
                   "o.txt:1: ", "field 30 (orimode): expected an integer, found \"6.5\"");
}

// ---- OXTS to poses

OxtsPacket Packet(double lat, double lon, double alt, double roll, double pitch, double yaw) {
  OxtsPacket p;
  p.lat = lat;
  p.lon = lon;
  p.alt = alt;
  p.roll = roll;
  p.pitch = pitch;
  p.yaw = yaw;
  return p;
}

constexpr double kLat = 49.015003823272;
constexpr double kLon = 8.4342971002335;

// Degrees of longitude for `metres` east along the parallel of latitude `lat`.
double EastDegrees(double metres, double lat) {
  return metres / (kEarthRadiusM * std::cos(lat * kDegToRad)) * kRadToDeg;
}

TEST(OxtsToPoses, FirstPoseIsIdentity) {
  EXPECT_TRUE(OxtsToPoses({}).empty());
  const std::vector<Pose> poses = OxtsToPoses({Packet(kLat, kLon, 116.4, 0.03, 0.009, -2.6)});
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_TRUE(EigenNear(poses[0], Pose::Identity(), 1e-14));
}

TEST(OxtsToPoses, HundredMetresEastIsHundredMetresAlongX) {
  // Yaw 0 faces east, so x forward = east, y left = north, z up.
  const std::vector<Pose> poses =
      OxtsToPoses({Packet(kLat, kLon, 100, 0, 0, 0),
                   Packet(kLat, kLon + EastDegrees(100, kLat), 102.5, 0, 0, 0)});
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(EigenNear(poses[0], Pose::Identity(), 1e-14));
  Pose expected = Pose::Identity();
  expected.topRightCorner<3, 1>() = Eigen::Vector3d(100, 0, 2.5);
  EXPECT_TRUE(EigenNear(poses[1], expected, 1e-8));
}

TEST(OxtsToPoses, Yaw90DegreesFacesNorth) {
  // 100 m north along the meridian: the Mercator y grows by s r (ln tan) exactly; to first
  // order that is 100 m, off by ~tan(lat) dlat / 2 relative (~1 mm).
  const double dlat = 100.0 / kEarthRadiusM * kRadToDeg;
  const double half_pi = kPi / 2;
  const std::vector<Pose> poses = OxtsToPoses(
      {Packet(kLat, kLon, 0, 0, 0, half_pi), Packet(kLat + dlat, kLon, 0, 0, 0, half_pi),
       Packet(kLat, kLon + EastDegrees(10, kLat), 0, 0, 0, 0)});
  ASSERT_EQ(poses.size(), 3u);
  const double s = std::cos(kLat * kDegToRad);
  auto mercator_y = [s](double lat) {
    return s * kEarthRadiusM * std::log(std::tan((90.0 + lat) * kPi / 360.0));
  };
  const double north = mercator_y(kLat + dlat) - mercator_y(kLat);
  EXPECT_NEAR(north, 100.0, 2e-3);
  // Facing north, north is forward (+x in imu0).
  EXPECT_TRUE(EigenNear(poses[1].topRightCorner<3, 1>(), Eigen::Vector3d(north, 0, 0), 1e-8));
  EXPECT_TRUE(EigenNear(poses[1].topLeftCorner<3, 3>(), Eigen::Matrix3d::Identity(), 1e-15));
  // 10 m east, facing east: east is to the right (-y in imu0), and the vehicle has turned
  // 90 degrees clockwise (yaw -90 relative).
  EXPECT_TRUE(EigenNear(poses[2].topRightCorner<3, 1>(), Eigen::Vector3d(0, -10, 0), 1e-8));
  Eigen::Matrix3d turned;
  turned << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(EigenNear(poses[2].topLeftCorner<3, 3>(), turned, 1e-15));
}

TEST(OxtsToPoses, RotationIsRzRyRxRelativeToTheFirst) {
  const double roll = 0.1, pitch = -0.2, yaw = 0.7;
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(roll), -std::sin(roll), 0, std::sin(roll), std::cos(roll);
  ry << std::cos(pitch), 0, std::sin(pitch), 0, 1, 0, -std::sin(pitch), 0, std::cos(pitch);
  rz << std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1;
  const Eigen::Matrix3d r0 = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<Pose> poses =
      OxtsToPoses({Packet(kLat, kLon, 50, 0, 0, 0.3),
                   Packet(kLat, kLon + EastDegrees(20, kLat), 53, roll, pitch, yaw)});
  EXPECT_TRUE(EigenNear(poses[1].topLeftCorner<3, 3>(), r0.transpose() * rz * ry * rx, 1e-14));
  EXPECT_TRUE(
      EigenNear(poses[1].topRightCorner<3, 1>(), r0.transpose() * Eigen::Vector3d(20, 0, 3), 1e-8));
  EXPECT_EQ(poses[1].row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

TEST(OxtsToPoses, ScaleComesFromTheFirstPacketOnly) {
  // The same 0.001 deg of longitude is s r pi / 180 * 0.001 with s = cos(first latitude),
  // also for a packet at another latitude.
  const std::vector<Pose> poses =
      OxtsToPoses({Packet(kLat, kLon, 0, 0, 0, 0), Packet(kLat, kLon + 0.001, 0, 0, 0, 0),
                   Packet(kLat + 1.0, kLon + 0.001, 0, 0, 0, 0)});
  const double east = std::cos(kLat * kDegToRad) * 0.001 * kPi * kEarthRadiusM / 180.0;
  EXPECT_NEAR(poses[1](0, 3), east, 1e-9);
  EXPECT_NEAR(poses[2](0, 3), east, 1e-9);
}

TEST(OxtsToPosesRealData, RealPacketGivesIdentity) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const OxtsPacket p = ReadOxtsPacket(Drive(data) + "/oxts/data/0000000000.txt");
  const std::vector<Pose> poses = OxtsToPoses({p, p});
  EXPECT_TRUE(EigenNear(poses[0], Pose::Identity(), 1e-14));
  EXPECT_TRUE(EigenNear(poses[1], Pose::Identity(), 1e-14));
}

// ---- Velodyne

TEST(ReadVelodyneScanRealData, ReadsObjectSampleAndRoundTrips) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/object_sample/000008.bin";
  const std::string bytes = testing::ReadAll(path);
  const std::vector<VelodynePoint> scan = ReadVelodyneScan(path);
  ASSERT_EQ(scan.size(), bytes.size() / 16);
  EXPECT_EQ(scan.size(), 17238u);
  size_t in_front = 0;
  for (const VelodynePoint& p : scan) {
    EXPECT_LT(std::abs(p.x), 120.f);
    EXPECT_LT(std::abs(p.y), 120.f);
    EXPECT_GT(p.z, -5.f);
    EXPECT_LT(p.z, 5.f);
    EXPECT_GE(p.reflectance, 0.f);
    EXPECT_LE(p.reflectance, 1.f);
    in_front += p.x >= 0 ? 1 : 0;
    const float range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    EXPECT_GT(range, 1.f);
  }
  EXPECT_EQ(in_front, scan.size());  // cropped to the camera's field of view
  EXPECT_EQ(FormatVelodyneScan(scan), bytes);
  TempDir dir;
  const std::string copy = dir.Write("0000000000.bin", FormatVelodyneScan(scan));
  const std::vector<VelodynePoint> back = ReadVelodyneScan(copy);
  ASSERT_EQ(back.size(), scan.size());
  EXPECT_EQ(std::memcmp(back.data(), scan.data(), scan.size() * sizeof(VelodynePoint)), 0);
}

TEST(ReadVelodyneScan, RoundTripsLittleEndianFloats) {
  const std::vector<VelodynePoint> points = {{1.5f, -2.25f, 0.125f, 0.5f}, {0, 0, 0, 0}};
  const std::string bytes = FormatVelodyneScan(points);
  ASSERT_EQ(bytes.size(), 32u);
  // 1.5f is 0x3FC00000, stored low byte first.
  EXPECT_EQ(bytes.substr(0, 4), std::string("\x00\x00\xC0\x3F", 4));
  TempDir dir;
  const std::vector<VelodynePoint> back = ReadVelodyneScan(dir.Write("a.bin", bytes));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].y, -2.25f);
  EXPECT_EQ(back[0].reflectance, 0.5f);
  EXPECT_TRUE(ReadVelodyneScan(dir.Write("empty.bin", "")).empty());
}

TEST(ReadVelodyneScan, RejectsTruncatedScan) {
  TempDir dir;
  const std::string bytes = FormatVelodyneScan({{1, 2, 3, 0.5f}, {4, 5, 6, 0.25f}});
  const std::string path = dir.Write("t.bin", bytes.substr(0, 30));
  ExpectInputError([&] { ReadVelodyneScan(path); }, path + ": ",
                   "truncated: 30 bytes is not a multiple of 16");
}

TEST(ReadVelodyneScan, RejectsNonFiniteValues) {
  TempDir dir;
  const std::string path = dir.Write(
      "n.bin",
      FormatVelodyneScan({{1, 2, 3, 0.5f}, {4, std::numeric_limits<float>::quiet_NaN(), 6, 0}}));
  ExpectInputError([&] { ReadVelodyneScan(path); }, path + ": ", "point 1 (byte offset 16)");
}

// ---- Splits

TEST(ReadSceneListRealData, ReadsTheEigenTestScenes) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/splits/test_scenes_eigen.txt";
  const std::vector<std::string> scenes = ReadSceneList(path);
  ASSERT_EQ(scenes.size(), 28u);
  EXPECT_EQ(scenes.front(), "2011_09_26_drive_0117");
  EXPECT_EQ(scenes.back(), "2011_09_26_drive_0093");
  std::string out;
  for (const std::string& scene : scenes) out += scene + "\n";
  EXPECT_EQ(out, testing::ReadAll(path));
}

TEST(ReadImageListRealData, ReadsAndFormatsTheEigenTestFiles) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/splits/test_files_eigen.txt";
  const std::vector<ImageRef> refs = ReadImageList(path);
  ASSERT_EQ(refs.size(), 697u);
  EXPECT_EQ(refs[0].date, "2011_09_26");
  EXPECT_EQ(refs[0].drive, "2011_09_26_drive_0002_sync");
  EXPECT_EQ(refs[0].camera, 2);
  EXPECT_EQ(refs[0].frame, 69);
  std::string out;
  for (const ImageRef& ref : refs) out += FormatImageRef(ref) + "\n";
  EXPECT_EQ(out, testing::ReadAll(path));
}

TEST(ReadFrameListRealData, ReadsAndFormatsTheStaticFrames) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/kitti/splits/static_frames.txt";
  const std::vector<FrameRef> refs = ReadFrameList(path);
  ASSERT_EQ(refs.size(), 8044u);
  EXPECT_EQ(refs[0].date, "2011_09_26");
  EXPECT_EQ(refs[0].drive, "2011_09_26_drive_0009_sync");
  EXPECT_EQ(refs[0].frame, 386);
  std::string out;
  for (const FrameRef& ref : refs) out += FormatFrameRef(ref) + "\n";
  EXPECT_EQ(out, testing::ReadAll(path));
}

TEST(ReadSplits, SkipBlankAndCommentLines) {
  TempDir dir;
  const std::string scenes = dir.Write("s.txt", "# test scenes\n2011_09_26_drive_0117\n\n");
  EXPECT_EQ(ReadSceneList(scenes), std::vector<std::string>{"2011_09_26_drive_0117"});
  const std::string frames =
      dir.Write("f.txt", "2011_10_03 2011_10_03_drive_0027_sync 0000004540\r\n");
  const std::vector<FrameRef> refs = ReadFrameList(frames);
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(refs[0].frame, 4540);
  EXPECT_EQ(FormatFrameRef(refs[0]), "2011_10_03 2011_10_03_drive_0027_sync 0000004540");
  ImageRef image;
  image.date = "2011_09_30";
  image.drive = "2011_09_30_drive_0016_sync";
  image.camera = 3;
  image.frame = 5;
  EXPECT_EQ(FormatImageRef(image),
            "2011_09_30/2011_09_30_drive_0016_sync/image_03/data/0000000005.png");
}

TEST(ReadSplits, RejectMalformedLinesNamingFileAndLine) {
  TempDir dir;
  const std::string scenes = dir.Write("s.txt", "2011_09_26_drive_0117\n2011_09_26_drive_17\n");
  ExpectInputError([&] { ReadSceneList(scenes); }, scenes + ":2: ",
                   "expected a drive name like 2011_09_26_drive_0117, found "
                   "\"2011_09_26_drive_17\"");
  for (const char* bad : {
           "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.jpg",
           "2011_09_26/2011_09_26_drive_0002_sync/image_04/data/0000000069.png",
           "2011_09_26/2011_09_28_drive_0002_sync/image_02/data/0000000069.png",
           "2011_09_26/2011_09_26_drive_0002_sync/image_02/0000000069.png",
           "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/00000x0069.png",
           "2011_09_26/2011_09_26_drive_0002_sync/image_02/data/.png",
           "2011_09_26//2011_09_26_drive_0002_sync/image_02/data/0000000069.png",
       }) {
    const std::string images = dir.Write(
        "i.txt",
        std::string("2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png\n") + bad +
            "\n");
    ExpectInputError([&] { ReadImageList(images); },
                     images + ":2: ", std::string("expected an image like 2011_09_26/"));
  }
  for (const char* bad :
       {"2011_09_26 2011_09_26_drive_0009_sync", "2011_09_26 2011_09_26_drive_0009_sync -1",
        "2011_09_26 2011_09_28_drive_0009_sync 0000000386",
        "2011_09_26 2011_09_26_drive_0009_sync 0000000386 x"}) {
    const std::string frames = dir.Write("f.txt", std::string(bad) + "\n");
    ExpectInputError([&] { ReadFrameList(frames); },
                     frames + ":1: ", "expected \"date drive frame\"");
  }
}

}  // namespace
}  // namespace idvo::ingest
