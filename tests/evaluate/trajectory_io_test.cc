#include "evaluate/trajectory_io.h"

#include "common/error.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

namespace idvo::evaluate {
namespace {

using testing::ExpectInputError;
using testing::TempDir;

const char* kIdentity12 = "1 0 0 0 0 1 0 0 0 0 1 0\n";
const char* kStep12 = "1 0 0 1.5 0 1 0 -2 0 0 1 3\n";

TEST(ReadTrajectory, ReadsKitti12) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", std::string(kIdentity12) + kStep12);
  const Trajectory t = ReadTrajectory(path);
  EXPECT_EQ(t.format, TrajectoryFormat::kKitti);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.frame_ids, (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(t.world_from_cam[1](0, 3), 1.5);
  EXPECT_EQ(t.world_from_cam[1](1, 3), -2.0);
  EXPECT_EQ(t.world_from_cam[1](2, 3), 3.0);
  EXPECT_EQ(t.world_from_cam[1](3, 3), 1.0);
  EXPECT_TRUE(t.timestamps_s.empty());
}

TEST(ReadTrajectory, ReadsKitti13WithGaps) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", std::string("2 ") + kIdentity12 + "5 " + kStep12);
  const Trajectory t = ReadTrajectory(path);
  EXPECT_EQ(t.format, TrajectoryFormat::kKittiIndexed);
  EXPECT_EQ(t.frame_ids, (std::vector<int64_t>{2, 5}));
  EXPECT_EQ(t.world_from_cam[1](0, 3), 1.5);
}

TEST(ReadTrajectory, ReadsTumWithCommentsTabsAndCommas) {
  TempDir dir;
  const std::string path = dir.Write("a.txt",
                                     "# timestamp tx ty tz qx qy qz qw\n"
                                     "10.0\t1 2 3 0 0 0 1\n"
                                     "\n"
                                     "10.1,1,2,4,0,0,0.7071067811865476,0.7071067811865476\n");
  const Trajectory t = ReadTrajectory(path);
  EXPECT_EQ(t.format, TrajectoryFormat::kTum);
  EXPECT_EQ(t.timestamps_s, (std::vector<double>{10.0, 10.1}));
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(testing::EigenNear(t.world_from_cam[1].topLeftCorner<3, 3>(), expected, 1e-15));
  EXPECT_EQ(t.world_from_cam[1](2, 3), 4.0);
}

TEST(ReadTrajectory, FormatCanBeForced) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", kIdentity12);
  ExpectInputError([&] { ReadTrajectory(path, TrajectoryFormat::kTum); },
                   path + ":1:", "expected 8 numbers (TUM");
}

TEST(ReadTrajectory, MissingFile) {
  TempDir dir;
  ExpectInputError([&] { ReadTrajectory(dir.File("nope.txt")); }, dir.File("nope.txt") + ":",
                   "cannot open");
}

TEST(ReadTrajectory, EmptyFile) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", "# only a comment\n\n");
  ExpectInputError([&] { ReadTrajectory(path); }, path + ":", "contains no poses");
}

TEST(ReadTrajectory, UnknownColumnCount) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", "1 2 3 4 5\n");
  ExpectInputError([&] { ReadTrajectory(path); }, path + ":1:", "found 5");
}

TEST(ReadTrajectory, ColumnCountChangesMidFile) {
  TempDir dir;
  const std::string path =
      dir.Write("a.txt", std::string(kIdentity12) + kIdentity12 + "1 0 0 0 0 1 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTrajectory(path); },
                   path + ":3:", "expected 12 numbers (KITTI) as on line 1, found 11");
}

TEST(ReadTrajectory, NonNumericValue) {
  TempDir dir;
  const std::string path =
      dir.Write("a.txt", std::string(kIdentity12) + "1 0 0 x 0 1 0 0 0 0 1 0\n");
  ExpectInputError([&] { ReadTrajectory(path); },
                   path + ":2:", "column 4: expected a finite number, found \"x\"");
}

TEST(ReadTrajectory, NanAndInfAreRejected) {
  TempDir dir;
  const std::string nan_path = dir.Write("nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  ExpectInputError([&] { ReadTrajectory(nan_path); }, nan_path + ":1:", "found \"nan\"");
  const std::string inf_path = dir.Write("inf.txt", "0.1 inf 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTrajectory(inf_path); },
                   inf_path + ":1:", "tx: expected a finite number");
}

TEST(ReadTrajectory, RotationFarFromOrthonormal) {
  TempDir dir;
  const std::string path =
      dir.Write("a.txt", std::string(kIdentity12) + "1 0.2 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError([&] { ReadTrajectory(path); },
                   path + ":2:", "is not a rotation: not orthonormal");
}

TEST(ReadTrajectory, ReflectionIsRejected) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", "-1 0 0 0 0 1 0 0 0 0 1 0\n");
  ExpectInputError([&] { ReadTrajectory(path); }, path + ":1:", "determinant");
}

TEST(ReadTrajectory, SevenDigitRotationsAreAccepted) {
  TempDir dir;
  // Line 2 of the real KITTI 00 ground truth: orthonormal only to ~1e-7.
  const std::string path = dir.Write(
      "a.txt",
      "9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 -5.296506e-04 9.999992e-01 "
      "-1.154865e-03 -2.839928e-02 2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n");
  EXPECT_EQ(ReadTrajectory(path).size(), 1u);
}

TEST(ReadTrajectory, QuaternionMustBeUnit) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", "0.0 0 0 0 0 0 0 0.5\n");
  ExpectInputError([&] { ReadTrajectory(path); },
                   path + ":1:", "quaternion (qx qy qz qw) has norm 0.5");
}

TEST(ReadTrajectory, TimestampsMustIncrease) {
  TempDir dir;
  const std::string path = dir.Write("a.txt", "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadTrajectory(path); }, path + ":2:", "does not increase");
}

TEST(ReadTrajectory, FrameIndicesMustIncreaseAndBeIntegers) {
  TempDir dir;
  const std::string a = dir.Write("a.txt", std::string("3 ") + kIdentity12 + "3 " + kIdentity12);
  ExpectInputError([&] { ReadTrajectory(a); }, a + ":2:", "frame index 3 does not increase");
  const std::string b = dir.Write("b.txt", std::string("1.5 ") + kIdentity12);
  ExpectInputError([&] { ReadTrajectory(b); }, b + ":1:", "expected a frame index");
  const std::string c = dir.Write("c.txt", std::string("-1 ") + kIdentity12);
  ExpectInputError([&] { ReadTrajectory(c); }, c + ":1:", "negative");
}

TEST(ReadTrajectory, FolderIsNotATrajectory) {
  TempDir dir;
  ExpectInputError([&] { ReadTrajectory(dir.path()); }, dir.path() + ":", "is a folder");
}

TEST(DetectFormat, ClassifiesByColumnsAndFolders) {
  TempDir dir;
  EXPECT_EQ(DetectFormat(dir.Write("k.txt", kIdentity12)), TrajectoryFormat::kKitti);
  EXPECT_EQ(DetectFormat(dir.Write("k13.txt", std::string("0 ") + kIdentity12)),
            TrajectoryFormat::kKittiIndexed);
  EXPECT_EQ(DetectFormat(dir.Write("t.txt", "# c\n1 0 0 0 0 0 0 1\n")), TrajectoryFormat::kTum);
  EXPECT_EQ(DetectFormat(dir.path()), TrajectoryFormat::kSnippets);
}

TEST(ReadTimes, ReadsAndValidates) {
  TempDir dir;
  EXPECT_EQ(ReadTimes(dir.Write("t.txt", "0.000000e+00\n1.037359e-01\n")),
            (std::vector<double>{0.0, 0.1037359}));
  const std::string bad = dir.Write("b.txt", "0.0\n0.2 3\n");
  ExpectInputError([&] { ReadTimes(bad); }, bad + ":2:", "expected one time");
  const std::string back = dir.Write("c.txt", "0.2\n0.1\n");
  ExpectInputError([&] { ReadTimes(back); }, back + ":2:", "does not increase");
}

TEST(ReadSnippetFolder, ReadsDigitFilesInOrder) {
  TempDir dir;
  dir.Write("snips/000010.txt", "1.0 0 0 0 0 0 0 1\n1.1 0 0 1 0 0 0 1\n");
  dir.Write("snips/000002.txt", "0.2 0 0 0 0 0 0 1\n0.3 0 0 2 0 0 0 1\n");
  dir.Write("snips/readme.txt", "not a snippet");
  const SnippetSet set = ReadSnippetFolder(dir.File("snips"));
  ASSERT_EQ(set.snippets.size(), 2u);
  EXPECT_EQ(set.snippets[0].first_frame, 2);
  EXPECT_EQ(set.snippets[1].first_frame, 10);
  EXPECT_EQ(set.snippets[0].first_from_cam[1](2, 3), 2.0);
  EXPECT_EQ(set.snippets[1].timestamps_s, (std::vector<double>{1.0, 1.1}));
}

// A file named after a frame number too large for 64 bits used to end in an internal error
// (std::stoll's out_of_range).
TEST(ReadSnippetFolder, AFrameNumberBeyond64BitsIsAnInputError) {
  TempDir dir;
  const std::string huge = dir.Write("snips/12345678901234567890123.txt", "1.0 0 0 0 0 0 0 1\n");
  ExpectInputError([&] { ReadSnippetFolder(dir.File("snips")); }, huge + ":",
                   "is not named after a frame number");
}

TEST(ReadSnippetFolder, EmptyFolderIsAnError) {
  TempDir dir;
  dir.Write("snips/readme.md", "x");
  ExpectInputError([&] { ReadSnippetFolder(dir.File("snips")); }, dir.File("snips") + ":",
                   "no snippet files");
}

TEST(FormatKitti, RoundTripsExactly) {
  TempDir dir;
  Trajectory t;
  t.world_from_cam = testing::CarTrajectory(20, 1);
  for (int i = 0; i < 20; ++i) t.frame_ids.push_back(3 * i);
  const Trajectory k12 = ReadTrajectory(dir.Write("a.txt", FormatKitti(t)));
  const Trajectory k13 = ReadTrajectory(dir.Write("b.txt", FormatKitti(t, true)));
  EXPECT_EQ(k13.frame_ids, t.frame_ids);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(k12.world_from_cam[i], t.world_from_cam[i]);
    EXPECT_EQ(k13.world_from_cam[i], t.world_from_cam[i]);
  }
}

TEST(FormatTum, RoundTripsToMachinePrecision) {
  TempDir dir;
  Trajectory t;
  t.world_from_cam = testing::CarTrajectory(20, 2);
  for (int i = 0; i < 20; ++i) t.timestamps_s.push_back(100.0 + 0.1 * i);
  const Trajectory back = ReadTrajectory(dir.Write("a.txt", FormatTum(t)));
  EXPECT_EQ(back.timestamps_s, t.timestamps_s);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_TRUE(testing::EigenNear(back.world_from_cam[i], t.world_from_cam[i], 1e-14));
  }
}

TEST(ParseFormatName, RejectsUnknownNames) {
  EXPECT_EQ(ParseFormatName("kitti13"), TrajectoryFormat::kKittiIndexed);
  EXPECT_THROW(ParseFormatName("euroc"), InputError);
}

}  // namespace
}  // namespace idvo::evaluate
