// The leakage guard: the real KITTI split files, small stores written here, prepare --splits.
#include "dataset/leakage.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "dataset/prepare.h"
#include "dataset/store.h"
#include "h5/h5.h"
#include "synth/synth.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::dataset {
namespace {

using testing::TempDir;

// The real split files, or a skip.
#define REQUIRE_SPLITS(splits)                                                  \
  IDVO_REQUIRE_SHARED_DATA(shared_dir_);                                        \
  const std::string splits = shared_dir_ + "/kitti/splits";                     \
  if (!fs::is_regular_file(splits + "/odometry_to_raw.txt") ||                  \
      !fs::is_regular_file(splits + "/test_scenes_eigen.txt")) {                \
    GTEST_SKIP() << splits << " lacks the split files: real-data test skipped"; \
  }

struct ShotSpec {
  std::string kind;  // "kitti_raw" | "kitti_odometry"
  std::string drive;
  int64_t first = 0, last = 0;
  int camera = 2;
};

// A store of tiny blank frames, one shot per spec (frame ids first..last).
std::string WriteStore(const TempDir& dir, const std::string& name,
                       const std::vector<ShotSpec>& shots) {
  const std::string path = dir.File(name);
  StoreWriter writer(path, 16, 16, 2, 1);
  const cv::Mat frame(16, 16, CV_8UC3, cv::Scalar(0, 0, 0));
  for (const ShotSpec& s : shots) {
    ShotMeta meta;
    meta.kind = s.kind;
    meta.drive = s.drive;
    meta.date = s.kind == "kitti_raw" ? s.drive.substr(0, 10) : "";
    meta.camera = s.camera;
    writer.BeginShot(meta);
    for (int64_t id = s.first; id <= s.last; ++id)
      writer.AddFrame(frame, 0.1 * static_cast<double>(id - s.first), id, 1.0, nullptr);
    EXPECT_TRUE(writer.EndShot());
  }
  writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  return path;
}

TEST(ReadOdometryToRaw, ReadsTheDevkitMapping) {
  REQUIRE_SPLITS(splits);
  const OdometryToRaw map = ReadOdometryToRaw(splits + "/odometry_to_raw.txt");
  EXPECT_EQ(map.path, splits + "/odometry_to_raw.txt");
  ASSERT_EQ(map.sequences.size(), 11u);
  EXPECT_EQ(map.sequences.begin()->first, "00");
  EXPECT_EQ(map.sequences.rbegin()->first, "10");
  const RawRange& seq08 = map.sequences.at("08");
  EXPECT_EQ(seq08.drive, "2011_09_30_drive_0028");
  EXPECT_EQ(seq08.first, 1100);
  EXPECT_EQ(seq08.last, 5170);
  EXPECT_EQ(map.sequences.at("09").drive, "2011_09_30_drive_0033");
}

TEST(ReadOdometryToRaw, NamesTheBrokenLine) {
  REQUIRE_SPLITS(splits);
  const TempDir dir;
  // The real file with its sixth line (after two comments: sequence 03) cut short.
  std::string content = ReadTextFile(splits + "/odometry_to_raw.txt");
  size_t at = 0;
  for (int line = 1; line < 6; ++line) at = content.find('\n', at) + 1;
  const size_t end = content.find('\n', at);
  ASSERT_EQ(content.substr(at, 3), "03 ") << "expected sequence 03 on line 6";
  content.replace(at, end - at, "03 2011_09_26_drive_0067 000000");
  const std::string path = dir.Write("odometry_to_raw.txt", content);
  testing::ExpectInputError([&] { ReadOdometryToRaw(path); },
                            path + ":6:", "found \"03 2011_09_26_drive_0067 000000\"");

  const std::string reversed = dir.Write("reversed.txt", "# c\n09 2011_09_30_drive_0033 20 10\n");
  testing::ExpectInputError([&] { ReadOdometryToRaw(reversed); },
                            reversed + ":2:", "first <= last");
  const std::string twice =
      dir.Write("twice.txt", "09 2011_09_30_drive_0033 0 10\n9 2011_09_30_drive_0033 0 10\n");
  testing::ExpectInputError([&] { ReadOdometryToRaw(twice); }, twice + ":2:", "09 again");
  const std::string empty = dir.Write("empty.txt", "# nothing\n\n");
  testing::ExpectInputError([&] { ReadOdometryToRaw(empty); }, empty + ":", "lists no sequence");
}

TEST(ReadDriveList, ReadsSceneNamesAndImagePathsAlike) {
  REQUIRE_SPLITS(splits);
  const std::set<std::string> scenes = ReadDriveList(splits + "/test_scenes_eigen.txt");
  EXPECT_EQ(scenes.size(), 28u);
  EXPECT_EQ(scenes.count("2011_09_26_drive_0002"), 1u);
  EXPECT_EQ(scenes.count("2011_09_30_drive_0016"), 1u);
  const std::string files = splits + "/test_files_eigen.txt";
  if (!fs::is_regular_file(files)) GTEST_SKIP() << files << " is absent";
  const std::string content = ReadTextFile(files);
  EXPECT_EQ(std::count(content.begin(), content.end(), '\n'), 697);
  // The 697 test images come from exactly the 28 test scenes.
  EXPECT_EQ(ReadDriveList(files), scenes);
}

TEST(ReadDriveList, AcceptsSuffixesAndMonodepthLinesAndNamesABadLine) {
  const TempDir dir;
  const std::string good = dir.Write("list.txt",
                                     "# mine\n"
                                     "2011_09_26_drive_0117_sync\n"
                                     "2011_09_28/2011_09_28_drive_0002_sync 69 l\n"
                                     "\n"
                                     "2011_09_26_drive_0117\n");
  EXPECT_EQ(ReadDriveList(good),
            (std::set<std::string>{"2011_09_26_drive_0117", "2011_09_28_drive_0002"}));
  const std::string bad = dir.Write("bad.txt", "2011_09_26_drive_0117\n2011_09_26_drive_17\n");
  testing::ExpectInputError([&] { ReadDriveList(bad); },
                            bad + ":2:", "found \"2011_09_26_drive_17\"");
}

TEST(ReadStoreFrames, MergesCamerasAndDropsTheSyncSuffix) {
  const TempDir dir;
  const std::string path = WriteStore(dir, "s.h5",
                                      {{"kitti_raw", "2011_09_30_drive_0033_sync", 5, 9, 2},
                                       {"kitti_raw", "2011_09_30_drive_0033_sync", 3, 7, 3},
                                       {"kitti_odometry", "09", 0, 4, 2}});
  const StoreFrames frames = ReadStoreFrames(path);
  EXPECT_EQ(frames.path, path);
  ASSERT_EQ(frames.raw.size(), 1u);
  EXPECT_EQ(frames.raw.at("2011_09_30_drive_0033"), (std::vector<int64_t>{3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(frames.odometry.at("09"), (std::vector<int64_t>{0, 1, 2, 3, 4}));
  EXPECT_THROW(ReadStoreFrames(dir.File("missing.h5")), InputError);

  const std::string odd = WriteStore(dir, "odd.h5", {{"tum", "fr1_desk", 0, 3, 2}});
  testing::ExpectInputError([&] { ReadStoreFrames(odd); }, odd + ":", "found \"tum\"");
}

TEST(OdometryOverlaps, FindsRawFramesOfTheSequenceDriveOnly) {
  REQUIRE_SPLITS(splits);
  const OdometryToRaw map = ReadOdometryToRaw(splits + "/odometry_to_raw.txt");
  const TempDir dir;
  const StoreFrames store =
      ReadStoreFrames(WriteStore(dir, "s.h5",
                                 {{"kitti_raw", "2011_09_30_drive_0033_sync", 100, 110},
                                  {"kitti_raw", "2011_09_26_drive_0001_sync", 0, 100}}));
  const std::vector<Overlap> found = OdometryOverlaps(store, map, {"09", "10"});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].evaluated, "odometry sequence 09");
  EXPECT_EQ(found[0].source, "raw drive 2011_09_30_drive_0033 frames 0-1590");
  EXPECT_EQ(found[0].frames, 11u);
  EXPECT_EQ(found[0].first, 100);
  EXPECT_EQ(found[0].last, 110);
  EXPECT_TRUE(OdometryOverlaps(store, map, {"10"}).empty());
  EXPECT_EQ(OdometryOverlaps(store, map, {"9"}).size(), 1u);  // "9" is sequence 09
}

TEST(OdometryOverlaps, CountsOnlyFramesInsideTheSequenceRange) {
  REQUIRE_SPLITS(splits);
  const OdometryToRaw map = ReadOdometryToRaw(splits + "/odometry_to_raw.txt");
  const TempDir dir;
  // Sequence 08 starts at raw frame 1100 of 2011_09_30_drive_0028.
  const StoreFrames before = ReadStoreFrames(
      WriteStore(dir, "a.h5", {{"kitti_raw", "2011_09_30_drive_0028_sync", 0, 50}}));
  EXPECT_TRUE(OdometryOverlaps(before, map, {"08"}).empty());
  const StoreFrames inside =
      ReadStoreFrames(WriteStore(dir, "b.h5",
                                 {{"kitti_raw", "2011_09_30_drive_0028_sync", 0, 50},
                                  {"kitti_raw", "2011_09_30_drive_0028_sync", 1100, 1105}}));
  const std::vector<Overlap> found = OdometryOverlaps(inside, map, {"08"});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].frames, 6u);
  EXPECT_EQ(found[0].first, 1100);
  EXPECT_EQ(found[0].last, 1105);
  // And the last frame of the range counts, the one after does not.
  const StoreFrames end = ReadStoreFrames(
      WriteStore(dir, "c.h5", {{"kitti_raw", "2011_09_30_drive_0028_sync", 5170, 5175}}));
  ASSERT_EQ(OdometryOverlaps(end, map, {"08"}).size(), 1u);
  EXPECT_EQ(OdometryOverlaps(end, map, {"08"})[0].frames, 1u);
}

TEST(OdometryOverlaps, FindsOdometryShotsOfTheSequenceWithOrWithoutAMap) {
  const TempDir dir;
  const StoreFrames store = ReadStoreFrames(
      WriteStore(dir, "s.h5", {{"kitti_odometry", "09", 10, 30}, {"kitti_odometry", "08", 0, 5}}));
  for (const OdometryToRaw& map :
       {OdometryToRaw(), OdometryToRaw{{{"09", {"2011_09_30_drive_0033", 0, 1590}}}, ""}}) {
    const std::vector<Overlap> found = OdometryOverlaps(store, map, {"09", "10"});
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].evaluated, "odometry sequence 09");
    EXPECT_EQ(found[0].source, "odometry sequence 09");
    EXPECT_EQ(found[0].frames, 21u);
    EXPECT_EQ(found[0].first, 10);
    EXPECT_EQ(found[0].last, 30);
  }
  // Sequences beyond the mapping (11-21 have no raw drive) still match odometry shots.
  EXPECT_TRUE(OdometryOverlaps(store, OdometryToRaw(), {"11"}).empty());
}

TEST(DepthOverlaps, FindsRawShotsOfATestDriveAndOdometryShotsCutFromOne) {
  REQUIRE_SPLITS(splits);
  const OdometryToRaw map = ReadOdometryToRaw(splits + "/odometry_to_raw.txt");
  const std::set<std::string> test = ReadDriveList(splits + "/test_scenes_eigen.txt");
  // Which sequences were cut from an Eigen test drive, as the files say.
  std::set<std::string> cut_from_test;
  for (const auto& [sequence, range] : map.sequences) {
    if (test.count(range.drive) > 0) cut_from_test.insert(sequence);
  }
  EXPECT_EQ(cut_from_test, (std::set<std::string>{"00", "04", "05", "07"}));
  ASSERT_EQ(map.sequences.at("04").drive, "2011_09_30_drive_0016");

  const std::string test_drive = *test.begin();
  const TempDir dir;
  const StoreFrames store = ReadStoreFrames(
      WriteStore(dir, "s.h5",
                 {{"kitti_raw", test_drive + "_sync", 3, 12},
                  {"kitti_raw", "2011_09_30_drive_0033_sync", 0, 40},  // not a test drive
                  {"kitti_odometry", "04", 20, 29},
                  {"kitti_odometry", "09", 0, 9}}));
  const std::vector<Overlap> found = DepthOverlaps(store, test, map);
  ASSERT_EQ(found.size(), 2u);
  // Drives in name order: test_drive (the first) before 2011_09_30_drive_0016.
  EXPECT_EQ(found[0].evaluated, "Eigen test drive " + test_drive);
  EXPECT_EQ(found[0].source, "raw drive " + test_drive);
  EXPECT_EQ(found[0].frames, 10u);
  EXPECT_EQ(found[0].first, 3);
  EXPECT_EQ(found[0].last, 12);
  EXPECT_EQ(found[1].evaluated, "Eigen test drive 2011_09_30_drive_0016");
  EXPECT_EQ(found[1].source, "odometry sequence 04 (raw drive 2011_09_30_drive_0016 frames 0-270)");
  EXPECT_EQ(found[1].frames, 10u);
  EXPECT_EQ(found[1].first, 20);  // raw = 0 + odometry frame id
  EXPECT_EQ(found[1].last, 29);
  // Without a mapping only the raw shot is found.
  EXPECT_EQ(DepthOverlaps(store, test, OdometryToRaw()).size(), 1u);
  EXPECT_TRUE(DepthOverlaps(store, {"2011_09_26_drive_0001_sync"}, map).empty());
}

TEST(DepthOverlaps, MapsOdometryFramesFromTheRangeStart) {
  const OdometryToRaw map{{{"08", {"2011_09_30_drive_0028", 1100, 5170}}}, ""};
  const TempDir dir;
  const StoreFrames store =
      ReadStoreFrames(WriteStore(dir, "s.h5", {{"kitti_odometry", "08", 0, 4}}));
  const std::vector<Overlap> found = DepthOverlaps(store, {"2011_09_30_drive_0028"}, map);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].frames, 5u);
  EXPECT_EQ(found[0].first, 1100);
  EXPECT_EQ(found[0].last, 1104);
  EXPECT_TRUE(DepthOverlaps(store, {"2011_09_30_drive_0033"}, map).empty());
}

TEST(DescribeOverlaps, WritesOneLineNamingEveryOverlap) {
  EXPECT_EQ(DescribeOverlaps("s.h5", {}), "");
  Overlap raw;
  raw.evaluated = "odometry sequence 09";
  raw.source = "raw drive 2011_09_30_drive_0033 frames 0-1590";
  raw.frames = 412;
  raw.first = 120;
  raw.last = 531;
  Overlap odometry;
  odometry.evaluated = "odometry sequence 10";
  odometry.source = "odometry sequence 10";
  odometry.frames = 1;
  odometry.first = odometry.last = 7;
  EXPECT_EQ(DescribeOverlaps("s.h5", {raw, odometry}),
            "training store s.h5 contains frames of what it is evaluated on: odometry sequence 09 "
            "(raw drive 2011_09_30_drive_0033 frames 0-1590: 412 frames, 120-531); odometry "
            "sequence 10 (odometry sequence 10: 1 frame, 7-7) (pass --allow-overlap to evaluate "
            "anyway, flagged)");
}

// prepare --splits on generated drives: one renamed to sequence 09's drive, one an Eigen test
// scene (kept with include_test_scenes), one harmless.
TEST(PrepareSplits, RecordsAndWarnsAboutWhatTheStoreHolds) {
  REQUIRE_SPLITS(splits);
  SetLogLevel(LogLevel::kQuiet);
  const TempDir dir;
  synth::SynthOptions o;
  o.output_dir = dir.File("raw");
  o.drives = 3;
  o.test_drives = 1;
  o.frames = 12;
  o.width = 208;
  o.height = 64;
  o.velodyne = false;
  o.depth = false;
  o.stop_interval_s = 0.0;
  o.camera_03 = false;
  synth::RunSynth(o);
  // The third drive becomes 2011_09_30_drive_0033 (sequence 09), calibration copied along.
  std::string moved;
  for (const auto& date : fs::directory_iterator(o.output_dir)) {
    if (!date.is_directory()) continue;
    for (const auto& drive : fs::directory_iterator(date.path())) {
      const std::string name = drive.path().filename().string();
      if (drive.is_directory() && name != "2011_09_26_drive_0002_sync" && moved.empty() &&
          name.find("_drive_") != std::string::npos && date.path().filename() != "2011_09_26")
        moved = drive.path().string();
    }
  }
  ASSERT_FALSE(moved.empty()) << "expected a generated drive outside 2011_09_26";
  const fs::path day = fs::path(o.output_dir) / "2011_09_30";
  if (!fs::is_directory(day)) {
    fs::create_directories(day);
    for (const auto& file : fs::directory_iterator(fs::path(moved).parent_path())) {
      if (file.is_regular_file()) fs::copy_file(file.path(), day / file.path().filename());
    }
  }
  fs::rename(moved, day / "2011_09_30_drive_0033_sync");

  PrepareOptions p;
  p.raw_root = o.output_dir;
  p.output = dir.File("store.h5");
  p.width = 64;
  p.height = 32;
  p.cameras = {2};
  p.include_test_scenes = true;
  p.remove_static = false;
  p.splits_dir = splits;
  ::testing::internal::CaptureStderr();
  const PrepareSummary summary = RunPrepare(p);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(summary.sources, 3u);
  EXPECT_NE(log.find("odometry sequence 09 (raw drive 2011_09_30_drive_0033 frames 0-1590: 12 "
                     "frames, 0-11)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("Eigen test drive 2011_09_26_drive_0002 (raw drive 2011_09_26_drive_0002: "
                     "12 frames, 0-11)"),
            std::string::npos)
      << log;

  const h5::Handle file = h5::OpenFile(p.output);
  const nlohmann::json leakage =
      nlohmann::json::parse(h5::ReadString(file.get(), "leakage", p.output));
  EXPECT_EQ(leakage["splits"], splits);
  EXPECT_EQ(leakage["odometry_sequences"], nlohmann::json::array({"09"}));
  EXPECT_EQ(leakage["eigen_test_drives"], nlohmann::json::array({"2011_09_26_drive_0002"}));
  EXPECT_TRUE(ValidateStore(p.output).empty());

  // Without --splits: no attribute, no warning.
  p.output = dir.File("plain.h5");
  p.splits_dir.clear();
  ::testing::internal::CaptureStderr();
  RunPrepare(p);
  EXPECT_EQ(::testing::internal::GetCapturedStderr().find("do not evaluate on"), std::string::npos);
  const h5::Handle plain = h5::OpenFile(p.output);
  EXPECT_FALSE(h5::HasAttribute(plain.get(), "leakage"));

  // A splits folder without the files fails before any work.
  p.output = dir.File("bad.h5");
  p.splits_dir = dir.File("nowhere");
  EXPECT_THROW(RunPrepare(p), InputError);
  EXPECT_FALSE(fs::exists(p.output));
}

}  // namespace
}  // namespace idvo::dataset
