#include "ingest/kitti_text.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace idvo::ingest {
namespace {

using testing::ExpectInputError;
using testing::TempDir;

TEST(ParseKeyValueFile, ReadsKeysValuesAndLineNumbers) {
  const KeyValueFile file = ParseKeyValueFile(
      "calib_time: 09-Jan-2012 13:57:47\n\nS_00: 1.392000e+03 5.120000e+02\r\nT:  1 2 3  \n",
      "calib.txt");
  ASSERT_EQ(file.entries.size(), 3u);
  EXPECT_EQ(file.path, "calib.txt");
  EXPECT_EQ(file.entries[0].key, "calib_time");
  EXPECT_EQ(file.entries[0].value, "09-Jan-2012 13:57:47");  // colons after the first kept
  EXPECT_EQ(file.entries[0].line, 1);
  EXPECT_EQ(file.entries[1].key, "S_00");
  EXPECT_EQ(file.entries[1].line, 3);
  EXPECT_EQ(file.entries[2].value, "1 2 3");
  EXPECT_EQ(file.entries[2].line, 4);
  EXPECT_EQ(file.Text("calib_time"), "09-Jan-2012 13:57:47");
  EXPECT_EQ(file.Numbers("S_00", 2), (std::vector<double>{1392.0, 512.0}));
  EXPECT_EQ(file.Numbers("T", 3), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(file.Find("missing"), nullptr);
  ASSERT_NE(file.Find("T"), nullptr);
  EXPECT_EQ(file.Find("T")->line, 4);
}

TEST(ParseKeyValueFile, AcceptsAnEmptyValueAndNoSpaceAfterTheColon) {
  const KeyValueFile file = ParseKeyValueFile("a:\nb:1.5\n", "f.txt");
  EXPECT_EQ(file.Text("a"), "");
  EXPECT_TRUE(file.Numbers("a", 0).empty());
  EXPECT_EQ(file.Numbers("b", 1), (std::vector<double>{1.5}));
}

TEST(ParseKeyValueFile, RejectsLineWithoutKey) {
  ExpectInputError([] { ParseKeyValueFile("P0: 1 2\n1 2 3\n", "calib.txt"); },
                   "calib.txt:2: ", "expected \"key: values\"");
  ExpectInputError([] { ParseKeyValueFile(": 1 2\n", "calib.txt"); },
                   "calib.txt:1: ", "expected \"key: values\"");
  ExpectInputError([] { ParseKeyValueFile("P 0: 1 2\n", "calib.txt"); },
                   "calib.txt:1: ", "found \"P 0: 1 2\"");
}

TEST(ParseKeyValueFile, RejectsDuplicateKey) {
  ExpectInputError([] { ParseKeyValueFile("R: 1\nT: 2\nR: 3\n", "velo.txt"); },
                   "velo.txt:3: ", "key \"R\" given twice (first on line 1)");
}

TEST(KeyValueFile, RejectsMissingKeyNamingFileAndKey) {
  const KeyValueFile file = ParseKeyValueFile("P_rect_00: 1\n", "/d/calib_cam_to_cam.txt");
  ExpectInputError([&] { file.Numbers("P_rect_02", 12); },
                   "/d/calib_cam_to_cam.txt: ", "missing key \"P_rect_02\" (expected 12 numbers)");
  ExpectInputError([&] { file.Text("calib_time"); },
                   "/d/calib_cam_to_cam.txt: ", "missing key \"calib_time\"");
}

TEST(KeyValueFile, RejectsWrongNumberCountNamingFileAndLine) {
  const KeyValueFile file =
      ParseKeyValueFile("calib_time: x\n\nP_rect_02: 1 2 3 4 5 6 7 8 9 10 11\n", "cam.txt");
  ExpectInputError([&] { file.Numbers("P_rect_02", 12); },
                   "cam.txt:3: ", "P_rect_02: expected 12 numbers, found 11");
  ExpectInputError([&] { file.Numbers("P_rect_02", 1); },
                   "cam.txt:3: ", "P_rect_02: expected 1 number, found 11");
}

TEST(KeyValueFile, RejectsBadNumber) {
  const KeyValueFile file = ParseKeyValueFile("K: 1 abc 3\nN: 1 nan\nI: inf\nE: 1e\n", "k.txt");
  ExpectInputError([&] { file.Numbers("K", 3); },
                   "k.txt:1: ", "K number 2: expected a finite number, found \"abc\"");
  ExpectInputError([&] { file.Numbers("N", 2); }, "k.txt:2: ", "found \"nan\"");
  ExpectInputError([&] { file.Numbers("I", 1); }, "k.txt:3: ", "found \"inf\"");
  ExpectInputError([&] { file.Numbers("E", 1); }, "k.txt:4: ", "found \"1e\"");
}

TEST(ReadKeyValueFile, RejectsMissingFile) {
  TempDir dir;
  ExpectInputError([&] { ReadKeyValueFile(dir.File("none.txt")); }, dir.File("none.txt") + ": ",
                   "cannot open");
}

TEST(FormatKeyValueLine, WritesKittiPercentEForm) {
  EXPECT_EQ(FormatKeyValueLine("R_rect_00", {0.9999239, -9.869795e-03, 0.0, 1392.0}),
            "R_rect_00: 9.999239e-01 -9.869795e-03 0.000000e+00 1.392000e+03\n");
  EXPECT_EQ(FormatKeyValueLine("T_00", {2.573699e-16, -0.0}), "T_00: 2.573699e-16 -0.000000e+00\n");
  EXPECT_EQ(FormatKeyValueLine("x", {}), "x:\n");
}

TEST(FormatKeyValueLine, RoundTripsThroughTheParser) {
  const std::vector<double> values = {7.215377e+02, -3.875744e+02, 2.745884e-03, 1e-300, 1e300};
  const KeyValueFile file = ParseKeyValueFile(FormatKeyValueLine("P", values), "p.txt");
  EXPECT_EQ(file.Numbers("P", values.size()), values);
}

// Every real KITTI "key: values" file, parsed and written again line by line, gives back the
// identical bytes (numeric lines through FormatKeyValueLine's %e for the raw files).
TEST(KeyValueFileRealData, RawCalibrationFilesRoundTripByteForByte) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const std::string day = data + "/kitti/raw_samples/2011_09_26/";
  for (const char* name :
       {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"}) {
    SCOPED_TRACE(name);
    const std::string path = day + name;
    const KeyValueFile file = ReadKeyValueFile(path);
    ASSERT_FALSE(file.entries.empty());
    EXPECT_EQ(file.entries.front().key, "calib_time");
    std::string out;
    for (const KeyValueEntry& entry : file.entries) {
      if (entry.key == "calib_time") {
        out += entry.key + ": " + entry.value + "\n";
        continue;
      }
      size_t count = 1;
      for (char c : entry.value) count += c == ' ' ? 1 : 0;
      out += FormatKeyValueLine(entry.key, file.Numbers(entry.key, count));
    }
    EXPECT_EQ(out, testing::ReadAll(path));
  }
}

TEST(KeyValueFileRealData, ReadsOdometryCalibKeys) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const KeyValueFile file = ReadKeyValueFile(data + "/kitti/odometry/sequences/00/calib.txt");
  ASSERT_EQ(file.entries.size(), 5u);
  const char* keys[] = {"P0", "P1", "P2", "P3", "Tr"};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(file.entries[i].key, keys[i]);
    EXPECT_EQ(file.entries[i].line, static_cast<int>(i + 1));
    EXPECT_EQ(file.Numbers(keys[i], 12).size(), 12u);
  }
  EXPECT_EQ(file.Numbers("P0", 12)[0], 718.856);
}

}  // namespace
}  // namespace idvo::ingest
