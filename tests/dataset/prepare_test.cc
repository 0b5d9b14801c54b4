// idvo synth -> idvo prepare -> the store, on generated drives with known stops.
#include "dataset/prepare.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "dataset/store.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_dataset.h"
#include "ingest/kitti_raw.h"
#include "synth/synth.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace idvo::dataset {
namespace {

using testing::TempDir;

// Two raw drives (the first an Eigen test scene) at a quarter of KITTI's size, with stops.
class Prepare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kQuiet);
    dir_ = new TempDir();
    synth::SynthOptions o;
    o.output_dir = dir_->File("raw");
    o.drives = 3;
    o.test_drives = 1;
    o.frames = 240;
    o.width = 414;
    o.height = 125;
    o.velodyne = false;
    o.depth = false;
    o.stop_interval_s = 5.0;
    synth::RunSynth(o);
    PrepareOptions p = Options("store.h5");
    summary_ = new PrepareSummary(RunPrepare(p));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete dir_;
  }
  static PrepareOptions Options(const std::string& out) {
    PrepareOptions p;
    p.raw_root = dir_->File("raw");
    p.output = dir_->File(out);
    p.width = 208;
    p.height = 64;
    p.static_truth = dir_->File("raw/static_frames.txt");
    return p;
  }
  static TempDir* dir_;
  static PrepareSummary* summary_;
};
TempDir* Prepare::dir_ = nullptr;
PrepareSummary* Prepare::summary_ = nullptr;

TEST_F(Prepare, LeavesOutTheEigenTestDriveAndKeepsBothCameras) {
  EXPECT_EQ(summary_->sources, 4u);  // two training drives x cameras 02 and 03
  const SnippetStore store(dir_->File("store.h5"));
  for (const ShotInfo& shot : store.shots()) {
    EXPECT_NE(shot.meta.drive, "2011_09_26_drive_0002_sync");
    EXPECT_TRUE(shot.meta.camera == 2 || shot.meta.camera == 3);
  }
  EXPECT_EQ(summary_->frames_in, 4u * 240u);
  EXPECT_EQ(summary_->frames_in,
            summary_->frames_kept + summary_->static_removed + summary_->short_shot_frames);
}

TEST_F(Prepare, RemovesTheStopsAndCutsShotsThere) {
  ASSERT_GT(summary_->static_removed, 20u) << "the generated drives should have stopped";
  EXPECT_TRUE(summary_->scored);
  EXPECT_GE(summary_->recall, 0.95);
  EXPECT_GE(summary_->precision, 0.9);
  std::printf("static frames: precision %.3f, recall %.3f (%zu removed)\n", summary_->precision,
              summary_->recall, summary_->static_removed);
  // Shots hold consecutive frames only: a removal always starts a new shot.
  const SnippetStore store(dir_->File("store.h5"));
  EXPECT_GT(store.shots().size(), 4u);
  for (const ShotInfo& shot : store.shots()) {
    for (size_t k = 1; k < shot.size(); ++k)
      EXPECT_EQ(shot.frame_ids[k], shot.frame_ids[k - 1] + 1) << shot.name;
    EXPECT_GE(shot.size(), 3u);
  }
}

TEST_F(Prepare, ScalesTheIntrinsicsAndKeepsTheTruePoses) {
  const SnippetStore store(dir_->File("store.h5"));
  const ShotInfo& shot = store.shots().front();
  const ingest::RawCalibration calib =
      ingest::ReadRawCalibration(dir_->File("raw/" + shot.meta.date));
  const Eigen::Matrix3d k = calib.Intrinsics(shot.meta.camera);
  EXPECT_NEAR(shot.meta.intrinsics(0, 0), k(0, 0) * 208.0 / 414.0, 1e-9);
  EXPECT_NEAR(shot.meta.intrinsics(0, 2), k(0, 2) * 208.0 / 414.0, 1e-9);
  EXPECT_NEAR(shot.meta.intrinsics(1, 1), k(1, 1) * 64.0 / 125.0, 1e-9);
  EXPECT_NEAR(shot.meta.intrinsics(1, 2), k(1, 2) * 64.0 / 125.0, 1e-9);
  // Poses from OXTS (devkit conversion) equal the generator's camera poses.
  const std::string poses_path =
      dir_->File("raw/" + shot.meta.date + "/" + shot.meta.drive + "/poses/image_0" +
                 std::to_string(shot.meta.camera) + ".txt");
  const std::vector<Pose> truth = ingest::ReadOdometryPoses(poses_path);
  ASSERT_EQ(shot.poses.size(), shot.size());
  for (size_t i = 0; i < shot.size(); ++i) {
    const Pose& expected = truth[static_cast<size_t>(shot.frame_ids[i])];
    EXPECT_LT((shot.poses[i] - expected).cwiseAbs().maxCoeff(), 1e-5) << i;
  }
  // The frames are the source images resized (INTER_AREA), in RGB order.
  char name[32];
  std::snprintf(name, sizeof(name), "%010lld.png", static_cast<long long>(shot.frame_ids[2]));
  const cv::Mat source = cv::imread(
      dir_->File("raw/" + shot.meta.date + "/" + shot.meta.drive + "/image_02/data/") + name);
  cv::Mat resized, rgb;
  cv::resize(source, resized, cv::Size(208, 64), 0, 0, cv::INTER_AREA);
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  if (shot.meta.camera == 2) {
    EXPECT_EQ(cv::norm(store.ReadFrame(0, 2), rgb, cv::NORM_INF), 0.0);
  }
}

TEST_F(Prepare, WritesAValidStoreAndAFrameReport) {
  const auto errors = ValidateStore(dir_->File("store.h5"));
  EXPECT_TRUE(errors.empty()) << errors.front();
  const std::string report = ReadTextFile(dir_->File("store.h5.frames.csv"));
  EXPECT_EQ(report.substr(0, report.find('\n')),
            "kind,date,drive,camera,frame,timestamp_s,flow_px,decision,shot");
  EXPECT_EQ(static_cast<size_t>(std::count(report.begin(), report.end(), '\n')), 1 + 4u * 240u);
  const PrepareSummary scored =
      ScoreStaticDecisions(dir_->File("store.h5.frames.csv"), dir_->File("raw/static_frames.txt"));
  EXPECT_EQ(scored.true_positives, summary_->true_positives);
  // Nothing but the store, its report and the sources: no temporary file left.
  for (const auto& entry : fs::directory_iterator(dir_->path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "raw" || name.rfind("store", 0) == 0 || name.rfind("out", 0) == 0) << name;
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
  }
}

TEST_F(Prepare, NeverOverwritesWithoutForce) {
  const std::string before = testing::ReadAll(dir_->File("store.h5.frames.csv"));
  PrepareOptions p = Options("store.h5");
  EXPECT_THROW(RunPrepare(p), InputError);
  EXPECT_EQ(testing::ReadAll(dir_->File("store.h5.frames.csv")), before);
}

TEST_F(Prepare, ABadFrameStopsTheRunOrIsDroppedAndCounted) {
  // A copy of the sources with one truncated PNG in the middle of a drive.
  const std::string raw2 = dir_->File("raw_bad");
  fs::copy(dir_->File("raw"), raw2, fs::copy_options::recursive);
  const std::string drive =
      raw2 + "/2011_09_26/2011_09_26_drive_0901_sync/image_02/data/0000000040.png";
  ASSERT_TRUE(fs::exists(drive)) << drive;
  fs::resize_file(drive, 100);
  PrepareOptions p = Options("out_bad.h5");
  p.raw_root = raw2;
  p.static_truth.clear();
  testing::ExpectInputError([&] { RunPrepare(p); }, drive + ":", "cannot read the image");
  EXPECT_FALSE(fs::exists(p.output));
  EXPECT_FALSE(fs::exists(p.output + ".frames.csv"));
  p.skip_bad_frames = true;
  const PrepareSummary s = RunPrepare(p);
  EXPECT_EQ(s.bad_frames, 1u);
  const SnippetStore store(p.output);
  for (const ShotInfo& shot : store.shots()) {
    for (size_t k = 1; k < shot.size(); ++k)
      EXPECT_EQ(shot.frame_ids[k], shot.frame_ids[k - 1] + 1);  // the gap cut it
    if (shot.meta.drive == "2011_09_26_drive_0901_sync" && shot.meta.camera == 2) {
      for (int64_t id : shot.frame_ids) EXPECT_NE(id, 40);
    }
  }
  fs::remove_all(raw2);
}

TEST_F(Prepare, ATruncatedOxtsPacketIsNamedOrItsFrameDropped) {
  const std::string raw2 = dir_->File("raw_oxts");
  fs::copy(dir_->File("raw"), raw2, fs::copy_options::recursive);
  const std::string oxts = raw2 + "/2011_09_28/2011_09_28_drive_0905_sync/oxts/data/0000000100.txt";
  ASSERT_TRUE(fs::exists(oxts)) << oxts;
  fs::resize_file(oxts, 40);
  PrepareOptions p = Options("out_oxts.h5");
  p.raw_root = raw2;
  p.static_truth.clear();
  testing::ExpectInputError([&] { RunPrepare(p); }, oxts + ":", "");
  EXPECT_FALSE(fs::exists(p.output));
  p.skip_bad_frames = true;
  const PrepareSummary s = RunPrepare(p);
  EXPECT_EQ(s.bad_frames, 2u);  // frame 100 of both cameras
  const SnippetStore store(p.output);
  for (const ShotInfo& shot : store.shots()) {
    if (shot.meta.drive != "2011_09_28_drive_0905_sync") continue;
    for (int64_t id : shot.frame_ids) EXPECT_NE(id, 100);
  }
  fs::remove_all(raw2);
}

TEST_F(Prepare, MismatchedTimestampsOrAMissingCalibrationKeyAreNamed) {
  const std::string raw2 = dir_->File("raw_broken");
  fs::copy(dir_->File("raw"), raw2, fs::copy_options::recursive);
  const std::string stamps =
      raw2 + "/2011_09_26/2011_09_26_drive_0901_sync/image_03/timestamps.txt";
  std::string content = ReadTextFile(stamps);
  content.erase(content.rfind('\n', content.size() - 2) + 1);  // one timestamp short
  std::ofstream(stamps, std::ios::binary) << content;
  PrepareOptions p = Options("out_broken.h5");
  p.raw_root = raw2;
  testing::ExpectInputError([&] { RunPrepare(p); }, stamps + ":", "has 239 timestamps but");
  const std::string calib = raw2 + "/2011_09_26/calib_cam_to_cam.txt";
  std::string text = ReadTextFile(calib);
  const size_t at = text.find("P_rect_03:");
  text.erase(at, text.find('\n', at) - at + 1);
  std::ofstream(calib, std::ios::binary) << text;
  testing::ExpectInputError([&] { RunPrepare(p); }, calib + ":", "P_rect_03");
  EXPECT_FALSE(fs::exists(p.output));
  fs::remove_all(raw2);
}

TEST_F(Prepare, KeepStaticAndOdometryLayout) {
  // The odometry layout of the same generator, sequences 00 and 01, static frames kept.
  synth::SynthOptions o;
  o.output_dir = dir_->File("odo");
  o.layout = synth::Layout::kOdometry;
  o.drives = 2;
  o.test_drives = 0;
  o.frames = 40;
  o.width = 414;
  o.height = 125;
  o.velodyne = false;
  o.depth = true;  // the odometry layout's proj_depth/groundtruth/image_2
  synth::RunSynth(o);
  PrepareOptions p = Options("out_odo.h5");
  p.raw_root.clear();
  p.odometry_root = dir_->File("odo");
  p.sequences = {"00", "01"};
  p.static_truth.clear();
  p.remove_static = false;
  p.window = 5;
  const PrepareSummary s = RunPrepare(p);
  EXPECT_EQ(s.frames_kept, 4u * 40u);
  EXPECT_EQ(s.shots, 4u);
  EXPECT_EQ(s.snippets, 4u * 36u);
  const SnippetStore store(p.output);
  EXPECT_EQ(store.shots()[0].meta.kind, "kitti_odometry");
  EXPECT_EQ(store.shots()[0].meta.drive, "00");
  EXPECT_EQ(store.shots()[0].poses.size(), 40u);
  EXPECT_EQ(store.shots()[0].meta.depth_source, kDepthSynthDense);
  EXPECT_GT(cv::countNonZero(store.ReadDepth(0, 10)), 0);
  EXPECT_TRUE(ValidateStore(p.output).empty());
}

TEST_F(Prepare, ADriveWithoutDepthGivesAStoreWithout) {
  const SnippetStore store(dir_->File("store.h5"));
  const nlohmann::json d = DescribeHdf5(dir_->File("store.h5"));
  for (size_t i = 0; i < store.shots().size(); ++i) {
    EXPECT_FALSE(store.has_depth(i));
    EXPECT_FALSE(
        d["groups"]["shots"]["groups"][store.shots()[i].name]["datasets"].contains("depth"));
  }
}

// A short generated drive with dense depth PNGs and Velodyne scans.
class PrepareDepth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kQuiet);
    dir_ = new TempDir();
    synth::SynthOptions o;
    o.output_dir = dir_->File("raw");
    o.drives = 1;
    o.test_drives = 0;
    o.frames = 8;
    o.width = 414;
    o.height = 125;
    o.stop_interval_s = 0.0;
    synth::RunSynth(o);
    // The same drive with the Velodyne scans only.
    fs::copy(dir_->File("raw"), dir_->File("velo"), fs::copy_options::recursive);
    for (const auto& date : fs::directory_iterator(dir_->File("velo"))) {
      if (!date.is_directory()) continue;
      for (const auto& drive : fs::directory_iterator(date.path())) {
        if (drive.is_directory()) fs::remove_all(drive.path() / "proj_depth");
      }
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static PrepareOptions Options(const std::string& root, const std::string& out) {
    PrepareOptions p;
    p.raw_root = dir_->File(root);
    p.output = dir_->File(out);
    p.width = 208;
    p.height = 64;
    p.crop_top = 9;  // as for the images: crop rows, then resize
    p.crop_bottom = 4;
    p.remove_static = false;
    return p;
  }
  static std::string DrivePath(const ShotInfo& shot) {
    return dir_->File("raw/" + shot.meta.date + "/" + shot.meta.drive + "/");
  }
  static std::string FrameName(const ShotInfo& shot, size_t index) {
    char name[32];
    std::snprintf(name, sizeof(name), "%010lld.png", static_cast<long long>(shot.frame_ids[index]));
    return name;
  }
  static TempDir* dir_;
};
TempDir* PrepareDepth::dir_ = nullptr;

TEST_F(PrepareDepth, StoresTheDensePngsCroppedAndResized) {
  const PrepareOptions p = Options("raw", "dense.h5");
  RunPrepare(p);
  const auto errors = ValidateStore(p.output);
  EXPECT_TRUE(errors.empty()) << errors.front();
  const SnippetStore store(p.output);
  ASSERT_EQ(store.shots().size(), 2u);  // cameras 02 and 03
  for (size_t s = 0; s < store.shots().size(); ++s) {
    const ShotInfo& shot = store.shots()[s];
    ASSERT_TRUE(store.has_depth(s));
    EXPECT_EQ(shot.meta.depth_source, kDepthSynthDense);
    for (size_t k : {size_t{0}, size_t{5}}) {
      const cv::Mat png =
          cv::imread(DrivePath(shot) + "proj_depth/groundtruth/image_0" +
                         std::to_string(shot.meta.camera) + "/" + FrameName(shot, k),
                     cv::IMREAD_UNCHANGED);
      ASSERT_EQ(png.type(), CV_16U);
      cv::Mat metres;
      png.convertTo(metres, CV_32F, 1.0 / 256.0);
      const cv::Mat cropped = metres.rowRange(9, metres.rows - 4);
      const cv::Mat stored = store.ReadDepth(s, k);
      EXPECT_EQ(cv::norm(stored, ResizeDepth(cropped, cv::Size(208, 64)), cv::NORM_INF), 0.0);
      // At sample pixels: the nearest depth of the PNG pixels the stored pixel covers (the
      // scale is 414 / 208 across and 112 / 64 down).
      for (const cv::Point at : {cv::Point(0, 0), cv::Point(104, 32), cv::Point(207, 63),
                                 cv::Point(50, 40), cv::Point(170, 12)}) {
        const int u0 = static_cast<int>(std::ceil(at.x * 414.0 / 208 - 0.5)),
                  u1 = static_cast<int>(std::ceil((at.x + 1) * 414.0 / 208 - 0.5));
        const int v0 = static_cast<int>(std::ceil(at.y * 112.0 / 64 - 0.5)),
                  v1 = static_cast<int>(std::ceil((at.y + 1) * 112.0 / 64 - 0.5));
        float nearest = 0.0f;
        for (int v = v0; v < std::min(v1, 112); ++v) {
          for (int u = u0; u < std::min(u1, 414); ++u) {
            const float d = cropped.at<float>(v, u);
            if (d > 0 && (nearest == 0 || d < nearest)) nearest = d;
          }
        }
        EXPECT_EQ(stored.at<float>(at), nearest) << at;
      }
      EXPECT_GT(cv::countNonZero(stored), 208 * 64 / 3);  // dense: below the horizon at least
    }
  }
  // --depth none leaves it out.
  PrepareOptions none = Options("raw", "none.h5");
  none.depth = DepthMaps::kNone;
  RunPrepare(none);
  const SnippetStore without(none.output);
  EXPECT_FALSE(without.has_depth(0));
  EXPECT_EQ(without.options()["depth"], "none");
}

TEST_F(PrepareDepth, ProjectsTheVelodyneScanWithoutPngs) {
  RunPrepare(Options("raw", "dense_for_velo.h5"));
  const PrepareOptions p = Options("velo", "velo.h5");
  RunPrepare(p);
  EXPECT_TRUE(ValidateStore(p.output).empty());
  const SnippetStore velo(p.output), dense(dir_->File("dense_for_velo.h5"));
  ASSERT_EQ(velo.shots().size(), dense.shots().size());
  for (size_t s = 0; s < velo.shots().size(); ++s) {
    ASSERT_TRUE(velo.has_depth(s));
    EXPECT_EQ(velo.shots()[s].meta.depth_source, kDepthVelodyne);
    // The scan's points, projected (camera z, 0-based pixels), agree with the dense truth.
    const cv::Mat sparse = velo.ReadDepth(s, 3), full = dense.ReadDepth(s, 3);
    std::vector<double> errors;
    for (int v = 0; v < sparse.rows; ++v) {
      for (int u = 0; u < sparse.cols; ++u) {
        const float a = sparse.at<float>(v, u), b = full.at<float>(v, u);
        if (a > 0 && b > 0) errors.push_back(std::abs(a - b) / b);
      }
    }
    ASSERT_GT(errors.size(), 200u) << "the scan should cover part of the image";
    EXPECT_LT(errors.size(), static_cast<size_t>(cv::countNonZero(full)));  // sparse
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    EXPECT_LT(errors[errors.size() / 2], 0.02);
    std::printf("camera %d: Velodyne depth on %.0f%% of the pixels, median relative error %.4f\n",
                velo.shots()[s].meta.camera, 100.0 * cv::countNonZero(sparse) / sparse.total(),
                errors[errors.size() / 2]);
  }
}

TEST(PrepareOptions, CheckRejectsBadCombinations) {
  PrepareOptions o;
  o.output = "x.h5";
  EXPECT_THROW(o.Check(), InputError);  // no source
  o.raw_root = "a";
  o.odometry_root = "b";
  EXPECT_THROW(o.Check(), InputError);  // two sources
  o.odometry_root.clear();
  EXPECT_NO_THROW(o.Check());
  o.cameras = {1};
  EXPECT_THROW(o.Check(), InputError);
  o.cameras = {2};
  o.window = 1;
  EXPECT_THROW(o.Check(), InputError);
  o.window = 3;
  o.deflate_level = 10;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace idvo::dataset
