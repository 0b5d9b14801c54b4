#include "cli/evaluate_pose_command.h"

#include "cli/commands.h"
#include "cli/data_hooks.h"
#include "cli/field_flags.h"
#include "cli/leakage_flags.h"
#include "cli/pose_flags.h"
#include "common/file_io.h"
#include "common/log.h"
#include "evaluate/outputs.h"
#include "evaluate/pose_presets.h"
#include "evaluate/trajectory_io.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace fs = std::filesystem;

int RunEvaluatePose(const evaluate::PoseEvalOptions& options, const PoseOutputs& outputs,
                    std::ostream& out) {
  options.Check();
  // Refuse to clobber before doing any work.
  const evaluate::PoseOutputPaths& paths = outputs.files;
  evaluate::CheckPoseOutputs(paths);
  if (!outputs.report_path.empty()) CheckFileOutputPath(outputs.report_path, paths.force);
  // The report needs librsvg: idvo-data's (handed over before any work).
  const DataHooks* hooks = outputs.report_path.empty() ? nullptr : &DataHooksOrHandOver();

  const evaluate::PoseReport report = evaluate::EvaluatePose(options);
  const evaluate::PoseFiles files = evaluate::RenderPoseFiles(report, paths, hooks != nullptr);
  std::string html;
  if (hooks != nullptr) {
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
    html = hooks->pose_report_html(method, files);
  }
  OutputSet written(paths.force);
  evaluate::StagePoseFiles(files, paths, &written);
  written.AddFile(outputs.report_path, html);
  written.Commit();
  for (const std::string* path : {&paths.csv_dir, &paths.json, &outputs.report_path})
    if (!path->empty()) LogInfo("wrote " + *path);
  out << files.markdown;
  return 0;
}

namespace {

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

evaluate::PoseEvalOptions PoseFlags::Effective() const {
  return overlay.WithPreset(options, preset, evaluate::ApplyPosePreset);
}

void AddPoseFlags(CLI::App* cmd, PoseFlags* flags, PoseInputFlags inputs) {
  // The inputs first in --help, then the preset, then the settings it fixes and the import.
  AddFieldFlags(cmd, &flags->options, &flags->overlay,
                [inputs](const std::string& flag, const std::string& group) {
                  return group == evaluate::kPoseInputsGroup &&
                         (inputs == PoseInputFlags::kAll || flag == "--format" || flag == "--dt");
                });
  cmd->add_option("--preset", flags->preset,
                  "Protocol preset fixing every setting of the association and metrics groups "
                  "(explicit flags refine it): " +
                      PosePresetNames())
      ->check(CLI::IsMember(PosePresetList()))
      ->group("Protocol");
  AddFieldFlags(cmd, &flags->options, &flags->overlay,
                [](const std::string&, const std::string& group) {
                  return group != evaluate::kPoseInputsGroup;
                });
  // --relative FORM: the lines are relative motions, and how their rotation is written.
  evaluate::PredictionImport& im = flags->options.import;
  cmd->add_option_function<std::string>(
         "--relative",
         [&im](const std::string& form) {
           im.relative = true;
           im.relative_format.rotation = *EnumFromName<evaluate::RotationForm>(form);
         },
         "The prediction's lines are relative motions i -> i+1, chained from the identity: "
         "matrix (12 numbers), euler (tx ty tz + 3 angles), axis-angle (tx ty tz rx ry rz) or "
         "quaternion (tx ty tz + 4)")
      ->check(CLI::IsMember(EnumNames<evaluate::RotationForm>()))
      ->group(evaluate::kPoseImportGroup);
  // A programmer's check: a preset must not silently ignore a setting flag.
  flags->overlay.CheckCovers(*cmd, {evaluate::kPoseAssociationGroup, evaluate::kPoseMetricsGroup});
}

void AddEvaluatePoseCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  auto flags = std::make_shared<PoseFlags>();
  CLI::App* cmd = evaluate->add_subcommand(
      "pose",
      "Score predicted trajectories against ground truth: 5-frame snippet ATE (SfMLearner), "
      "APE and RPE (evo), KITTI t_rel/r_rel (devkit), velocity-curve smoothness");

  AddPoseFlags(cmd, flags.get(), PoseInputFlags::kAll);

  const char* kOutputs = "Outputs";
  cmd->add_option("--json", flags->outputs.files.json,
                  "Write the metrics as JSON (schemas/pose_metrics.schema.json)")
      ->group(kOutputs);
  cmd->add_option("--csv-dir", flags->outputs.files.csv_dir,
                  "Write per-frame and per-segment CSV files here")
      ->group(kOutputs);
  cmd->add_option("--report", flags->outputs.report_path,
                  "Write the HTML report of this evaluation (plots and tables, self-contained)")
      ->group(kOutputs);
  cmd->add_option("--method", flags->outputs.method,
                  "The method's name in the report (default: the prediction's file stem)")
      ->group(kOutputs);
  cmd->add_flag("--force", flags->outputs.files.force, "Overwrite existing outputs")
      ->group(kOutputs);

  auto leakage = std::make_shared<LeakageFlags>();
  AddLeakageFlags(cmd, leakage.get());

  cmd->callback([flags, leakage, select] {
    select([flags, leakage](std::ostream& out) {
      evaluate::PoseEvalOptions options = flags->Effective();
      options.Check();
      if (LeakageGuardGiven(*leakage)) {  // reads a store: idvo-data's
        options.leakage =
            DataHooksOrHandOver().odometry_leakage(*leakage, evaluate::SequenceNames(options));
      }
      return RunEvaluatePose(options, flags->outputs, out);
    });
  });
}

}  // namespace idvo::cli
