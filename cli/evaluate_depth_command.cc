#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/handover.h"
#include "cli/leakage_check.h"
#include "cli/setting_overlay.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "evaluate/depth_evaluation.h"
#include "evaluate/depth_presets.h"
#include "report/report.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace fs = std::filesystem;

namespace {

struct Flags {
  evaluate::DepthEvalOptions options;  // as parsed
  SettingOverlay<evaluate::DepthEvalOptions> overlay;
  std::string preset;
  evaluate::DepthOutputPaths files;  // --json, --csv, --force
  std::string report, method;

  // The preset's settings refined by every setting flag given (see SettingOverlay).
  evaluate::DepthEvalOptions Effective() const {
    return overlay.WithPreset(options, preset, evaluate::ApplyDepthPreset);
  }
};

std::vector<std::string> DepthPresetList() {
  std::vector<std::string> names;
  for (const auto& preset : evaluate::DepthPresets()) names.push_back(preset.name);
  return names;
}

std::string DepthPresetNames() {
  std::string text;
  for (const auto& name : DepthPresetList()) text += (text.empty() ? "" : ", ") + name;
  return text + " (see `idvo evaluate presets`)";
}

}  // namespace

void AddEvaluateDepthCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  auto flags = std::make_shared<Flags>();
  evaluate::DepthEvalOptions& o = flags->options;
  CLI::App* cmd = evaluate->add_subcommand("depth", SummaryOf(DataEvaluateCommands(), "depth"));
  const auto in_group = [](bool settings) {
    return [settings](const std::string&, const std::string& group) {
      return (group == evaluate::kDepthSettingsGroup) == settings;
    };
  };
  AddFieldFlags(cmd, &o, &flags->overlay, in_group(false));
  cmd->add_option("--preset", flags->preset,
                  "Protocol preset fixing every setting below (explicit flags refine it): " +
                      DepthPresetNames())
      ->check(CLI::IsMember(DepthPresetList()))
      ->group("Protocol");
  AddFieldFlags(cmd, &o, &flags->overlay, in_group(true));
  // --scaling median|none|fixed:S sets the scaling and its factor: both refine a preset.
  CLI::Option* scaling =
      cmd->add_option_function<std::string>(
             "--scaling",
             [&o](const std::string& text) { evaluate::ParseDepthScaling(text, &o.metrics); },
             "median, none, or fixed:S")
          ->check(CLI::Validator(
              [](std::string& text) {
                evaluate::DepthMetricOptions parsed;
                try {
                  evaluate::ParseDepthScaling(text, &parsed);
                } catch (const InputError& e) {
                  // CLI11 names the flag itself.
                  const std::string why = e.what();
                  const std::string flag = "--scaling: ";
                  return why.rfind(flag, 0) == 0 ? why.substr(flag.size()) : why;
                }
                return std::string();
              },
              ""))
          ->default_str(evaluate::DepthScalingText(o.metrics))
          ->group(evaluate::kDepthSettingsGroup);
  flags->overlay.AddCopy(
      scaling, [](evaluate::DepthEvalOptions& to, const evaluate::DepthEvalOptions& from) {
        to.metrics.scaling = from.metrics.scaling;
        if (from.metrics.scaling == evaluate::DepthScaling::kFixed) {
          to.metrics.fixed_scale = from.metrics.fixed_scale;
        }
      });
  flags->overlay.CheckCovers(*cmd, {evaluate::kDepthSettingsGroup});
  cmd->add_option("--json", flags->files.json,
                  "Write the metrics as JSON (schemas/depth_metrics.schema.json)");
  cmd->add_option("--csv", flags->files.csv, "Write one line of metrics per image");
  cmd->add_option("--report", flags->report,
                  "Write the HTML report of this evaluation (metrics, test images, plots)");
  cmd->add_option("--method", flags->method,
                  "The method's name in the report (default: the predictions' file stem)");
  cmd->add_flag("--force", flags->files.force, "Overwrite existing outputs");
  auto leakage = std::make_shared<LeakageFlags>();
  AddLeakageFlags(cmd, leakage.get());
  cmd->callback([flags, leakage, select] {
    select([flags, leakage](std::ostream& out) {
      evaluate::DepthEvalOptions options = flags->Effective();
      options.Check();  // a wrong combination fails before --force is asked for
      options.leakage = CheckDepthLeakage(*leakage, options);
      const evaluate::DepthOutputPaths& paths = flags->files;
      evaluate::CheckDepthOutputs(paths, options);
      if (!flags->report.empty()) CheckFileOutputPath(flags->report, paths.force);
      const evaluate::DepthReport report = evaluate::EvaluateDepth(options, ReplaceIf(paths.force));
      const evaluate::DepthFiles files = evaluate::RenderDepthFiles(report, paths);
      std::string html;
      if (!flags->report.empty()) {
        // Built before anything is written, so a failure leaves no output.
        std::string method = flags->method;
        if (method.empty()) {
          method = fs::path(options.predictions).lexically_normal().stem().string();
        }
        if (method.empty()) method = "prediction";
        report::ReportInputs inputs;
        inputs.depth.push_back(
            report::DepthInputFromMemory(method, files.json, files.csv, "idvo evaluate depth"));
        report::ReportSettings settings;
        settings.title = "Depth evaluation: " + method;
        html = report::BuildReport(inputs, settings, false).html;
      }
      OutputSet written(paths.force);
      evaluate::StageDepthFiles(files, paths, &written);
      written.AddFile(flags->report, html);
      written.Commit();
      out << files.markdown;
      LogInfo("ground truth " + FormatNumber(report.seconds_ground_truth, 3) +
              " s, predictions and metrics " + FormatNumber(report.seconds_metrics, 3) + " s");
      return 0;
    });
  });
}

}  // namespace idvo::cli
