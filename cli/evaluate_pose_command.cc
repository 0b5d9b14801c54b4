#include "cli/evaluate_pose_command.h"

#include "cli/commands.h"
#include "common/file_io.h"
#include "common/log.h"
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

struct PoseFlags {
  evaluate::PoseEvalOptions options;
  PoseOutputs outputs;
  std::string gt_format = "auto";
  std::string pred_format = "auto";
  std::string association = "evo";
  std::string alignment = "sim3";
  std::string delta_unit = "frames";
  std::string rpe_pairs_from = "estimate";
  std::string kitti_precision = "float64";
  std::string yaw_axis = "y";
  std::string up_axis = "y";

  evaluate::PoseEvalOptions Resolve() const {
    evaluate::PoseEvalOptions o = options;
    o.gt_format = evaluate::ParseFormatName(gt_format);
    o.pred_format = evaluate::ParseFormatName(pred_format);
    o.association = evaluate::ParseAssociationName(association);
    o.alignment = evaluate::ParseAlignmentName(alignment);
    o.rpe.unit = evaluate::ParseDeltaUnitName(delta_unit);
    o.rpe.pairs_from_reference = rpe_pairs_from == "reference";
    o.kitti.float32 = kitti_precision == "float32";
    o.smoothness.yaw_axis = yaw_axis == "x" ? 0 : yaw_axis == "y" ? 1 : 2;
    o.align.up_axis = up_axis == "x" ? 0 : up_axis == "y" ? 1 : 2;
    return o;
  }
};

}  // namespace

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
      ->check(CLI::IsMember({"auto", "kitti", "kitti13", "tum", "snippets"}))
      ->capture_default_str()
      ->group(kInputs);
  cmd->add_option("--format", flags->pred_format, "Prediction format (auto: detected from content)")
      ->check(CLI::IsMember({"auto", "kitti", "kitti13", "tum", "snippets"}))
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

  const char* kMatch = "Timestamp association (TUM files)";
  cmd->add_option("--association", flags->association,
                  "evo: nearest stamp of the longer file; tum: greedy, closest first")
      ->check(CLI::IsMember({"evo", "tum", "evo-nearest", "tum-greedy"}))
      ->capture_default_str()
      ->group(kMatch);
  cmd->add_option("--max-time-diff", o.max_time_diff_s, "Largest stamp difference for a pair, s")
      ->capture_default_str()
      ->group(kMatch);
  cmd->add_option("--time-offset", o.time_offset_s, "Added to the prediction's stamps, s")
      ->capture_default_str()
      ->group(kMatch);

  const char* kMetrics = "Metrics";
  cmd->add_option("--window", o.window, "Frames per snippet-ATE window")
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--align", flags->alignment,
                  "Alignment for APE/RPE/smoothness: none, se3, sim3, scale, or 4dof (yaw about "
                  "--up-axis + translation)")
      ->check(CLI::IsMember({"none", "se3", "sim3", "scale", "4dof"}))
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--align-first", o.align.first_n,
                  "Fit the alignment on the first N pairs only (0: all), as evo --n_to_align")
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--up-axis", flags->up_axis,
                  "The world's vertical axis for --align 4dof (KITTI: y; TUM, ENU: z)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--delta", o.rpe.delta, "RPE delta")->capture_default_str()->group(kMetrics);
  cmd->add_option("--delta-unit", flags->delta_unit, "RPE delta unit: frames or m")
      ->check(CLI::IsMember({"frames", "m"}))
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_flag("--all-pairs", o.rpe.all_pairs,
                "RPE over all pairs (i, i+delta) instead of consecutive ones")
      ->group(kMetrics);
  cmd->add_option("--rpe-pairs-from", flags->rpe_pairs_from,
                  "Path walked for --delta-unit m: estimate (evo) or reference")
      ->check(CLI::IsMember({"estimate", "reference"}))
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--lengths", o.kitti.lengths_m, "KITTI segment lengths, m")
      ->delimiter(',')
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--step", o.kitti.step_frames, "KITTI start-frame step")
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--kitti-precision", flags->kitti_precision,
                  "float64, or float32 to reproduce the official devkit's arithmetic")
      ->check(CLI::IsMember({"float32", "float64"}))
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--a-typ", o.smoothness.accel_limit_mps2,
                  "Acceleration limit for the smoothness share, m/s^2")
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--j-typ", o.smoothness.jerk_limit_mps3,
                  "Jerk limit for the smoothness share, m/s^3")
      ->capture_default_str()
      ->group(kMetrics);
  cmd->add_option("--yaw-axis", flags->yaw_axis, "Camera axis of the yaw rate (KITTI: y)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str()
      ->group(kMetrics);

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

  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      return RunEvaluatePose(flags->Resolve(), flags->outputs, out);
    });
  });
}

}  // namespace idvo::cli
