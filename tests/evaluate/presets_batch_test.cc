// Protocol presets, the many-runs batch and its exports, and the import forms of learned VO
// evaluated end to end: each must give exactly the numbers of the plain evaluation.
#include "evaluate/batch.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_import.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "evaluate/trajectory_io.h"
#include "tests/settings_fields.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

namespace idvo::evaluate {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string KittiGt(const std::string& seq) {
  return testing::SharedDataDir() + "/kitti/odometry/poses/" + seq + ".txt";
}

bool HaveSharedData() { return fs::exists(KittiGt("00")) && fs::exists(KittiGt("09")); }

// The JSON of a report without the preset's name: what must agree between a preset and the
// plain flags it stands for.
nlohmann::json WithoutPreset(const PoseReport& r) {
  nlohmann::json doc = nlohmann::json::parse(PoseReportJson(r));
  doc["settings"].erase("preset");
  return doc;
}

PoseEvalOptions Pair(const std::string& gt, const std::string& pred) {
  PoseEvalOptions o;
  o.gt_path = gt;
  o.pred_path = pred;
  return o;
}

TEST(PosePresets, EachReproducesItsPlainFlagsExactly) {
  if (!HaveSharedData()) GTEST_SKIP() << "no shared data at " << testing::SharedDataDir();
  const std::string gt = KittiGt("00");
  const std::string pred = testing::SharedDataDir() + "/trajectories/kitti_00/KITTI_00_ORB.txt";
  // The plain flags each preset stands for, written out by hand.
  std::map<std::string, PoseEvalOptions> plain;
  PoseEvalOptions o = Pair(gt, pred);
  o.alignment = Alignment::kNone;
  o.kitti.precision = KittiPrecision::kFloat32;
  plain["kitti-devkit"] = o;  // --align none --kitti-precision float32
  o = Pair(gt, pred);
  o.alignment = Alignment::kSim3;
  o.kitti.aligned = true;
  plain["kitti-odom-eval-7dof"] = o;          // --align sim3 --kitti-align yes
  plain["sfmlearner-ate5"] = Pair(gt, pred);  // --window 5 (the default)
  o = Pair(gt, pred);
  o.alignment = Alignment::kNone;
  plain["evo-ape"] = o;
  o.alignment = Alignment::kSe3;
  plain["evo-ape-se3"] = o;
  o.alignment = Alignment::kSim3;
  plain["evo-ape-sim3"] = o;
  o = Pair(gt, pred);
  o.alignment = Alignment::kSe3;
  o.association = AssociationMethod::kTumGreedy;
  o.max_time_diff_s = 0.02;
  plain["tum-rgbd-ate"] = o;
  ASSERT_EQ(plain.size(), PosePresets().size());

  for (const PosePreset& preset : PosePresets()) {
    SCOPED_TRACE(preset.name);
    ASSERT_EQ(plain.count(preset.name), 1u);
    PoseEvalOptions with_preset = Pair(gt, pred);
    with_preset.kitti.step_frames = 1;  // a preset resets every setting, this one included
    ApplyPosePreset(preset.name, &with_preset);
    EXPECT_EQ(with_preset.preset, preset.name);
    const PoseReport a = EvaluatePose(with_preset);
    const PoseReport b = EvaluatePose(plain[preset.name]);
    EXPECT_EQ(WithoutPreset(a), WithoutPreset(b));
    EXPECT_EQ(nlohmann::json::parse(PoseReportJson(a))["settings"]["preset"], preset.name);
    EXPECT_NE(PoseReportMarkdown(a).find("preset=" + preset.name), std::string::npos);
  }
  testing::ExpectInputError(
      [] {
        PoseEvalOptions x;
        ApplyPosePreset("kitti", &x);
      },
      "", "unknown pose preset \"kitti\" (expected one of kitti-devkit");
}

TEST(PosePresets, DevkitPresetReproducesTheOfficialFloat32Numbers) {
  if (!HaveSharedData()) GTEST_SKIP() << "no shared data at " << testing::SharedDataDir();
  PoseEvalOptions o =
      Pair(KittiGt("00"), testing::SharedDataDir() + "/trajectories/kitti_00/KITTI_00_ORB.txt");
  ApplyPosePreset("kitti-devkit", &o);
  const PoseReport r = EvaluatePose(o);
  const SequenceReport& s = r.sequences[0];
  // No alignment anywhere: APE equals its own unaligned twin and none is reported beside it.
  ASSERT_TRUE(s.ape && s.kitti);
  EXPECT_FALSE(s.ape_unaligned.has_value());
  EXPECT_FALSE(s.kitti_unaligned.has_value());
  EXPECT_DOUBLE_EQ(s.ape->transform.scale, 1.0);
  EXPECT_EQ(r.options.kitti.precision, KittiPrecision::kFloat32);
}

TEST(AlignedAndUnaligned, AreReportedSideBySide) {
  TempDir dir;
  // A prediction at twice the scale: aligned figures are small, unaligned ones are not.
  const auto gt = testing::CarTrajectory(1200, 5);
  std::vector<Pose> big = gt;
  for (auto& p : big) p.topRightCorner<3, 1>() *= 2.0;
  const std::string g = dir.Write("gt.txt", testing::KittiText(gt));
  const std::string p = dir.Write("p.txt", testing::KittiText(big));
  PoseEvalOptions o = Pair(g, p);
  ApplyPosePreset("kitti-odom-eval-7dof", &o);
  const PoseReport r = EvaluatePose(o);
  const SequenceReport& s = r.sequences[0];
  ASSERT_TRUE(s.ape && s.ape_unaligned && s.rpe && s.rpe_unaligned && s.kitti && s.kitti_unaligned);
  EXPECT_NEAR(s.ape->transform.scale, 0.5, 1e-9);
  EXPECT_LT(s.ape->translation_stats.rmse, 1e-6);
  EXPECT_LT(s.kitti->t_rel_pct, 1e-4);
  // Unaligned: the devkit on the prediction as given (every displacement twice too long).
  PoseEvalOptions none = Pair(g, p);
  none.alignment = Alignment::kNone;
  const PoseReport n = EvaluatePose(none);
  EXPECT_GT(s.kitti_unaligned->t_rel_pct, 30.0);
  EXPECT_DOUBLE_EQ(s.kitti_unaligned->t_rel_pct, n.sequences[0].kitti->t_rel_pct);
  EXPECT_DOUBLE_EQ(r.pooled_kitti_unaligned->t_rel_pct, n.pooled_kitti->t_rel_pct);
  // The unaligned APE is the APE with --align none.
  EXPECT_DOUBLE_EQ(s.ape_unaligned->translation_stats.rmse,
                   n.sequences[0].ape->translation_stats.rmse);
  EXPECT_DOUBLE_EQ(s.rpe_unaligned->translation_stats.rmse,
                   n.sequences[0].rpe->translation_stats.rmse);
  const std::string md = PoseReportMarkdown(r);
  EXPECT_NE(md.find("unaligned rmse (m)"), std::string::npos);
  EXPECT_NE(md.find("unaligned t_rel (%)"), std::string::npos);
  const nlohmann::json doc = nlohmann::json::parse(PoseReportJson(r));
  EXPECT_DOUBLE_EQ(doc["sequences"][0]["kitti_unaligned"]["t_rel_pct"].get<double>(),
                   s.kitti_unaligned->t_rel_pct);
  EXPECT_TRUE(doc["settings"]["kitti"]["aligned"].get<bool>());
}

// ---- imports ----

std::string Num(double v) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

TEST(ImportForms, EveryFormOfOneTrajectoryGivesIdenticalMetrics) {
  if (!HaveSharedData()) GTEST_SKIP() << "no shared data at " << testing::SharedDataDir();
  TempDir dir;
  const std::string gt = KittiGt("00");  // times.txt is found next to it (sequences/00)
  // ORB-SLAM2's trajectory of KITTI 00 with its 7-digit rotations made orthonormal, so that
  // every form below writes exactly the same poses (to 17 digits).
  Trajectory orb =
      ReadTrajectory(testing::SharedDataDir() + "/trajectories/kitti_00/KITTI_00_ORB.txt");
  for (Pose& p : orb.world_from_cam)
    p.topLeftCorner<3, 3>() = NearestRotation(p.topLeftCorner<3, 3>());
  const std::vector<double> times =
      ReadTimes(testing::SharedDataDir() + "/kitti/odometry/sequences/00/times.txt");
  ASSERT_EQ(times.size(), orb.size());
  // Absolute KITTI, with full precision (the file's own digits are the reference).
  std::string absolute, tum_s, tum_ns, rel_matrix, rel_quat, rel_euler;
  for (size_t i = 0; i < orb.size(); ++i) {
    const Pose& p = orb.world_from_cam[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) absolute += Num(p(r, c)) + (r == 2 && c == 3 ? "\n" : " ");
    const Eigen::Quaterniond q(NearestRotation(p.topLeftCorner<3, 3>()));
    const std::string rest = " " + Num(p(0, 3)) + " " + Num(p(1, 3)) + " " + Num(p(2, 3)) + " " +
                             Num(q.x()) + " " + Num(q.y()) + " " + Num(q.z()) + " " + Num(q.w()) +
                             "\n";
    tum_s += Num(times[i]) + rest;
    tum_ns += std::to_string(static_cast<long long>(std::llround(times[i] * 1e9))) + rest;
    if (i + 1 == orb.size()) break;
    const Pose rel = InverseRigid(orb.world_from_cam[i]) * orb.world_from_cam[i + 1];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) rel_matrix += Num(rel(r, c)) + (r == 2 && c == 3 ? "\n" : " ");
    const Eigen::Matrix3d R = NearestRotation(rel.topLeftCorner<3, 3>());
    const Eigen::Quaterniond rq(R);
    const std::string t = Num(rel(0, 3)) + " " + Num(rel(1, 3)) + " " + Num(rel(2, 3));
    rel_quat +=
        t + " " + Num(rq.x()) + " " + Num(rq.y()) + " " + Num(rq.z()) + " " + Num(rq.w()) + "\n";
    // Extrinsic "xyz" (SciPy): R = Rz(c) Ry(b) Rx(a); b = -asin(R20), a = atan2(R21, R22),
    // c = atan2(R10, R00).
    const double b = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
    const double a = std::atan2(R(2, 1), R(2, 2));
    const double c = std::atan2(R(1, 0), R(0, 0));
    rel_euler += t + " " + Num(a) + " " + Num(b) + " " + Num(c) + "\n";
  }
  struct Form {
    std::string name, file;
    PredictionImport import;
    TrajectoryFormat format = TrajectoryFormat::kAuto;
  };
  std::vector<Form> forms;
  forms.push_back({"kitti", dir.Write("abs.txt", absolute), {}, TrajectoryFormat::kAuto});
  PredictionImport im;
  im.relative = true;
  forms.push_back({"relative matrix", dir.Write("rel_matrix.txt", rel_matrix), im});
  im.relative_format.rotation = RotationForm::kQuaternion;
  forms.push_back({"relative quaternion", dir.Write("rel_quat.txt", rel_quat), im});
  im.relative_format.rotation = RotationForm::kEuler;
  forms.push_back({"relative euler xyz", dir.Write("rel_euler.txt", rel_euler), im});

  auto run = [&](const Form& f) {
    PoseEvalOptions o = Pair(gt, f.file);
    o.import = f.import;
    o.pred_format = f.format;
    return EvaluatePose(o);
  };
  const PoseReport reference = run(forms[0]);
  const SequenceReport& ref = reference.sequences[0];
  ASSERT_TRUE(ref.ape && ref.kitti && ref.snippet_ate && ref.rpe);
  // The relative forms chain the relative motions from the identity; ORB starts at the
  // identity, so the chain is the trajectory (to rounding over 4540 products).
  for (size_t k = 1; k < forms.size(); ++k) {
    SCOPED_TRACE(forms[k].name);
    const PoseReport r = run(forms[k]);
    const SequenceReport& s = r.sequences[0];
    ASSERT_TRUE(s.ape && s.kitti && s.snippet_ate && s.rpe);
    EXPECT_EQ(s.pred.poses, ref.pred.poses);
    EXPECT_NEAR(s.ape->translation_stats.rmse, ref.ape->translation_stats.rmse, 1e-9);
    EXPECT_NEAR(s.ape->rotation_stats.rmse, ref.ape->rotation_stats.rmse, 1e-9);
    EXPECT_NEAR(s.rpe->translation_stats.rmse, ref.rpe->translation_stats.rmse, 1e-12);
    EXPECT_NEAR(s.kitti->t_rel_pct, ref.kitti->t_rel_pct, 1e-9);
    EXPECT_NEAR(s.kitti->r_rel_deg_per_100m, ref.kitti->r_rel_deg_per_100m, 1e-9);
    EXPECT_NEAR(s.snippet_ate->mean, ref.snippet_ate->mean, 1e-12);
    ASSERT_EQ(s.import_notes.size(), 1u);
    EXPECT_NE(s.import_notes[0].find("chained from the identity"), std::string::npos);
  }

  // TUM in seconds and its nanosecond twin: the unit is detected, the pairs are the same.
  PoseEvalOptions seconds = Pair(gt, dir.Write("tum_s.txt", tum_s));
  PoseEvalOptions nanos = Pair(gt, dir.Write("tum_ns.txt", tum_ns));
  const PoseReport rs = EvaluatePose(seconds);
  const PoseReport rn = EvaluatePose(nanos);
  const SequenceReport& a = rs.sequences[0];
  const SequenceReport& b = rn.sequences[0];
  EXPECT_EQ(a.pred_time_unit, "s");
  EXPECT_EQ(b.pred_time_unit, "ns");
  ASSERT_EQ(b.import_notes.size(), 1u);
  EXPECT_NE(b.import_notes[0].find("stamps in ns"), std::string::npos);
  EXPECT_EQ(a.pair_frame_ids, b.pair_frame_ids);
  EXPECT_EQ(a.pair_frame_ids.size(), orb.size());
  ASSERT_TRUE(a.ape && b.ape && a.kitti && b.kitti);
  EXPECT_DOUBLE_EQ(a.ape->translation_stats.rmse, b.ape->translation_stats.rmse);
  EXPECT_NEAR(a.ape->translation_stats.rmse, ref.ape->translation_stats.rmse, 1e-6);
  EXPECT_DOUBLE_EQ(a.kitti->t_rel_pct, b.kitti->t_rel_pct);
  // Forced to seconds, the nanosecond file pairs only its first stamp (0): the detection is
  // what makes it usable.
  nanos.import.time_unit = TimeUnit::kSeconds;
  const PoseReport forced = EvaluatePose(nanos);
  EXPECT_EQ(forced.sequences[0].pred_time_unit, "s");
  EXPECT_LT(forced.sequences[0].pair_frame_ids.size(), 3u);
}

TEST(ImportForms, InterpolationAndExtrinsicAreAppliedAndRecorded) {
  TempDir dir;
  // Ground truth at 10 Hz; the estimate at 4 Hz, offset by half a frame: only interpolation
  // pairs it with the ground truth's stamps.
  const auto gt = testing::CarTrajectory(600, 3);
  Trajectory g;
  g.world_from_cam = gt;
  for (size_t i = 0; i < gt.size(); ++i) {
    g.frame_ids.push_back(static_cast<int64_t>(i));
    g.timestamps_s.push_back(0.1 * static_cast<double>(i));
  }
  Trajectory e;
  for (size_t i = 0; i + 1 < gt.size(); i += 2) {
    // Midway between frames i and i+1 (translation only: rotations change slowly).
    Pose p = gt[i];
    p.topRightCorner<3, 1>() =
        0.5 * (gt[i].topRightCorner<3, 1>() + gt[i + 1].topRightCorner<3, 1>());
    e.world_from_cam.push_back(p);
    e.timestamps_s.push_back(0.1 * static_cast<double>(i) + 0.05);
    e.frame_ids.push_back(static_cast<int64_t>(e.frame_ids.size()));
  }
  const std::string gt_path = dir.Write("gt.tum", FormatTum(g));
  const std::string est_path = dir.Write("est.tum", FormatTum(e));
  PoseEvalOptions o = Pair(gt_path, est_path);
  testing::ExpectInputError([&] { EvaluatePose(o); }, est_path, "within 0.01 s");
  o.import.interpolate = true;
  const PoseReport r = EvaluatePose(o);
  const SequenceReport& s = r.sequences[0];
  // The estimate covers 0.05 .. 59.85 s: ground-truth frames 1 .. 598 are inside.
  EXPECT_EQ(s.pair_frame_ids.size(), 598u);
  EXPECT_EQ(s.pair_frame_ids.front(), 1);
  ASSERT_TRUE(s.ape.has_value());
  EXPECT_LT(s.ape->translation_stats.rmse, 0.05);  // linear between points 0.05 s apart
  EXPECT_NE(PoseReportMarkdown(r).find("interpolated at 598 ground-truth stamps"),
            std::string::npos);
  EXPECT_NE(PoseSettingsLine(r.options).find("interpolate=linear+slerp"), std::string::npos);

  // An extrinsic: velodyne poses of the same drive, turned back into camera poses.
  Pose tr = Pose::Identity();
  tr.topLeftCorner<3, 3>() = RotationFromEuler("xyz", Eigen::Vector3d(-1.5, 0.01, -1.57));
  tr.topRightCorner<3, 1>() = Eigen::Vector3d(-0.004, -0.076, -0.27);
  Trajectory velo;
  velo.world_from_cam.reserve(gt.size());
  for (const Pose& p : gt) velo.world_from_cam.push_back(InverseRigid(tr) * p * tr);
  velo.frame_ids = g.frame_ids;
  const std::string velo_path = dir.Write("velo.txt", FormatKitti(velo));
  std::string spec;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) spec += (spec.empty() ? "" : ",") + Num(tr(r, c));
  const std::string cam_gt = dir.Write("gt.txt", FormatKitti(g));
  PoseEvalOptions x = Pair(cam_gt, velo_path);
  x.import.extrinsic = dir.Write(
                           "calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: " +
                                            [&] {
                                              std::string line;
                                              for (int r = 0; r < 3; ++r)
                                                for (int c = 0; c < 4; ++c)
                                                  line += Num(tr(r, c)) + " ";
                                              return line;
                                            }() +
                                            "\n") +
                       ":Tr";
  const PoseReport xr = EvaluatePose(x);
  ASSERT_TRUE(xr.sequences[0].ape.has_value());
  EXPECT_LT(xr.sequences[0].ape->translation_stats.max, 1e-6);
  PoseEvalOptions y = Pair(cam_gt, velo_path);
  y.import.extrinsic = spec;
  EXPECT_LT(EvaluatePose(y).sequences[0].ape->translation_stats.max, 1e-6);
  y.import.extrinsic.clear();
  y.alignment = Alignment::kNone;
  EXPECT_GT(EvaluatePose(y).sequences[0].ape->translation_stats.max, 1.0);  // without: wrong
}

TEST(ImportForms, KeyframeOnlyEstimatesPairByTimeOrIndex) {
  TempDir dir;
  const auto gt = testing::CarTrajectory(900, 8);
  Trajectory g;
  g.world_from_cam = gt;
  for (size_t i = 0; i < gt.size(); ++i) {
    g.frame_ids.push_back(static_cast<int64_t>(i));
    g.timestamps_s.push_back(0.1 * static_cast<double>(i));
  }
  Trajectory keys;  // every third frame, the poses exact
  for (size_t i = 0; i < gt.size(); i += 3) {
    keys.world_from_cam.push_back(gt[i]);
    keys.frame_ids.push_back(static_cast<int64_t>(i));
    keys.timestamps_s.push_back(g.timestamps_s[i]);
  }
  const std::string tum_gt = dir.Write("gt.tum", FormatTum(g));
  const PoseReport by_time = EvaluatePose(Pair(tum_gt, dir.Write("keys.tum", FormatTum(keys))));
  const std::string kitti_gt = dir.Write("gt.txt", FormatKitti(g));
  const PoseReport by_index =
      EvaluatePose(Pair(kitti_gt, dir.Write("keys13.txt", FormatKitti(keys, true))));
  for (const PoseReport* r : {&by_time, &by_index}) {
    const SequenceReport& s = r->sequences[0];
    EXPECT_EQ(s.pair_frame_ids.size(), 300u);
    EXPECT_EQ(s.pair_frame_ids[1], 3);
    ASSERT_TRUE(s.ape.has_value());
    EXPECT_LT(s.ape->translation_stats.max, 1e-6);
  }
  EXPECT_EQ(by_time.sequences[0].matching, "evo-nearest");
  EXPECT_EQ(by_index.sequences[0].matching, "frame-index");
  // 5-frame windows need consecutive frames: all skipped, and counted.
  ASSERT_TRUE(by_index.sequences[0].snippet_ate.has_value());
  EXPECT_GT(by_index.sequences[0].snippet_ate->skipped, 0u);
}

// ---- batch ----

TEST(BatchRuns, MeanAndSampleStdByHand) {
  BatchCell c;
  c.values = {1.0, 2.0, 4.0, std::nan("")};
  SummarizeRuns(&c);
  EXPECT_EQ(c.runs, 3u);
  EXPECT_DOUBLE_EQ(c.mean, 7.0 / 3.0);
  // ((4/3)^2 + (1/3)^2 + (5/3)^2) / (3 - 1) = 42/18 = 7/3
  EXPECT_DOUBLE_EQ(c.std, std::sqrt(7.0 / 3.0));
  BatchCell one;
  one.values = {0.5};
  SummarizeRuns(&one);
  EXPECT_DOUBLE_EQ(one.mean, 0.5);
  EXPECT_TRUE(std::isnan(one.std));
}

// 2 methods x 2 sequences x 3 runs from the real files of ../shared/data, with small
// per-run perturbations; every mean and std is checked against the single evaluations.
class BatchOnRealFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveSharedData()) GTEST_SKIP() << "no shared data at " << testing::SharedDataDir();
    const std::string example =
        testing::SharedDataDir() + "/trajectories/kitti_odom_eval_examples/example_0";
    for (const std::string seq : {"09", "10"}) {
      const Trajectory gt = ReadTrajectory(KittiGt(seq));
      const Trajectory ex = ReadTrajectory(example + "/" + seq + ".txt");
      for (int run = 1; run <= 3; ++run) {
        std::mt19937 rng(static_cast<unsigned>(run * 100 + std::stoi(seq)));
        std::normal_distribution<double> noise(0.0, 0.02 * run);
        Trajectory g = gt;
        Trajectory e = ex;
        Eigen::Vector3d drift = Eigen::Vector3d::Zero();
        for (auto& p : g.world_from_cam) {
          drift += Eigen::Vector3d(noise(rng), 0.0, noise(rng));
          p.topRightCorner<3, 1>() += drift;
        }
        for (auto& p : e.world_from_cam) p.topRightCorner<3, 1>() *= 1.0 + 0.01 * run;
        dir_.Write("noisy_gt/" + std::to_string(run) + "/" + seq + ".txt", FormatKitti(g));
        dir_.Write("example/run" + std::to_string(run) + "_" + seq + ".txt", FormatKitti(e, true));
      }
    }
    manifest_ = {{"ground_truth", KittiGt("{seq}")},
                 {"sequences", {"09", "10"}},
                 {"runs", {"1", "2", "3"}},
                 {"methods",
                  {{{"name", "noisy_gt"}, {"pattern", "noisy_gt/{run}/{seq}.txt"}},
                   {{"name", "example_0"},
                    {"pattern", "example/run{run}_{seq}.txt"},
                    {"format", "kitti13"}}}}};
  }

  TempDir dir_;
  nlohmann::json manifest_;
};

TEST_F(BatchOnRealFiles, MeansAndStdsAreThoseOfTheSingleEvaluations) {
  const std::string path = dir_.Write("m.json", manifest_.dump());
  const Manifest m = ReadManifestJson(path);
  EXPECT_EQ(m.methods[0].pattern, dir_.File("noisy_gt/{run}/{seq}.txt"));  // relative to m.json
  PoseEvalOptions settings;
  ApplyPosePreset("kitti-devkit", &settings);
  const BatchResult r = RunBatch(m, settings);
  ASSERT_EQ(r.reports.size(), 2u);
  ASSERT_EQ(r.reports[0].size(), 3u);
  size_t checked = 0;
  for (const auto& [method, pattern] : std::vector<std::pair<std::string, std::string>>{
           {"noisy_gt", "noisy_gt/{run}/{seq}.txt"}, {"example_0", "example/run{run}_{seq}.txt"}}) {
    for (const std::string seq : {"09", "10"}) {
      // By hand: each run alone, then the mean and the sample std of the three.
      std::vector<double> ate, t_rel;
      for (const std::string run : {"1", "2", "3"}) {
        PoseEvalOptions one = settings;
        one.gt_path = KittiGt(seq);
        one.pred_path = dir_.File(ExpandPattern(pattern, seq, run));
        const PoseReport single = EvaluatePose(one);
        ate.push_back(single.sequences[0].snippet_ate->mean);
        t_rel.push_back(single.sequences[0].kitti->t_rel_pct);
      }
      for (const auto& [metric, values] : std::vector<std::pair<std::string, std::vector<double>>>{
               {"snippet_ate", ate}, {"t_rel_pct", t_rel}}) {
        SCOPED_TRACE(method + " " + seq + " " + metric);
        const double mean = (values[0] + values[1] + values[2]) / 3.0;
        const double var =
            ((values[0] - mean) * (values[0] - mean) + (values[1] - mean) * (values[1] - mean) +
             (values[2] - mean) * (values[2] - mean)) /
            2.0;
        const BatchCell* c = r.Find(method, seq, metric);
        ASSERT_NE(c, nullptr);
        EXPECT_EQ(c->values, values);
        EXPECT_NEAR(c->mean, mean, 1e-12 * std::abs(mean));
        EXPECT_NEAR(c->std, std::sqrt(var), 1e-9 * std::sqrt(var) + 1e-15);
        EXPECT_GT(c->std, 0.0);  // the perturbations differ per run
        ++checked;
      }
    }
    // Pooled devkit figures: per run over both sequences' segments, then over runs.
    const BatchCell* pooled = r.Find(method, kPooled, "t_rel_pct");
    ASSERT_NE(pooled, nullptr);
    for (size_t run = 0; run < 3; ++run) {
      PoseEvalOptions both = settings;
      for (const std::string seq : {"09", "10"}) {
        both.inputs.push_back({seq, KittiGt(seq),
                               dir_.File(ExpandPattern(pattern, seq, std::to_string(run + 1))),
                               ""});
      }
      EXPECT_DOUBLE_EQ(pooled->values[run], EvaluatePose(both).pooled_kitti->t_rel_pct);
    }
  }
  EXPECT_EQ(checked, 8u);
  // The noisier the run, the worse: the noisy ground truth's ATE grows with the run number.
  const BatchCell* noisy = r.Find("noisy_gt", "09", "snippet_ate");
  EXPECT_LT(noisy->values[0], noisy->values[2]);

  // Exports carry the same numbers and the settings.
  const std::string md = BatchMarkdown(r);
  EXPECT_NE(md.find("preset=kitti-devkit"), std::string::npos);
  EXPECT_NE(md.find("## Sequence 09"), std::string::npos);
  EXPECT_NE(md.find("## All sequences"), std::string::npos);
  const nlohmann::json doc = nlohmann::json::parse(BatchJson(r));
  EXPECT_EQ(doc["schema"], "idvo.pose_batch");
  EXPECT_EQ(doc["settings"]["preset"], "kitti-devkit");
  EXPECT_EQ(doc["std_ddof"], 1);
  bool found = false;
  for (const auto& cell : doc["cells"]) {
    if (cell["method"] == "example_0" && cell["sequence"] == "10" &&
        cell["metric"] == "t_rel_pct") {
      EXPECT_DOUBLE_EQ(cell["mean"].get<double>(), r.Find("example_0", "10", "t_rel_pct")->mean);
      found = true;
    }
  }
  EXPECT_TRUE(found);
  const std::string csv = BatchCsv(r);
  EXPECT_EQ(csv.rfind("# idvo ", 0), 0u);
  EXPECT_NE(csv.find("\nmethod,sequence,metric,runs,mean,std,values\n"), std::string::npos);
  EXPECT_NE(csv.find("\nexample_0,pooled,t_rel_pct,3,"), std::string::npos);
}

TEST_F(BatchOnRealFiles, LatexTableIsWellFormedWithTheBestInBold) {
  nlohmann::json m = manifest_;
  m["methods"][0]["name"] = "noisy_gt & more_50%";  // LaTeX's special characters, escaped
  const std::string path = dir_.Write("m.json", m.dump());
  PoseEvalOptions settings;
  ApplyPosePreset("kitti-devkit", &settings);
  const BatchResult r = RunBatch(ReadManifestJson(path), settings);
  const std::string tex = BatchLatex(r, {"snippet_ate", "t_rel_pct"});
  EXPECT_NE(tex.find("\\begin{tabular}{l|cc|cc|cc}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\end{tabular}"), std::string::npos);
  EXPECT_NE(tex.find("noisy\\_gt \\& more\\_50\\%"), std::string::npos) << tex;
  // Every row has 1 + 6 cells; exactly one bold value per column (no ties here).
  size_t rows = 0, bold = 0;
  for (size_t at = tex.find("\\hline\n", tex.find("\\\\\n"));
       (at = tex.find("\n", at)) != std::string::npos;) {
    const size_t end = tex.find("\n", at + 1);
    if (end == std::string::npos) break;
    const std::string line = tex.substr(at + 1, end - at - 1);
    at = end - 1;
    if (line.find("$\\pm$") == std::string::npos) {
      at = end;
      continue;
    }
    ++rows;
    size_t amps = 0;
    for (size_t i = 0; i + 1 < line.size(); ++i)
      amps += line[i] == '&' && (i == 0 || line[i - 1] != '\\');
    EXPECT_EQ(amps, 6u) << line;
    for (size_t i = line.find("\\textbf{"); i != std::string::npos;
         i = line.find("\\textbf{", i + 1))
      ++bold;
    at = end;
  }
  EXPECT_EQ(rows, 2u);
  EXPECT_EQ(bold, 6u);
  EXPECT_NE(tex.find("% idvo: idvo "), std::string::npos);
  testing::ExpectInputError([&] { BatchLatex(r, {"ate"}); }, "", "unknown metric \"ate\"");
}

TEST_F(BatchOnRealFiles, LatexTableCompilesWhenTexIsInstalled) {
  if (std::system("command -v pdflatex > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "pdflatex not installed: the table is checked textually only";
  }
  PoseEvalOptions settings;
  ApplyPosePreset("kitti-devkit", &settings);
  const BatchResult r =
      RunBatch(ReadManifestJson(dir_.Write("m.json", manifest_.dump())), settings);
  const std::string tex = BatchLatex(r, {"snippet_ate", "t_rel_pct", "r_rel_deg_per_100m"});
  dir_.Write("table.tex", tex);
  dir_.Write("doc.tex",
             "\\documentclass{article}\n\\begin{document}\n\\input{table.tex}\n\\end{document}\n");
  const std::string command = "cd '" + dir_.path() +
                              "' && pdflatex -interaction=nonstopmode -halt-on-error doc.tex "
                              "> latex.log 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << testing::ReadAll(dir_.File("latex.log"));
  EXPECT_TRUE(fs::exists(dir_.File("doc.pdf")));
}

TEST_F(BatchOnRealFiles, AMethodMayBringItsOwnImportSettings) {
  // The noisy ground truth of each run once more, as relative motions with quaternions.
  for (const std::string seq : {"09", "10"}) {
    for (int run = 1; run <= 3; ++run) {
      const std::string name = std::to_string(run) + "/" + seq + ".txt";
      // Its absolute twin: orthonormal rotations, and chained from the identity as the
      // relative file will be (the noise moved the first pose off the origin).
      Trajectory t = ReadTrajectory(dir_.File("noisy_gt/" + name));
      for (Pose& p : t.world_from_cam)
        p.topLeftCorner<3, 3>() = NearestRotation(p.topLeftCorner<3, 3>());
      const Pose first_inv = InverseRigid(t.world_from_cam.front());
      for (Pose& p : t.world_from_cam) p = first_inv * p;
      std::string rel;
      for (size_t i = 0; i + 1 < t.size(); ++i) {
        const Pose m = InverseRigid(t.world_from_cam[i]) * t.world_from_cam[i + 1];
        const Eigen::Quaterniond q(NearestRotation(m.topLeftCorner<3, 3>()));
        rel += Num(m(0, 3)) + "," + Num(m(1, 3)) + "," + Num(m(2, 3)) + "," + Num(q.w()) + "," +
               Num(q.x()) + "," + Num(q.y()) + "," + Num(q.z()) + "\n";
      }
      dir_.Write("absolute/" + name, FormatKitti(t));
      dir_.Write("relative/" + name, rel);
    }
  }
  nlohmann::json m = manifest_;
  m["methods"] = {{{"name", "absolute"}, {"pattern", "absolute/{run}/{seq}.txt"}},
                  {{"name", "relative"},
                   {"pattern", "relative/{run}/{seq}.txt"},
                   {"relative", "quaternion"},
                   {"quaternion_order", "wxyz"}}};
  PoseEvalOptions settings;
  ApplyPosePreset("kitti-devkit", &settings);
  const BatchResult r = RunBatch(ReadManifestJson(dir_.Write("m.json", m.dump())), settings);
  ASSERT_TRUE(r.manifest.methods[1].import.has_value());
  EXPECT_FALSE(r.manifest.methods[0].import.has_value());
  size_t compared = 0;
  for (const BatchCell& c : r.cells) {
    if (c.method != "absolute") continue;
    const BatchCell* twin = r.Find("relative", c.sequence, c.metric);
    ASSERT_NE(twin, nullptr) << c.sequence << " " << c.metric;
    for (size_t k = 0; k < c.values.size(); ++k) {
      EXPECT_NEAR(twin->values[k], c.values[k], 1e-7 * std::max(1.0, std::abs(c.values[k])))
          << c.sequence << " " << c.metric;
    }
    ++compared;
  }
  EXPECT_GE(compared, 12u);
  EXPECT_NE(BatchMarkdown(r).find("relative read with its own import settings:"),
            std::string::npos);
  const nlohmann::json doc = nlohmann::json::parse(BatchJson(r));
  EXPECT_TRUE(doc["manifest"]["methods"][0]["import"]["relative"].is_null());
  EXPECT_FALSE(doc["manifest"]["methods"][1]["import"]["relative"].is_null());
  // An extrinsic file is found beside the manifest, like the patterns; 12 numbers stay as given.
  nlohmann::json x = m;
  x["methods"][0]["extrinsic"] = "calib/00.txt:Tr";
  x["methods"][1]["extrinsic"] = "1,0,0,0,0,1,0,0,0,0,1,0";
  const Manifest read = ReadManifestJson(dir_.Write("x.json", x.dump()));
  EXPECT_EQ(read.methods[0].import->extrinsic, dir_.File("calib/00.txt") + ":Tr");
  EXPECT_EQ(read.methods[1].import->extrinsic, "1,0,0,0,0,1,0,0,0,0,1,0");
  // A bad import key names the method.
  m["methods"][1]["quaternion_order"] = "zyxw";
  const std::string bad = dir_.Write("bad.json", m.dump());
  testing::ExpectInputError(
      [&] { ReadManifestJson(bad); }, bad,
      "methods[1]: unknown quaternion order \"zyxw\" (expected xyzw or wxyz)");
}

TEST(BatchManifest, BadManifestsAreRefusedWithTheEntry) {
  TempDir dir;
  auto refuse = [&](const std::string& text, const std::string& part) {
    const std::string path = dir.Write("m.json", text);
    testing::ExpectInputError([&] { ReadManifestJson(path); }, path, part);
  };
  const std::string good =
      R"({"ground_truth": "poses/{seq}.txt", "sequences": ["09"], "methods": [{"name": "a", "pattern": "a/{seq}.txt"}]})";
  EXPECT_NO_THROW(ReadManifestJson(dir.Write("ok.json", good)));
  refuse("{\n  \"sequences\": [\"09\"],\n  oops\n}", ":3: is not valid JSON");
  refuse(
      R"({"ground_truth": "poses/x.txt", "sequences": ["09"], "methods": [{"name": "a", "pattern": "a/{seq}.txt"}]})",
      "has no {seq}");
  refuse(R"({"ground_truth": "poses/{seq}.txt", "sequence": ["09"], "methods": []})",
         "unknown key \"sequence\"");
  refuse(
      R"({"ground_truth": "poses/{seq}.txt", "sequences": ["09"], "methods": [{"name": "a", "pattern": "a/{seq}.txt"}, {"name": "a", "pattern": "b/{seq}.txt"}]})",
      "names method \"a\" twice");
  refuse(
      R"({"ground_truth": "poses/{seq}.txt", "sequences": ["09"], "methods": [{"name": "a", "pattern": "a/{run}/{seq}.txt"}]})",
      "has {run} but no runs are listed");
  refuse(
      R"({"ground_truth": "poses/{seq}.txt", "sequences": ["09"], "methods": [{"name": "a", "pattern": "a/{seq}.txt", "format": "csv"}]})",
      "methods[0].format");
  // A missing file is named with its method, sequence and run before anything is evaluated.
  const Manifest m = ReadManifestJson(dir.Write("ok.json", good));
  testing::ExpectInputError(
      [&] { RunBatch(m, PoseEvalOptions{}); }, dir.File("ok.json"),
      "method a, sequence 09: " + dir.File("poses/09.txt") + " does not exist");
}

// The one-line settings record (Markdown, CSV) is written by hand; this keeps it honest against
// the field declarations: changing any recorded setting changes the line, except the ones listed
// here, which it shows elsewhere or only together with another setting.
TEST(PoseSettings, TheSettingsLineShowsEveryRecordedSetting) {
  const std::vector<std::string> missing = testing::KeysNotRendered(
      PoseEvalOptions{}, [](const PoseEvalOptions& o) { return PoseSettingsLine(o); });
  const std::vector<std::string> elsewhere = {
      "gt_format",               // the Markdown's line per sequence names both formats
      "pred_format",             //
      "default_frame_period_s",  // ... and the time steps ("fixed-period 0.1 s")
      "rpe.pairs_from",          // shown with --delta-unit m, the only unit it applies to
      "kitti.frame_period_s",    // the devkit's fixed 0.1 s, not a setting
      "import.extrinsic_side",   // shown with an extrinsic, the only case it applies to
  };
  EXPECT_EQ(missing, elsewhere);
  // The check can fail: a rendering that shows nothing misses every recorded setting (30).
  EXPECT_GE(testing::KeysNotRendered(PoseEvalOptions{},
                                     [](const PoseEvalOptions&) { return std::string(); })
                .size(),
            25u);
}

}  // namespace
}  // namespace idvo::evaluate
