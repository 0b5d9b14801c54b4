// End to end: `RunSynth` writes KITTI layouts that the project's own readers (ingest/,
// evaluate/) read back, with geometry that checks out against the written calibration.
#include "synth/synth.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/trajectory_io.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"
#include "ingest/kitti_text.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/global_control.h>

#include <filesystem>
#include <map>
#include <regex>

namespace fs = std::filesystem;

namespace idvo::synth {
namespace {

using testing::TempDir;

SynthOptions SmallRaw(const std::string& out) {
  SynthOptions o;
  o.output_dir = out;
  o.drives = 2;
  o.test_drives = 1;
  o.frames = 100;
  o.width = 310;
  o.height = 94;
  o.velodyne_model.azimuth_step_deg = 0.5;
  o.stop_interval_s = 1.0;  // stops within a short drive
  o.test_frames_per_drive = 5;
  return o;
}

// The shared generated tree (one generation for the whole suite: it takes a few seconds).
class SynthRaw : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kQuiet);
    dir_ = new TempDir();
    summary_ = new SynthSummary(RunSynth(SmallRaw(dir_->File("raw"))));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete dir_;
  }
  static std::string Root() { return dir_->File("raw"); }
  static std::string Drive(size_t i) {
    return Root() + "/" + summary_->drives[i].date + "/" + summary_->drives[i].name;
  }
  static TempDir* dir_;
  static SynthSummary* summary_;
};
TempDir* SynthRaw::dir_ = nullptr;
SynthSummary* SynthRaw::summary_ = nullptr;

TEST_F(SynthRaw, WritesTheKittiRawLayout) {
  ASSERT_EQ(summary_->drives.size(), 2u);
  EXPECT_EQ(summary_->drives[0].name, "2011_09_26_drive_0002_sync");  // an Eigen test scene
  EXPECT_TRUE(summary_->drives[0].test_drive);
  EXPECT_FALSE(summary_->drives[1].test_drive);
  for (size_t d = 0; d < 2; ++d) {
    const std::string date_dir = Root() + "/" + summary_->drives[d].date;
    for (const char* f :
         {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"}) {
      EXPECT_TRUE(fs::is_regular_file(date_dir + "/" + f)) << f;
    }
    const std::string drive = Drive(d);
    for (const char* f :
         {"image_02/timestamps.txt", "image_03/timestamps.txt", "oxts/timestamps.txt",
          "oxts/dataformat.txt", "velodyne_points/timestamps.txt",
          "velodyne_points/timestamps_start.txt", "velodyne_points/timestamps_end.txt",
          "image_02/data/0000000000.png", "image_03/data/0000000099.png",
          "oxts/data/0000000099.txt", "velodyne_points/data/0000000099.bin",
          "proj_depth/groundtruth/image_02/0000000099.png", "poses/image_02.txt",
          "poses/image_03.txt"}) {
      EXPECT_TRUE(fs::is_regular_file(drive + "/" + f)) << drive << "/" << f;
    }
    EXPECT_FALSE(fs::exists(drive + "/image_02/data/0000000100.png"));
  }
  for (const char* f :
       {"static_frames.txt", "test_files_eigen.txt", "test_scenes_eigen.txt", "synth.json"}) {
    EXPECT_TRUE(fs::is_regular_file(Root() + "/" + f)) << f;
  }
  // Nothing else left behind (no temporary folders next to the output).
  for (const auto& entry : fs::directory_iterator(dir_->path())) {
    EXPECT_EQ(entry.path().filename(), "raw");
  }
}

TEST_F(SynthRaw, TimestampsAndImagesAreKittiLike) {
  const std::string drive = Drive(1);
  const std::regex stamp(R"(^\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2}\.\d{9}$)");
  std::string content = ReadTextFile(drive + "/image_02/timestamps.txt");
  EXPECT_EQ(std::count(content.begin(), content.end(), '\n'), 100);
  EXPECT_TRUE(std::regex_match(content.substr(0, content.find('\n')), stamp))
      << content.substr(0, 40);
  EXPECT_EQ(content.substr(0, 10), summary_->drives[1].date.substr(0, 4) + "-" +
                                       summary_->drives[1].date.substr(5, 2) + "-" +
                                       summary_->drives[1].date.substr(8, 2));
  const auto stamps = ingest::ReadKittiTimestamps(drive + "/image_02/timestamps.txt");
  const auto seconds = ingest::SecondsFromStart(stamps);
  for (size_t k = 1; k < seconds.size(); ++k) {
    EXPECT_NEAR(seconds[k] - seconds[k - 1], 0.1036, 0.0031);  // two jitters of at most 1.5 ms
  }
  const cv::Mat image = cv::imread(drive + "/image_02/data/0000000007.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(image.type(), CV_8UC3);
  EXPECT_EQ(image.cols, 310);
  EXPECT_EQ(image.rows, 94);
  const cv::Mat depth =
      cv::imread(drive + "/proj_depth/groundtruth/image_02/0000000007.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.type(), CV_16U);
}

TEST_F(SynthRaw, CalibrationHasTheRealFilesKeysAndKittiGeometry) {
  const std::string date_dir = Root() + "/" + summary_->drives[0].date;
  const ingest::RawCalibration calib = ingest::ReadRawCalibration(date_dir);
  EXPECT_NEAR(calib.p_rect[2](0, 0), 721.5377 * 310.0 / 1242.0, 1e-3);
  EXPECT_EQ(calib.s_rect[2], Eigen::Vector2d(310, 94));
  const double baseline = (calib.RectCamFromRect(2).topRightCorner<3, 1>() -
                           calib.RectCamFromRect(3).topRightCorner<3, 1>())
                              .norm();
  EXPECT_NEAR(baseline, 0.54, 1e-4);
  IDVO_REQUIRE_SHARED_DATA(data);
  // Same keys in the same order as the real recording day's files.
  for (const char* f : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"}) {
    const auto real = ingest::ReadKeyValueFile(data + "/kitti/raw_samples/2011_09_26/" + f);
    const auto ours = ingest::ReadKeyValueFile(date_dir + "/" + f);
    ASSERT_EQ(real.entries.size(), ours.entries.size()) << f;
    for (size_t i = 0; i < real.entries.size(); ++i) {
      EXPECT_EQ(real.entries[i].key, ours.entries[i].key) << f;
      EXPECT_EQ(std::count(real.entries[i].value.begin(), real.entries[i].value.end(), ' '),
                std::count(ours.entries[i].value.begin(), ours.entries[i].value.end(), ' '))
          << f << " " << real.entries[i].key;
    }
  }
  // The OXTS files have the real packet's 30 fields in the same number forms.
  const auto real_oxts = ReadTextFile(
      data + "/kitti/raw_samples/2011_09_26/2011_09_26_drive_0001_sync/oxts/data/0000000000.txt");
  const auto our_oxts = ReadTextFile(Drive(0) + "/oxts/data/0000000000.txt");
  EXPECT_EQ(std::count(real_oxts.begin(), real_oxts.end(), ' '),
            std::count(our_oxts.begin(), our_oxts.end(), ' '));
  EXPECT_EQ(
      ReadTextFile(data +
                   "/kitti/raw_samples/2011_09_26/2011_09_26_drive_0001_sync/oxts/dataformat.txt")
          .substr(0, 200),
      ReadTextFile(Drive(0) + "/oxts/dataformat.txt").substr(0, 200));
}

// KITTI devkit conversion of the written OXTS (Mercator scale from the first latitude,
// Rz Ry Rx) against the written camera poses moved into the IMU frame. The OXTS numbers have
// 14 significant digits (1e-12 deg of latitude is 0.1 um), so they agree to micrometres.
TEST_F(SynthRaw, PosesFromTheWrittenOxtsAgreeWithTheWrittenPoses) {
  for (size_t d = 0; d < 2; ++d) {
    const std::string drive = Drive(d);
    std::vector<ingest::OxtsPacket> packets;
    for (int k = 0; k < 100; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "/oxts/data/%010d.txt", k);
      packets.push_back(ingest::ReadOxtsPacket(drive + name));
    }
    const std::vector<Pose> imu = ingest::OxtsToPoses(packets);
    const ingest::RawCalibration calib =
        ingest::ReadRawCalibration(Root() + "/" + summary_->drives[d].date);
    const Pose cam2_from_imu = calib.RectCamFromRect(2) * calib.RectFromImu();
    const evaluate::Trajectory cam2 = evaluate::ReadTrajectory(drive + "/poses/image_02.txt");
    ASSERT_EQ(cam2.size(), imu.size());
    for (size_t k = 0; k < imu.size(); ++k) {
      const Pose expected = InverseRigid(cam2_from_imu) * cam2.world_from_cam[k] * cam2_from_imu;
      EXPECT_LT((expected.topRightCorner<3, 1>() - imu[k].topRightCorner<3, 1>()).norm(), 1e-5)
          << d << " " << k;
      EXPECT_LT(
          RotationAngle(expected.topLeftCorner<3, 3>().transpose() * imu[k].topLeftCorner<3, 3>()),
          1e-8);
    }
    // Velocities and accelerations are consistent with the motion: ve, vn integrate to the
    // displacement, and az holds gravity.
    for (size_t k = 1; k < imu.size(); ++k) {
      EXPECT_NEAR(packets[k].az, 9.81, 0.6);
      const double dt = 0.1036;
      const double speed = std::hypot(packets[k].ve, packets[k].vn);
      const double moved =
          (imu[k].topRightCorner<3, 1>() - imu[k - 1].topRightCorner<3, 1>()).norm();
      EXPECT_NEAR(moved, speed * dt, 0.05 + 0.05 * speed * dt) << k;
    }
  }
}

// Velodyne points, projected with the written calibration (protocols §3's chain), land on
// pixels whose dense depth equals the point's depth. Inverse depth is affine across a plane,
// so interpolating it bilinearly inside a pixel cell is exact on planar surfaces; what is left
// is the 1/256 m quantisation of the PNG and cells that straddle an edge (skipped when the
// cell's depths differ by more than 5 %).
TEST_F(SynthRaw, VelodynePointsAgreeWithTheDenseDepth) {
  const std::string drive = Drive(1);
  const ingest::RawCalibration calib =
      ingest::ReadRawCalibration(Root() + "/" + summary_->drives[1].date);
  const Pose cam2_from_velo = calib.RectCamFromRect(2) * calib.RectFromVelo();
  const Eigen::Matrix3d k = calib.Intrinsics(2);
  std::vector<double> errors;
  for (int frame : {0, 37, 99}) {
    char name[64];
    std::snprintf(name, sizeof(name), "%010d", frame);
    const auto points = ingest::ReadVelodyneScan(drive + "/velodyne_points/data/" + name + ".bin");
    const cv::Mat depth = cv::imread(drive + "/proj_depth/groundtruth/image_02/" + name + ".png",
                                     cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(depth.empty());
    for (const auto& p : points) {
      const Eigen::Vector3d x = (cam2_from_velo * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>();
      if (x.z() < 2.0) continue;
      const Eigen::Vector3d uv = k * x / x.z();
      const int u0 = static_cast<int>(std::floor(uv.x())),
                v0 = static_cast<int>(std::floor(uv.y()));
      if (u0 < 0 || v0 < 0 || u0 + 1 >= depth.cols || v0 + 1 >= depth.rows) continue;
      double d[4];
      bool ok = true;
      for (int i = 0; i < 4; ++i) {
        d[i] = depth.at<uint16_t>(v0 + i / 2, u0 + i % 2) / 256.0;
        ok = ok && d[i] > 0;
      }
      if (!ok) continue;
      const double lo = *std::min_element(d, d + 4), hi = *std::max_element(d, d + 4);
      if (hi > 1.05 * lo) continue;
      const double fu = uv.x() - u0, fv = uv.y() - v0;
      const double inverse =
          (1 - fu) * (1 - fv) / d[0] + fu * (1 - fv) / d[1] + (1 - fu) * fv / d[2] + fu * fv / d[3];
      errors.push_back(std::abs(1.0 / inverse - x.z()));
    }
  }
  ASSERT_GT(errors.size(), 1000u);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p95 = errors[errors.size() * 95 / 100];
  std::printf("velodyne vs dense depth: %zu points, median %.4f m, 95th %.4f m\n", errors.size(),
              median, p95);
  EXPECT_LT(median, 0.005);
  EXPECT_LT(p95, 0.03);
}

TEST_F(SynthRaw, StaticFramesAreTheStops) {
  const auto frames = ingest::ReadFrameList(Root() + "/static_frames.txt");
  int total = 0;
  for (const auto& d : summary_->drives) total += d.static_frames;
  ASSERT_EQ(static_cast<int>(frames.size()), total);
  ASSERT_GT(total, 5) << "the short drives should have stopped";
  std::map<std::string, std::vector<int64_t>> by_drive;
  for (const auto& f : frames) by_drive[f.drive].push_back(f.frame);
  for (size_t d = 0; d < 2; ++d) {
    const evaluate::Trajectory poses = evaluate::ReadTrajectory(Drive(d) + "/poses/image_02.txt");
    const auto& listed = by_drive[summary_->drives[d].name];
    for (size_t k = 1; k < poses.size(); ++k) {
      const bool is_static =
          std::find(listed.begin(), listed.end(), static_cast<int64_t>(k)) != listed.end();
      const double moved = (poses.world_from_cam[k].topRightCorner<3, 1>() -
                            poses.world_from_cam[k - 1].topRightCorner<3, 1>())
                               .norm();
      if (is_static) {
        EXPECT_EQ(moved, 0.0) << k;
        // The images of a stop differ only by sensor noise (1 grey level) and where other
        // cars drive.
        char a[48], b[48];
        std::snprintf(a, sizeof(a), "/image_02/data/%010zu.png", k - 1);
        std::snprintf(b, sizeof(b), "/image_02/data/%010zu.png", k);
        const cv::Mat ia = cv::imread(Drive(d) + a), ib = cv::imread(Drive(d) + b);
        cv::Mat diff;
        cv::absdiff(ia, ib, diff);
        cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
        EXPECT_LT(cv::countNonZero(diff > 8), ia.total() / 5) << k;
        EXPECT_GT(cv::countNonZero(diff), 0) << "sensor noise differs between frames";
      } else {
        EXPECT_GT(moved, 0.0) << k;
      }
    }
  }
}

TEST_F(SynthRaw, WrittenMotionStaysWithinTheBounds) {
  for (size_t d = 0; d < 2; ++d) {
    const evaluate::Trajectory poses = evaluate::ReadTrajectory(Drive(d) + "/poses/image_02.txt");
    const auto t = ingest::SecondsFromStart(
        ingest::ReadKittiTimestamps(Drive(d) + "/image_02/timestamps.txt"));
    std::vector<double> speed;
    for (size_t k = 1; k < poses.size(); ++k) {
      speed.push_back((poses.world_from_cam[k].topRightCorner<3, 1>() -
                       poses.world_from_cam[k - 1].topRightCorner<3, 1>())
                          .norm() /
                      (t[k] - t[k - 1]));
    }
    for (size_t k = 0; k < speed.size(); ++k) {
      EXPECT_LE(speed[k], 15.2);
      if (k > 0) {
        const double accel = (speed[k] - speed[k - 1]) / (0.5 * (t[k + 1] - t[k - 1]));
        EXPECT_LE(std::abs(accel), 3.0) << k;
      }
    }
  }
}

TEST_F(SynthRaw, SplitListsNameTheGeneratedTestDrive) {
  const auto images = ingest::ReadImageList(Root() + "/test_files_eigen.txt");
  ASSERT_EQ(images.size(), 5u);
  for (const auto& ref : images) {
    EXPECT_EQ(ref.drive, summary_->drives[0].name);
    EXPECT_TRUE(fs::is_regular_file(Root() + "/" + ingest::FormatImageRef(ref)))
        << ingest::FormatImageRef(ref);
  }
  const auto scenes = ingest::ReadSceneList(Root() + "/test_scenes_eigen.txt");
  ASSERT_EQ(scenes.size(), 1u);
  IDVO_REQUIRE_SHARED_DATA(data);
  const auto eigen = ingest::ReadSceneList(data + "/kitti/splits/test_scenes_eigen.txt");
  EXPECT_NE(std::find(eigen.begin(), eigen.end(), scenes[0]), eigen.end()) << scenes[0];
  // The training drive is not an Eigen test scene.
  const std::string train = summary_->drives[1].name.substr(0, summary_->drives[1].name.size() - 5);
  EXPECT_EQ(std::find(eigen.begin(), eigen.end(), train), eigen.end()) << train;
}

// Byte-identical output for the same seed, different output for another seed; the second
// run on a single thread, so neither the frame pipeline nor the parallel rows and scan
// columns may make the bytes depend on scheduling.
TEST(RunSynth, SameSeedGivesIdenticalBytes) {
  SetLogLevel(LogLevel::kQuiet);
  TempDir dir;
  SynthOptions o = SmallRaw(dir.File("a"));
  o.drives = 1;
  o.frames = 6;
  RunSynth(o);
  o.output_dir = dir.File("b");
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    RunSynth(o);
  }
  o.output_dir = dir.File("c");
  o.seed = 2;
  RunSynth(o);
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir.File("a"))) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), dir.File("a")).string();
    EXPECT_EQ(testing::ReadAll(entry.path().string()), testing::ReadAll(dir.File("b/" + relative)))
        << relative;
    ++files;
  }
  EXPECT_GT(files, 40u);
  EXPECT_NE(testing::ReadAll(dir.File("a/synth.json")), testing::ReadAll(dir.File("c/synth.json")));
}

TEST(RunSynth, NeverOverwritesWithoutForce) {
  TempDir dir;
  SynthOptions o = SmallRaw(dir.File("out"));
  o.drives = 1;
  o.test_drives = 0;
  o.frames = 2;
  o.velodyne = false;
  RunSynth(o);
  const std::string before = testing::ReadAll(dir.File("out/synth.json"));
  o.seed = 5;
  EXPECT_THROW(RunSynth(o), InputError);
  EXPECT_EQ(testing::ReadAll(dir.File("out/synth.json")), before);
  o.force = true;
  RunSynth(o);
  EXPECT_NE(testing::ReadAll(dir.File("out/synth.json")), before);
}

TEST(RunSynth, RejectsBadOptions) {
  SynthOptions o;
  o.output_dir = "x";
  o.frames = 1;
  EXPECT_THROW(o.Check(), InputError);
  o.frames = 10;
  o.test_drives = 3;
  o.drives = 2;
  EXPECT_THROW(o.Check(), InputError);
  o.test_drives = 0;
  o.camera_02 = o.camera_03 = o.velodyne = false;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(RunSynth, OdometryLayoutReadsBackWithTheEvaluationReaders) {
  TempDir dir;
  SynthOptions o = SmallRaw(dir.File("odo"));
  o.layout = Layout::kOdometry;
  o.drives = 2;
  o.test_drives = 0;
  o.frames = 12;
  RunSynth(o);
  for (const char* seq : {"00", "01"}) {
    const std::string s = dir.File("odo/sequences/") + seq;
    EXPECT_TRUE(fs::is_regular_file(s + "/image_2/000000.png"));
    EXPECT_TRUE(fs::is_regular_file(s + "/image_3/000011.png"));
    EXPECT_TRUE(fs::is_regular_file(s + "/velodyne/000011.bin"));
    const ingest::OdometryCalibration calib = ingest::ReadOdometryCalibration(s + "/calib.txt");
    EXPECT_NEAR(calib.p[2](0, 0), 721.5377 * 310.0 / 1242.0, 1e-3);
    EXPECT_EQ(evaluate::ReadTimes(s + "/times.txt").size(), 12u);
    const std::string poses = dir.File("odo/poses/") + seq + ".txt";
    EXPECT_EQ(evaluate::ReadTrajectory(poses).size(), 12u);
    // The evaluation finds times.txt through the KITTI layout and scores truth as zero error.
    evaluate::PoseEvalOptions eval;
    eval.gt_path = eval.pred_path = poses;
    const auto report = evaluate::EvaluatePose(eval);
    EXPECT_EQ(report.sequences[0].times.source, evaluate::TimeStepSource::kTimesTxt);
    EXPECT_LT(report.sequences[0].snippet_ate->mean, 1e-12);
  }
}

}  // namespace
}  // namespace idvo::synth
