#include "evaluate/pose_evaluation.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "evaluate/trajectory_io.h"
#include "schemas/schemas.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace idvo::evaluate {
namespace {

using testing::TempDir;

std::string Kitti(const std::vector<Pose>& poses, bool indexed = false, size_t drop_every = 0) {
  Trajectory t;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (drop_every > 0 && i % drop_every == drop_every - 1) continue;
    t.world_from_cam.push_back(poses[i]);
    t.frame_ids.push_back(static_cast<int64_t>(i));
  }
  return FormatKitti(t, indexed);
}

std::vector<Pose> Noisy(const std::vector<Pose>& poses, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, sigma);
  std::vector<Pose> out = poses;
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (auto& p : out) {
    drift += Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    p.topRightCorner<3, 1>() += drift;
  }
  return out;
}

PoseEvalOptions Single(const std::string& gt, const std::string& pred) {
  PoseEvalOptions o;
  o.gt_path = gt;
  o.pred_path = pred;
  return o;
}

TEST(EvaluatePose, GroundTruthAgainstItselfIsZeroEverywhere) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1500, 1);
  const std::string path = dir.Write("poses/05.txt", Kitti(gt));
  const PoseReport r = EvaluatePose(Single(path, path));
  ASSERT_EQ(r.sequences.size(), 1u);
  const SequenceReport& s = r.sequences[0];
  EXPECT_EQ(s.name, "05");
  EXPECT_EQ(s.times.source, TimeStepSource::kFixedPeriod);
  EXPECT_LT(s.snippet_ate->mean, 1e-12);
  EXPECT_LT(s.ape->translation_stats.max, 1e-9);
  EXPECT_LT(s.rpe->translation_stats.max, 1e-9);
  EXPECT_LT(s.kitti->t_rel_pct, 1e-9);
  EXPECT_NEAR(s.smoothness->speed_rmse_mps, 0.0, 1e-9);
  EXPECT_NEAR(s.smoothness->roughness_ratio, 1.0, 1e-9);
  EXPECT_TRUE(s.not_applicable.empty());
}

TEST(EvaluatePose, TimesAreFoundInTheKittiLayout) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(30, 2);
  const std::string path = dir.Write("dataset/poses/07.txt", Kitti(gt));
  std::string times;
  for (int i = 0; i < 30; ++i) times += std::to_string(0.2 * i) + "\n";
  dir.Write("dataset/sequences/07/times.txt", times);
  PoseEvalOptions o = Single(path, path);
  o.name = "07-my-method";  // the display name does not change where times are found
  const PoseReport r = EvaluatePose(o);
  EXPECT_EQ(r.sequences[0].name, "07-my-method");
  EXPECT_EQ(r.sequences[0].times.source, TimeStepSource::kTimesTxt);
  EXPECT_NEAR(r.sequences[0].pair_times_s[10], 2.0, 1e-12);
}

TEST(EvaluatePose, TimesWithTheWrongCountAreAnError) {
  TempDir dir;
  const std::string path = dir.Write("gt.txt", Kitti(testing::CarTrajectory(30, 2)));
  PoseEvalOptions o = Single(path, path);
  o.times_path = dir.Write("times.txt", "0\n0.1\n");
  EXPECT_THROW(EvaluatePose(o), InputError);
}

TEST(EvaluatePose, TwelveColumnPredictionMustCoverEveryFrame) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(40, 3);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const std::string pred_path =
      dir.Write("pred.txt", Kitti(std::vector<Pose>(gt.begin(), gt.end() - 1)));
  try {
    EvaluatePose(Single(gt_path, pred_path));
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(pred_path + ": has 39 poses but the ground truth", 0), 0u) << m;
  }
}

TEST(EvaluatePose, ThirteenAndTwelveColumnFormsAgree) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1200, 4);
  const auto pred = Noisy(gt, 0.01, 5);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const PoseReport a = EvaluatePose(Single(gt_path, dir.Write("p12.txt", Kitti(pred))));
  const PoseReport b = EvaluatePose(Single(gt_path, dir.Write("p13.txt", Kitti(pred, true))));
  const auto& x = a.sequences[0];
  const auto& y = b.sequences[0];
  EXPECT_EQ(x.snippet_ate->mean, y.snippet_ate->mean);
  EXPECT_EQ(x.ape->translation_stats.rmse, y.ape->translation_stats.rmse);
  EXPECT_EQ(x.rpe->translation_stats.rmse, y.rpe->translation_stats.rmse);
  EXPECT_EQ(x.kitti->t_rel_pct, y.kitti->t_rel_pct);
  EXPECT_EQ(x.smoothness->roughness_pred_mps, y.smoothness->roughness_pred_mps);
}

TEST(EvaluatePose, PartialThirteenColumnPredictionSkipsWhatItLacks) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1200, 6);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const PoseReport r = EvaluatePose(Single(gt_path, dir.Write("p.txt", Kitti(gt, true, 50))));
  const auto& s = r.sequences[0];
  EXPECT_EQ(s.pair_frame_ids.size(), 1200u - 24u);
  EXPECT_GT(s.snippet_ate->skipped, 0u);
  EXPECT_GT(s.kitti->skipped, 0u);
  EXPECT_LT(s.kitti->t_rel_pct, 1e-9);
}

TEST(EvaluatePose, TumPredictionAgainstKittiGroundTruthWithTimes) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(100, 7);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  Trajectory pred;
  pred.world_from_cam = gt;
  for (int i = 0; i < 100; ++i) pred.timestamps_s.push_back(0.1 * i + 0.003);
  PoseEvalOptions o = Single(gt_path, dir.Write("pred.tum", FormatTum(pred)));
  std::string times;
  for (int i = 0; i < 100; ++i) times += std::to_string(0.1 * i) + "\n";
  o.times_path = dir.Write("times.txt", times);
  const PoseReport r = EvaluatePose(o);
  EXPECT_EQ(r.sequences[0].matching, "evo-nearest");
  EXPECT_EQ(r.sequences[0].pair_frame_ids.size(), 100u);
  EXPECT_LT(r.sequences[0].ape->translation_stats.max, 1e-9);
  // Without times the KITTI ground truth has no stamps to associate with.
  o.times_path.clear();
  EXPECT_THROW(EvaluatePose(o), InputError);
}

TEST(EvaluatePose, SnippetFolderPredictionGivesOnlySnippetAte) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(20, 8);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  for (int start = 0; start + 5 <= 20; ++start) {
    Trajectory snippet;
    for (int k = 0; k < 5; ++k) {
      snippet.world_from_cam.push_back(gt[start].inverse() * gt[start + k]);
      snippet.timestamps_s.push_back(0.1 * (start + k));
    }
    char name[32];
    std::snprintf(name, sizeof(name), "snips/%06d.txt", start);
    dir.Write(name, FormatTum(snippet));
  }
  const PoseReport r = EvaluatePose(Single(gt_path, dir.File("snips")));
  const auto& s = r.sequences[0];
  EXPECT_EQ(s.pred.format, TrajectoryFormat::kSnippets);
  EXPECT_EQ(s.snippet_ate->windows.size(), 16u);
  EXPECT_LT(s.snippet_ate->mean, 1e-12);
  EXPECT_FALSE(s.ape.has_value());
  EXPECT_EQ(s.not_applicable.count("ape"), 1u);
}

TEST(EvaluatePose, ManySequencesArePooled) {
  TempDir dir;
  PoseEvalOptions o;
  o.gt_dir = dir.File("gt");
  o.pred_dir = dir.File("pred");
  o.sequences = {"09", "10"};
  const auto gt9 = testing::CarTrajectory(1300, 9);
  const auto gt10 = testing::CarTrajectory(900, 10);
  dir.Write("gt/09.txt", Kitti(gt9));
  dir.Write("gt/10.txt", Kitti(gt10));
  dir.Write("pred/09.txt", Kitti(Noisy(gt9, 0.01, 1)));
  dir.Write("pred/10.txt", Kitti(Noisy(gt10, 0.02, 2)));
  const PoseReport r = EvaluatePose(o);
  ASSERT_EQ(r.sequences.size(), 2u);
  const size_t windows =
      r.sequences[0].snippet_ate->windows.size() + r.sequences[1].snippet_ate->windows.size();
  EXPECT_EQ(r.pooled_snippet_ate->windows.size(), windows);
  EXPECT_EQ(windows, (1300u - 4u) + (900u - 4u));
  const size_t segments =
      r.sequences[0].kitti->segments.size() + r.sequences[1].kitti->segments.size();
  ASSERT_EQ(r.pooled_kitti->segments.size(), segments);
  double t_sum = 0;
  for (const auto& s : r.pooled_kitti->segments) t_sum += s.t_err;
  EXPECT_NEAR(r.pooled_kitti->t_rel_pct, 100.0 * t_sum / static_cast<double>(segments), 1e-9);
}

TEST(EvaluatePose, MissingSequenceFileNamesIt) {
  TempDir dir;
  PoseEvalOptions o;
  o.gt_dir = dir.File("gt");
  o.pred_dir = dir.File("pred");
  o.sequences = {"09"};
  dir.Write("gt/09.txt", Kitti(testing::CarTrajectory(10, 1)));
  try {
    EvaluatePose(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pred/09.txt: cannot open"), std::string::npos)
        << e.what();
  }
}

TEST(PoseEvalOptions, CheckRejectsContradictions) {
  PoseEvalOptions both = Single("a", "b");
  both.gt_dir = "x";
  EXPECT_THROW(both.Check(), InputError);
  EXPECT_THROW(PoseEvalOptions{}.Check(), InputError);
  PoseEvalOptions half;
  half.gt_path = "a";
  EXPECT_THROW(half.Check(), InputError);
  PoseEvalOptions window = Single("a", "b");
  window.window = 1;
  EXPECT_THROW(window.Check(), InputError);
  PoseEvalOptions delta = Single("a", "b");
  delta.rpe.delta = 1.5;
  EXPECT_THROW(delta.Check(), InputError);
  delta.rpe.unit = DeltaUnit::kMeters;
  EXPECT_NO_THROW(delta.Check());
  delta.rpe.all_pairs = true;
  EXPECT_THROW(delta.Check(), InputError);
}

TEST(PoseReport, JsonFollowsTheSchemaAndCarriesEverySetting) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1100, 11);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const PoseReport r = EvaluatePose(Single(gt_path, dir.Write("p.txt", Kitti(Noisy(gt, 0.01, 3)))));
  const nlohmann::json doc = nlohmann::json::parse(PoseReportJson(r));
  const JsonSchema schema(nlohmann::json::parse(schemas::kPoseMetrics));
  const auto errors = schema.Validate(doc);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(doc["settings"]["alignment"], "sim3");
  EXPECT_EQ(doc["settings"]["kitti"]["precision"], "float64");
  EXPECT_EQ(doc["sequences"][0]["snippet_ate"]["windows"], 1096);
  EXPECT_DOUBLE_EQ(doc["sequences"][0]["kitti"]["t_rel_pct"].get<double>(),
                   r.sequences[0].kitti->t_rel_pct);
  for (const char* block : {"snippet_ate", "ape", "rpe", "kitti", "smoothness"}) {
    EXPECT_GT(doc["sequences"][0][block]["protocol"].get<std::string>().size(), 10u) << block;
  }
}

TEST(PoseReport, SchemaRejectsABrokenDocument) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(100, 12);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  nlohmann::json doc =
      nlohmann::json::parse(PoseReportJson(EvaluatePose(Single(gt_path, gt_path))));
  const JsonSchema schema(nlohmann::json::parse(schemas::kPoseMetrics));
  doc["sequences"][0]["ape"].erase("scale");
  doc["settings"]["alignment"] = "affine";
  EXPECT_EQ(schema.Validate(doc).size(), 2u);
}

TEST(PoseReport, CsvFilesHoldCurvesAndSegments) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1100, 13);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const PoseReport r = EvaluatePose(Single(gt_path, dir.Write("p.txt", Kitti(Noisy(gt, 0.01, 4)))));
  const auto files = PoseReportCsv(r);
  ASSERT_EQ(files.size(), 4u);
  // Every file starts with the settings record as a comment line, then the header.
  const std::string& with_settings = files.at("gt_frames.csv");
  ASSERT_EQ(with_settings.substr(0, with_settings.find('\n')), "# " + PoseSettingsLine(r.options));
  for (const auto& [name, content] : files) EXPECT_EQ(content.rfind("# idvo ", 0), 0u) << name;
  const std::string frames = with_settings.substr(with_settings.find('\n') + 1);
  EXPECT_EQ(
      frames.substr(0, frames.find('\n')),
      "frame,time_s,ape_translation_m,ape_rotation_deg,speed_gt_mps,speed_pred_mps,yaw_rate_gt_dps,"
      "yaw_rate_pred_dps,accel_gt_mps2,accel_pred_mps2,jerk_gt_mps3,jerk_pred_mps3,gt_x_m,gt_y_m,"
      "gt_z_m,pred_x_m,pred_y_m,pred_z_m");
  EXPECT_EQ(std::count(frames.begin(), frames.end(), '\n'), 1101);
  // The positions: the ground truth's, and the prediction aligned as for the APE (within the
  // APE error of the ground truth).
  const size_t row_500 = [&] {
    size_t at = 0;
    for (int line = 0; line < 501; ++line) at = frames.find('\n', at) + 1;
    return at;
  }();
  std::vector<double> fields;
  std::stringstream row(frames.substr(row_500, frames.find('\n', row_500) - row_500));
  for (std::string f; std::getline(row, f, ',');) fields.push_back(f.empty() ? NAN : std::stod(f));
  ASSERT_EQ(fields.size(), 18u);
  EXPECT_EQ(fields[0], 500);
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(fields[12 + a], gt[500](a, 3));
    EXPECT_NEAR(fields[15 + a], gt[500](a, 3), r.sequences[0].ape->translation_stats.max + 1e-9);
  }
  const double error =
      std::hypot(fields[15] - fields[12], fields[16] - fields[13], fields[17] - fields[14]);
  EXPECT_NEAR(error, r.sequences[0].ape->translation_m[500], 1e-9);
  // The JSON names the files per sequence, and the folder when given.
  const nlohmann::json doc = nlohmann::json::parse(PoseReportJson(r, "csv"));
  EXPECT_EQ(doc["schema_version"], kPoseMetricsSchemaVersion);
  EXPECT_EQ(doc["csv_dir"], "csv");
  EXPECT_EQ(doc["sequences"][0]["csv_files"]["frames"], "gt_frames.csv");
  EXPECT_EQ(doc["sequences"][0]["csv_files"]["snippets"], "gt_snippets.csv");
  EXPECT_FALSE(nlohmann::json::parse(PoseReportJson(r)).contains("csv_dir"));
  const std::string& segments = files.at("gt_segments.csv");
  EXPECT_EQ(static_cast<size_t>(std::count(segments.begin(), segments.end(), '\n')),
            r.sequences[0].kitti->segments.size() + 2);  // the settings line and the header
  EXPECT_TRUE(files.count("gt_rpe.csv") && files.count("gt_snippets.csv"));
}

TEST(EvaluatePose, FourDofAlignmentOnTheFirstPairsIsRecorded) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(300, 15);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  PoseEvalOptions o = Single(gt_path, dir.Write("p.txt", Kitti(Noisy(gt, 0.01, 6))));
  o.alignment = Alignment::kYaw;
  o.align.first_n = 50;
  const PoseReport r = EvaluatePose(o);
  EXPECT_DOUBLE_EQ(r.sequences[0].ape->transform.scale, 1.0);
  const nlohmann::json doc = nlohmann::json::parse(PoseReportJson(r));
  EXPECT_TRUE(JsonSchema(nlohmann::json::parse(schemas::kPoseMetrics)).Validate(doc).empty());
  EXPECT_EQ(doc["settings"]["alignment"], "4dof");
  EXPECT_EQ(doc["settings"]["align_first"], 50);
  EXPECT_EQ(doc["settings"]["up_axis"], "y");
  EXPECT_NE(doc["sequences"][0]["ape"]["protocol"].get<std::string>().find(
                "evo-ape: 4-DoF alignment 4dof (about y) fitted on the first 50 pairs"),
            std::string::npos);
}

TEST(Fingerprint, IsFnv1a64) {
  EXPECT_EQ(Fingerprint(""), "cbf29ce484222325");  // the published test vectors
  EXPECT_EQ(Fingerprint("a"), "af63dc4c8601ec8c");
  TempDir dir;
  const std::string gt_path = dir.Write("gt.txt", Kitti(testing::CarTrajectory(50, 3)));
  const nlohmann::json doc =
      nlohmann::json::parse(PoseReportJson(EvaluatePose(Single(gt_path, gt_path))));
  EXPECT_EQ(doc["sequences"][0]["ground_truth"]["fnv1a64"], Fingerprint(testing::ReadAll(gt_path)));
}

TEST(PoseReport, MarkdownNamesEveryProtocol) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(1100, 14);
  const std::string gt_path = dir.Write("gt.txt", Kitti(gt));
  const std::string md = PoseReportMarkdown(EvaluatePose(Single(gt_path, gt_path)));
  for (const char* p :
       {"sfmlearner-ate5", "evo-ape", "evo-rpe", "kitti-devkit", "idvo-smoothness-1"}) {
    EXPECT_NE(md.find(p), std::string::npos) << p;
  }
  EXPECT_NE(md.find("| gt | 0 | 0 |"), std::string::npos) << md;
}

// A flagged training-store overlap is stated once, under the settings.
TEST(PoseReport, MarkdownStatesALeakageOnce) {
  PoseReport report;
  report.options.leakage = "flagged: odometry sequence 09 is in the training store";
  const std::string md = PoseReportMarkdown(report);
  const size_t first = md.find("**Leakage flagged:");
  ASSERT_NE(first, std::string::npos) << md;
  EXPECT_EQ(md.find("**Leakage", first + 1), std::string::npos) << md;
}

}  // namespace
}  // namespace idvo::evaluate
