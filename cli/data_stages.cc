// The data stages of the CLI (idvo::cli): their commands and the hooks evaluate pose|batch
// use for the HTML report and the leakage guard. idvo-data and idvo-model link them; the
// light `idvo` does not (cli/handover.h).
#include "cli/cli.h"
#include "cli/leakage_check.h"
#include "report/report.h"

namespace idvo::cli {
namespace {

std::string PoseReportHtml(const std::string& method, const evaluate::PoseFiles& files) {
  report::ReportInputs inputs;
  inputs.pose.push_back(
      report::PoseInputFromMemory(method, files.json, files.csv, "idvo evaluate pose"));
  report::ReportSettings settings;
  settings.title = "Pose evaluation: " + method;
  return report::BuildReport(inputs, settings, false).html;
}

std::string BatchReportHtml(const evaluate::BatchResult& result,
                            const evaluate::Manifest& manifest) {
  report::ReportSettings settings;
  settings.title = "Pose evaluation: " + std::to_string(manifest.methods.size()) + " methods x " +
                   std::to_string(manifest.sequences.size()) + " sequences";
  return report::BuildReport(report::BatchReportInputs(result), settings, false).html;
}

const DataStages& FullDataStages() {
  static const DataStages stages = [] {
    DataStages s;
    s.add_synth = &AddSynthCommand;
    s.add_prepare = &AddPrepareCommand;
    s.add_inspect = &AddInspectCommand;
    s.add_report = &AddReportCommand;
    s.add_evaluate_depth = &AddEvaluateDepthCommand;
    s.add_evaluate_presets = &AddEvaluatePresetsCommand;
    s.hooks.pose_report_html = &PoseReportHtml;
    s.hooks.batch_report_html = &BatchReportHtml;
    s.hooks.odometry_leakage = &CheckOdometryLeakage;
    return s;
  }();
  return stages;
}

}  // namespace

int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
           const ModelCommands& model) {
  return RunCliWith(args, out, err, &FullDataStages(), model);
}

}  // namespace idvo::cli
