#include "cli/evaluate_pose_command.h"

#include "cli/commands.h"
#include "cli/leakage_flags.h"
#include "cli/pose_flags.h"
#include "common/file_io.h"
#include "common/log.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "evaluate/trajectory_io.h"
#include "report/report.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <map>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace fs = std::filesystem;

int RunEvaluatePose(const evaluate::PoseEvalOptions& options, const PoseOutputs& outputs,
                    std::ostream& out) {
  options.Check();
  // Refuse to clobber before doing any work.
  for (const std::string* path : {&outputs.json_path, &outputs.report_path}) {
    if (!path->empty()) CheckFileOutputPath(*path, outputs.force);
  }
  if (!outputs.csv_dir.empty()) CheckOutputPath(outputs.csv_dir, outputs.force);

  const evaluate::PoseReport report = evaluate::EvaluatePose(options);
  const std::string markdown = evaluate::PoseReportMarkdown(report);

  const std::map<std::string, std::string> csv_files = evaluate::PoseReportCsv(report);
  std::unique_ptr<StagedDirectory> csv;
  if (!outputs.csv_dir.empty()) {
    csv = std::make_unique<StagedDirectory>(outputs.csv_dir, outputs.force);
    for (const auto& [name, content] : csv_files) csv->Write(name, content);
  }
  const std::string json =
      evaluate::PoseReportJson(report, PathRelativeToFile(outputs.csv_dir, outputs.json_path));
  std::string html;
  if (!outputs.report_path.empty()) {
    // The page is built before anything is written, so a failure leaves no output.
    std::string method = outputs.method;
    if (method.empty()) {
      method = fs::path(options.pred_path.empty() ? options.pred_dir : options.pred_path)
                   .lexically_normal()
                   .filename()
                   .stem()
                   .string();
    }
    if (method.empty()) method = "prediction";
    report::ReportInputs inputs;
    inputs.pose.push_back(
        report::PoseInputFromMemory(method, json, csv_files, "idvo evaluate pose"));
    report::ReportSettings settings;
    settings.title = "Pose evaluation: " + method;
    html = report::BuildReport(inputs, settings, false).html;
  }
  if (csv) {
    csv->Commit();
    LogInfo("wrote " + outputs.csv_dir);
  }
  if (!outputs.json_path.empty()) {
    WriteFileAtomic(outputs.json_path, json);
    LogInfo("wrote " + outputs.json_path);
  }
  if (!outputs.report_path.empty()) {
    WriteFileAtomic(outputs.report_path, html);
    LogInfo("wrote " + outputs.report_path);
  }
  out << markdown;
  return 0;
}

namespace {

// Other spellings an enum's parser accepts, then its names.
std::vector<std::string> WithAliases(const std::vector<std::string>& names,
                                     std::vector<std::string> aliases) {
  aliases.insert(aliases.end(), names.begin(), names.end());
  return aliases;
}

std::vector<std::string> PosePresetList() {
  std::vector<std::string> names;
  for (const auto& preset : evaluate::PosePresets()) names.push_back(preset.name);
  return names;
}

std::string PosePresetNames() {
  std::string text;
  for (const auto& name : PosePresetList()) text += (text.empty() ? "" : ", ") + name;
  return text + " (see `idvo evaluate presets`)";
}

}  // namespace

void AddPoseSettingFlags(CLI::App* cmd, PoseFlags* flags, SettingOverlay<PoseFlags>* overlay) {
  evaluate::PoseEvalOptions& o = flags->options;
  // Fixed by --preset, each refined by its flag when given.
  const auto setting = [&](CLI::Option* option, auto field) { overlay->Add(option, field); };
  const char* kMetrics = "Metrics";
  cmd->add_option("--preset", flags->preset,
                  "Protocol preset fixing every setting below (explicit flags refine it): " +
                      PosePresetNames())
      ->check(CLI::IsMember(PosePresetList()))
      ->group("Protocol");

  const char* kMatch = "Timestamp association (TUM files)";
  setting(
      cmd->add_option("--association", flags->association,
                      "evo: nearest stamp of the longer file; tum: greedy, closest first")
          ->check(
              CLI::IsMember(WithAliases(EnumNames<evaluate::AssociationMethod>(), {"evo", "tum"})))
          ->capture_default_str()
          ->group(kMatch),
      [](auto& f) -> auto& { return f.association; });
  setting(
      cmd->add_option("--max-time-diff", o.max_time_diff_s,
                      "Largest stamp difference for a pair, s")
          ->capture_default_str()
          ->group(kMatch),
      [](auto& f) -> auto& { return f.options.max_time_diff_s; });
  setting(
      cmd->add_option("--time-offset", o.time_offset_s, "Added to the prediction's stamps, s")
          ->capture_default_str()
          ->group(kMatch),
      [](auto& f) -> auto& { return f.options.time_offset_s; });

  setting(
      cmd->add_option("--window", o.window, "Frames per snippet-ATE window")
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.window; });
  setting(
      cmd->add_option("--align", flags->alignment,
                      "Alignment for APE/RPE/smoothness: none, se3, sim3, scale, or 4dof (yaw "
                      "about --up-axis + translation); the unaligned figures are shown beside")
          ->check(CLI::IsMember(EnumNames<evaluate::Alignment>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.alignment; });
  setting(
      cmd->add_option("--align-first", o.align.first_n,
                      "Fit the alignment on the first N pairs only (0: all), as evo "
                      "--n_to_align")
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.align.first_n; });
  setting(
      cmd->add_option("--up-axis", flags->up_axis,
                      "The world's vertical axis for --align 4dof (KITTI: y; TUM, ENU: z)")
          ->check(CLI::IsMember(EnumNames<Axis>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.up_axis; });
  setting(
      cmd->add_option("--delta", o.rpe.delta, "RPE delta")->capture_default_str()->group(kMetrics),
      [](auto& f) -> auto& { return f.options.rpe.delta; });
  setting(
      cmd->add_option("--delta-unit", flags->delta_unit, "RPE delta unit: frames or m")
          ->check(CLI::IsMember(EnumNames<evaluate::DeltaUnit>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.delta_unit; });
  setting(
      cmd->add_flag("--all-pairs", o.rpe.all_pairs,
                    "RPE over all pairs (i, i+delta) instead of consecutive ones")
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.rpe.all_pairs; });
  setting(
      cmd->add_option("--rpe-pairs-from", flags->rpe_pairs_from,
                      "Path walked for --delta-unit m: estimate (evo) or reference")
          ->check(CLI::IsMember(EnumNames<evaluate::RpePath>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.rpe_pairs_from; });
  setting(
      cmd->add_option("--lengths", o.kitti.lengths_m, "KITTI segment lengths, m")
          ->delimiter(',')
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.kitti.lengths_m; });
  setting(
      cmd->add_option("--step", o.kitti.step_frames, "KITTI start-frame step")
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.kitti.step_frames; });
  setting(
      cmd->add_option("--kitti-precision", flags->kitti_precision,
                      "float64, or float32 to reproduce the official devkit's arithmetic")
          ->check(CLI::IsMember(EnumNames<evaluate::KittiPrecision>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.kitti_precision; });
  setting(
      cmd->add_option("--kitti-align", flags->kitti_align,
                      "Score the devkit segments on the estimate aligned as for the APE (yes, "
                      "as kitti-odom-eval --align) or as given (no, the devkit)")
          ->check(CLI::IsMember({"yes", "no"}))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.kitti_align; });
  setting(
      cmd->add_option("--a-typ", o.smoothness.accel_limit_mps2,
                      "Acceleration limit for the smoothness share, m/s^2")
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.smoothness.accel_limit_mps2; });
  setting(
      cmd->add_option("--j-typ", o.smoothness.jerk_limit_mps3,
                      "Jerk limit for the smoothness share, m/s^3")
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.options.smoothness.jerk_limit_mps3; });
  setting(
      cmd->add_option("--yaw-axis", flags->yaw_axis, "Camera axis of the yaw rate (KITTI: y)")
          ->check(CLI::IsMember(EnumNames<Axis>()))
          ->capture_default_str()
          ->group(kMetrics),
      [](auto& f) -> auto& { return f.yaw_axis; });
}

void AddPoseImportFlags(CLI::App* cmd, PoseFlags* flags) {
  const char* kImport = "Import (how the prediction is read)";
  evaluate::PredictionImport& im = flags->options.import;
  cmd->add_option("--relative", flags->relative,
                  "The prediction's lines are relative motions i -> i+1, chained from the "
                  "identity: matrix (12 numbers), euler (tx ty tz + 3 angles), axis-angle "
                  "(tx ty tz rx ry rz) or quaternion (tx ty tz + 4)")
      ->check(CLI::IsMember(EnumNames<evaluate::RotationForm>()))
      ->group(kImport);
  cmd->add_option("--euler-order", im.relative_format.euler_order,
                  "Euler order as SciPy's from_euler: lowercase extrinsic (xyz), uppercase "
                  "intrinsic (ZYX)")
      ->capture_default_str()
      ->group(kImport);
  cmd->add_flag("--degrees", im.relative_format.degrees, "Euler angles in degrees")->group(kImport);
  cmd->add_option("--quaternion-order", flags->quaternion_order, "xyzw (TUM, SciPy) or wxyz")
      ->check(CLI::IsMember({"xyzw", "wxyz"}))
      ->capture_default_str()
      ->group(kImport);
  cmd->add_option("--relative-direction", flags->relative_direction,
                  "i-from-next: line i is frame i+1's pose in frame i (cam_i_from_cam_i+1); "
                  "next-from-i: its inverse")
      ->check(CLI::IsMember({"i-from-next", "next-from-i"}))
      ->capture_default_str()
      ->group(kImport);
  cmd->add_option("--time-unit", flags->time_unit,
                  "Unit of the prediction's TUM stamps (auto: detected against the ground "
                  "truth's and reported)")
      ->check(CLI::IsMember(EnumNames<evaluate::TimeUnit>()))
      ->capture_default_str()
      ->group(kImport);
  cmd->add_flag("--interpolate", im.interpolate,
                "Interpolate the prediction at the ground truth's stamps (translation linear, "
                "rotation SLERP; off by default, recorded when used)")
      ->group(kImport);
  cmd->add_option("--extrinsic", im.extrinsic,
                  "A fixed transform applied to the prediction: 12 numbers (row-major 3x4) or "
                  "FILE:KEY of a KITTI calib file, e.g. calib.txt:Tr")
      ->group(kImport);
  cmd->add_option("--extrinsic-side", flags->extrinsic_side,
                  "conjugate: E P inv(E) (KITTI Tr: camera poses from LiDAR poses); right: P E "
                  "(body_from_cam); left: E P")
      ->check(CLI::IsMember(EnumNames<evaluate::ExtrinsicSide>()))
      ->capture_default_str()
      ->group(kImport);
}

void AddEvaluatePoseCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  auto flags = std::make_shared<PoseFlags>();
  evaluate::PoseEvalOptions& o = flags->options;
  CLI::App* cmd = evaluate->add_subcommand(
      "pose",
      "Score predicted trajectories against ground truth: 5-frame snippet ATE (SfMLearner), "
      "APE and RPE (evo), KITTI t_rel/r_rel (devkit), velocity-curve smoothness");

  const char* kInputs = "Inputs";
  cmd->add_option("--gt", o.gt_path,
                  "Ground-truth trajectory (KITTI 12/13 columns, TUM) or snippet folder")
      ->group(kInputs);
  cmd->add_option("--pred", o.pred_path, "Predicted trajectory, or an SfMLearner snippet folder")
      ->group(kInputs);
  cmd->add_option("--name", o.name,
                  "Sequence name in the report (default: the ground truth's file stem)")
      ->group(kInputs);
  cmd->add_option("--gt-dir", o.gt_dir,
                  "Folder of ground truths <seq>.txt (e.g. KITTI dataset/poses)")
      ->group(kInputs);
  cmd->add_option("--pred-dir", o.pred_dir,
                  "Folder of predictions <seq>.txt or snippet folders <seq>/")
      ->group(kInputs);
  cmd->add_option("--sequences", o.sequences, "Sequences to evaluate with --gt-dir, e.g. 09,10")
      ->delimiter(',')
      ->group(kInputs);
  cmd->add_option("--gt-format", flags->gt_format, "Ground-truth format")
      ->check(CLI::IsMember(EnumNames<evaluate::TrajectoryFormat>()))
      ->capture_default_str()
      ->group(kInputs);
  cmd->add_option("--format", flags->pred_format, "Prediction format (auto: detected from content)")
      ->check(CLI::IsMember(EnumNames<evaluate::TrajectoryFormat>()))
      ->capture_default_str()
      ->group(kInputs);
  cmd->add_option("--times", o.times_path,
                  "times.txt of the ground truth (default: found next to KITTI poses/)")
      ->group(kInputs);
  cmd->add_option("--times-dir", o.times_dir,
                  "Folder with <seq>/times.txt or <seq>.txt (KITTI dataset/sequences)")
      ->group(kInputs);
  cmd->add_option("--dt", o.default_frame_period_s, "Frame period in s when no times are known")
      ->capture_default_str()
      ->group(kInputs);

  auto overlay = std::make_shared<SettingOverlay<PoseFlags>>();
  AddPoseSettingFlags(cmd, flags.get(), overlay.get());
  AddPoseImportFlags(cmd, flags.get());

  const char* kOutputs = "Outputs";
  cmd->add_option("--json", flags->outputs.json_path,
                  "Write the metrics as JSON (schemas/pose_metrics.schema.json)")
      ->group(kOutputs);
  cmd->add_option("--csv-dir", flags->outputs.csv_dir,
                  "Write per-frame and per-segment CSV files here")
      ->group(kOutputs);
  cmd->add_option("--report", flags->outputs.report_path,
                  "Write the HTML report of this evaluation (plots and tables, self-contained)")
      ->group(kOutputs);
  cmd->add_option("--method", flags->outputs.method,
                  "The method's name in the report (default: the prediction's file stem)")
      ->group(kOutputs);
  cmd->add_flag("--force", flags->outputs.force, "Overwrite existing outputs")->group(kOutputs);

  auto leakage = std::make_shared<LeakageFlags>();
  AddLeakageFlags(cmd, leakage.get());

  cmd->callback([cmd, flags, overlay, leakage, select] {
    overlay->CheckCovers(*cmd, PoseSettingGroups());
    select([flags, overlay, leakage](std::ostream& out) {
      evaluate::PoseEvalOptions options = flags->Effective(*overlay);
      options.Check();
      options.leakage = CheckOdometryLeakage(*leakage, evaluate::SequenceNames(options));
      return RunEvaluatePose(options, flags->outputs, out);
    });
  });
}

}  // namespace idvo::cli
