// Whole reports: KITTI 00 with the real ORB-SLAM2 and S-PTAM estimates, depth on generated
// drives, training runs, and `idvo evaluate ... --report`.
#include "report/report.h"

#include "common/log.h"
#include "common/text_parse.h"
#include "evaluate/npy.h"
#include "evaluate/trajectory_io.h"
#include "ingest/kitti_raw.h"
#include "report/plot.h"
#include "synth/synth.h"
#include "tests/cli_run.h"
#include "tests/report/report_fixtures.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::report {
namespace {

using testing::Idvo;
using testing::PixelsOf;
using testing::ReadAll;
using testing::TempDir;

size_t Count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// The page must not reach the network: every image is a data URI, no script, no style sheet
// or font from elsewhere, no link out.
void ExpectSelfContained(const std::string& html) {
  for (size_t at = html.find("src=\""); at != std::string::npos; at = html.find("src=\"", at + 1))
    EXPECT_EQ(html.compare(at + 5, 5, "data:"), 0) << html.substr(at, 40);
  for (const char* banned : {"<script", "<link", "url(", "@import", "href=\"http", "<iframe"})
    EXPECT_EQ(html.find(banned), std::string::npos) << banned;
}

TEST(KittiReport, Sequence00WithOrbSlam2AndSptam) {
  IDVO_REQUIRE_SHARED_DATA(data);
  TempDir dir;
  const std::string gt = data + "/kitti/odometry/poses/00.txt";
  for (const char* m : {"ORB", "SPTAM"}) {
    const auto r = Idvo({"evaluate", "pose", "--gt", gt, "--pred",
                         data + "/trajectories/kitti_00/KITTI_00_" + m + ".txt", "--name", "00",
                         "--json", dir.File(std::string(m) + "/metrics.json"), "--csv-dir",
                         dir.File(std::string(m) + "/csv")});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const auto r = Idvo({"report", "--pose", "ORB-SLAM2=" + dir.File("ORB/metrics.json"), "--pose",
                       "S-PTAM=" + dir.File("SPTAM/metrics.json"), "-o", dir.File("report.html"),
                       "--png-dir", dir.File("png")});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = ReadAll(dir.File("report.html"));
  ExpectSelfContained(html);
  for (const char* id : {"trajectory_00", "speed_00", "speed_zoom_00", "yaw_rate_00",
                         "yaw_rate_zoom_00", "acceleration_00", "jerk_00", "t_rel_length",
                         "r_rel_length", "t_rel_speed", "r_rel_speed", "snippet_ate"}) {
    EXPECT_EQ(Count(html, std::string("<figure id=\"fig-") + id + "\""), 1u) << id;
    EXPECT_TRUE(fs::is_regular_file(dir.File(std::string("png/") + id + ".png"))) << id;
  }
  // Every table carries the JSON's numbers, with the protocol named.
  for (const char* m : {"ORB", "SPTAM"}) {
    const nlohmann::json doc =
        nlohmann::json::parse(ReadAll(dir.File(std::string(m) + "/metrics.json")));
    const nlohmann::json& s = doc["sequences"][0];
    for (const double v :
         {s["ape"]["translation_m"]["rmse"].get<double>(), s["kitti"]["t_rel_pct"].get<double>(),
          s["snippet_ate"]["mean"].get<double>()}) {
      EXPECT_NE(html.find("<td>" + FormatNumber(v, 5) + "</td>"), std::string::npos) << v;
    }
    EXPECT_NE(html.find(EscapeXml(s["kitti"]["protocol"].get<std::string>())), std::string::npos);
  }
  EXPECT_NE(html.find("<b>Protocol</b>: evo-ape"), std::string::npos);
  // The trajectory plot: ground truth black, ORB-SLAM2 blue, S-PTAM vermillion, all drawn.
  const cv::Mat traj = cv::imread(dir.File("png/trajectory_00.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(traj.empty());
  EXPECT_EQ(traj.cols, 1800);
  EXPECT_GT(PixelsOf(traj, kGroundTruthColor), 2000u);
  EXPECT_GT(PixelsOf(traj, MethodColor(0)), 2000u);
  EXPECT_GT(PixelsOf(traj, MethodColor(1)), 2000u);
}

TEST(TrainingReport, LossCurvesOfARun) {
  TempDir dir;
  std::string log = "iteration,elapsed_s,total,inertia,rec,ssim,3d,mask,smooth,iterations_per_s\n";
  for (int i = 1; i <= 50; ++i) {
    log += std::to_string(i) + "," + std::to_string(i * 0.5) + "," + std::to_string(2.0 / i) +
           ",0.01,0.5,0.2,0.1,0.05,0.001,2\n";
  }
  dir.Write("run/log.csv", log);
  dir.Write("run/validation.csv",
            "iteration,loss,snippet_ate,snippet_ate_std,mean_odometry_ate,windows\n"
            "25,1,0.2,0.1,0.1,30\n50,1,0.09,0.05,0.1,30\n");
  const auto r = Idvo({"report", "--run", "iDVO=" + dir.File("run"), "-o", dir.File("r.html")});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = ReadAll(dir.File("r.html"));
  ExpectSelfContained(html);
  for (const char* id : {"loss_total", "loss_inertia", "loss_rec", "loss_ssim", "loss_3d",
                         "loss_mask", "loss_smooth", "validation_snippet_ate"}) {
    EXPECT_EQ(Count(html, std::string("<figure id=\"fig-") + id + "\""), 1u) << id;
  }
  EXPECT_NE(html.find("50 logged iterations"), std::string::npos);
}

// Depth: a generated Eigen-style split, predictions = the exact depth with a bias on one
// image, evaluated and reported from the CLI.
class DepthReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetLogLevel(LogLevel::kQuiet);
    dir_ = new TempDir();
    synth::SynthOptions o;
    o.output_dir = dir_->File("raw");
    o.drives = 1;
    o.test_drives = 1;
    o.frames = 10;
    o.width = 414;
    o.height = 125;
    o.camera_03 = false;
    o.velodyne_model.azimuth_step_deg = 0.3;
    o.test_frames_per_drive = 5;
    synth::RunSynth(o);
    const auto refs = ingest::ReadImageList(dir_->File("raw/test_files_eigen.txt"));
    std::vector<float> all;
    for (size_t i = 0; i < refs.size(); ++i) {
      char frame[32];
      std::snprintf(frame, sizeof(frame), "%010lld.png", static_cast<long long>(refs[i].frame));
      const cv::Mat png = cv::imread(dir_->File("raw/" + refs[i].date + "/" + refs[i].drive +
                                                "/proj_depth/groundtruth/image_02/") +
                                         frame,
                                     cv::IMREAD_UNCHANGED);
      cv::Mat depth;
      png.convertTo(depth, CV_32F, 1.0 / 256.0);
      cv::resize(depth, depth, cv::Size(207, 62), 0, 0, cv::INTER_AREA);
      // Image 2 is 30 % too far at the bottom rows (a wrong road): the worst image.
      if (i == 2) depth(cv::Rect(0, 40, 207, 22)) *= 1.3;
      depth.setTo(1.0f, depth < 1.0f);
      all.insert(all.end(), depth.begin<float>(), depth.end<float>());
    }
    count_ = refs.size();
    evaluate::WriteNpyFloat(dir_->File("pred.npy"), {refs.size(), 62, 207}, all);
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
  static size_t count_;
};
TempDir* DepthReport::dir_ = nullptr;
size_t DepthReport::count_ = 0;

TEST_F(DepthReport, DrawsTheLowestMedianAndHighestAbsRelImages) {
  ASSERT_EQ(count_, 5u);
  const auto e = Idvo({"evaluate", "depth", "--data", dir_->File("raw"), "--pred",
                       dir_->File("pred.npy"), "--json", dir_->File("d/depth.json"), "--csv",
                       dir_->File("d/images.csv"), "--report", dir_->File("d/direct.html")});
  ASSERT_EQ(e.code, 0) << e.err;
  const auto r = Idvo({"report", "--depth", "exact=" + dir_->File("d/depth.json"), "-o",
                       dir_->File("depth.html"), "--png-dir", dir_->File("depth_png")});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* page : {"depth.html", "d/direct.html"}) {
    const std::string html = ReadAll(dir_->File(page));
    ExpectSelfContained(html);
    EXPECT_EQ(Count(html, "data:image/jpeg;base64,"), 9u) << page;  // 3 images x 3 panels
    EXPECT_NE(html.find("lowest abs_rel"), std::string::npos);
    EXPECT_NE(html.find("highest abs_rel"), std::string::npos);
    EXPECT_EQ(Count(html, "<figure id=\"fig-depth_abs_rel\""), 1u);
  }
  // The highest abs_rel is the biased image, and the table holds the JSON's mean.
  const nlohmann::json doc = nlohmann::json::parse(ReadAll(dir_->File("d/depth.json")));
  const std::string html = ReadAll(dir_->File("depth.html"));
  const auto images = ingest::ReadImageList(dir_->File("raw/test_files_eigen.txt"));
  const std::string worst = ingest::FormatImageRef(images[2]);
  EXPECT_NE(html.find("exact: " + worst + "</h4>\n<p class=\"protocol\">highest abs_rel"),
            std::string::npos);
  EXPECT_NE(html.find("<td>" + FormatNumber(doc["metrics"]["abs_rel"].get<double>(), 4) + "</td>"),
            std::string::npos);
  EXPECT_NE(html.find(EscapeXml(doc["protocol"].get<std::string>())), std::string::npos);
  // PNG panels for papers: the depth colour map fills the prediction panel.
  const cv::Mat prediction =
      cv::imread(dir_->File("depth_png/depth_exact_2_prediction.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(prediction.empty());
  EXPECT_EQ(prediction.cols, 414);
  EXPECT_TRUE(fs::is_regular_file(dir_->File("depth_png/depth_abs_rel.png")));
}

TEST_F(DepthReport, MissingPredictionsAreNamedAndNothingIsWritten) {
  const auto e = Idvo({"evaluate", "depth", "--data", dir_->File("raw"), "--pred",
                       dir_->File("pred.npy"), "--json", dir_->File("m/depth.json")});
  ASSERT_EQ(e.code, 0) << e.err;
  fs::copy_file(dir_->File("pred.npy"), dir_->File("m/pred.npy"));
  nlohmann::json doc = nlohmann::json::parse(ReadAll(dir_->File("m/depth.json")));
  doc["inputs"]["predictions"] = dir_->File("m/gone.npy");
  dir_->Write("m/depth.json", doc.dump());
  const auto r =
      Idvo({"report", "--depth", dir_->File("m/depth.json"), "-o", dir_->File("m/r.html")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(dir_->File("m/depth.json") + ": records " + dir_->File("m/gone.npy") +
                       " but it is not there"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_->File("m/r.html")));
  // Without test images the page needs no predictions.
  const auto ok = Idvo({"report", "--depth", dir_->File("m/depth.json"), "--depth-images", "0",
                        "-o", dir_->File("m/r.html")});
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// SfMLearner snippet folders have no trajectory: the page shows their snippet ATE and says
// why the rest is missing.
TEST(SnippetReport, ShowsTheSnippetAteAndWhyTheRestIsMissing) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(60, 8);
  dir.Write("gt.txt", testing::KittiText(gt));
  for (int start = 0; start + 5 <= 60; ++start) {
    evaluate::Trajectory snippet;
    for (int k = 0; k < 5; ++k) {
      snippet.world_from_cam.push_back(gt[start].inverse() * gt[start + k]);
      snippet.timestamps_s.push_back(0.1 * (start + k));
    }
    char name[32];
    std::snprintf(name, sizeof(name), "snips/%06d.txt", start);
    dir.Write(name, evaluate::FormatTum(snippet));
  }
  const auto e = Idvo({"evaluate", "pose", "--gt", dir.File("gt.txt"), "--pred", dir.File("snips"),
                       "--json", dir.File("s.json"), "--csv-dir", dir.File("s_csv")});
  ASSERT_EQ(e.code, 0) << e.err;
  const auto r = Idvo({"report", "--pose", dir.File("s.json"), "-o", dir.File("r.html")});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = ReadAll(dir.File("r.html"));
  EXPECT_EQ(Count(html, "<figure"), 1u);
  EXPECT_EQ(Count(html, "<figure id=\"fig-snippet_ate\""), 1u);
  EXPECT_NE(html.find("<li>s, gt: ape not computed ("), std::string::npos);
}

TEST(EvaluatePoseReport, WritesThePageWithTheOtherOutputs) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(400, 9);
  dir.Write("gt.txt", testing::KittiText(gt));
  dir.Write("sawtooth.txt", testing::KittiText(testing::SawTooth(gt, 0.5, 5, 2)));
  const auto r = Idvo({"evaluate", "pose", "--gt", dir.File("gt.txt"), "--pred",
                       dir.File("sawtooth.txt"), "--report", dir.File("r.html")});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = ReadAll(dir.File("r.html"));
  ExpectSelfContained(html);
  EXPECT_NE(html.find("<title>Pose evaluation: sawtooth</title>"), std::string::npos);
  EXPECT_EQ(Count(html, "<figure id=\"fig-trajectory_gt\""), 1u);
  // Refused without --force, and then nothing else is written either.
  const auto again =
      Idvo({"evaluate", "pose", "--gt", dir.File("gt.txt"), "--pred", dir.File("sawtooth.txt"),
            "--json", dir.File("m.json"), "--report", dir.File("r.html")});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("already exists; pass --force"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir.File("m.json")));
}

}  // namespace
}  // namespace idvo::report
