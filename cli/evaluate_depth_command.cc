#include "cli/commands.h"
#include "cli/leakage_flags.h"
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
  evaluate::DepthEvalOptions options;
  std::string crop = "garg";
  std::string scaling = "median";
  std::string gt_value = "velo-x";
  std::string gt_duplicates = "nearest";
  bool no_matlab_offset = false;
  std::string preset;
  std::string json, csv, report, method;
  bool force = false;

  evaluate::DepthEvalOptions Resolve() const {
    evaluate::DepthEvalOptions o = options;
    o.metrics.crop = evaluate::ParseDepthCropName(crop);
    o.projection.value = evaluate::ParseDepthValueName(gt_value);
    o.projection.duplicates = evaluate::ParseDuplicatePointsName(gt_duplicates);
    o.projection.pixel_offset = no_matlab_offset ? 0 : 1;
    evaluate::ParseDepthScaling(scaling, &o.metrics);
    return o;
  }

  // The preset's settings refined by every setting flag given (see SettingOverlay).
  evaluate::DepthEvalOptions Effective(const SettingOverlay<Flags>& overlay) const {
    if (preset.empty()) return Resolve();
    Flags effective = *this;
    evaluate::ApplyDepthPreset(preset, &effective.options);
    const evaluate::DepthEvalOptions& p = effective.options;
    effective.crop = EnumName(p.metrics.crop);
    effective.gt_value = EnumName(p.projection.value);
    effective.gt_duplicates = EnumName(p.projection.duplicates);
    effective.no_matlab_offset = p.projection.pixel_offset == 0;
    effective.scaling = evaluate::DepthScalingText(p.metrics);
    overlay.Apply(*this, &effective);
    evaluate::DepthEvalOptions result = effective.Resolve();
    result.preset = preset;
    return result;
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
  CLI::App* cmd = evaluate->add_subcommand("depth",
                                           "Score any method's depth predictions on the Eigen "
                                           "split (ground truth from the Velodyne scans)");
  cmd->add_option("--data", o.data_root,
                  "KITTI raw root holding the test drives (scans, calibration, images)");
  cmd->add_option("--files", o.files, "Eigen-style list (default: <data>/test_files_eigen.txt)");
  cmd->add_option("--pred", o.predictions,
                  ".npy N x H x W float32, .h5 (dataset depth or disparity), or a PNG folder")
      ->required();
  cmd->add_flag("--disparity", o.disparity,
                "The predictions are disparities (depth = 1 / disparity)");

  // Settings: fixed by --preset, each refined by its flag when given.
  auto overlay = std::make_shared<SettingOverlay<Flags>>();
  const auto setting = [&](CLI::Option* option, auto field) { overlay->Add(option, field); };
  const char* kProtocol = "Protocol";
  cmd->add_option("--preset", flags->preset,
                  "Protocol preset fixing every setting below (explicit flags refine it): " +
                      DepthPresetNames())
      ->check(CLI::IsMember(DepthPresetList()))
      ->group(kProtocol);
  const char* kSettings = "Settings";
  setting(
      cmd->add_flag_callback(
             "--resize-disparity", [&o] { o.resize = evaluate::DepthResize::kDisparity; },
             "Resize the disparity, then invert (monodepth2) instead of resizing depth (the "
             "protocol)")
          ->group(kSettings),
      [](auto& f) -> auto& { return f.options.resize; });
  setting(
      cmd->add_option("--gt-value", flags->gt_value,
                      "Ground-truth value: velo-x (the published tables, SfMLearner and "
                      "monodepth2) or cam-z (depth along the camera axis)")
          ->check(CLI::IsMember(EnumNames<evaluate::DepthValue>()))
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.gt_value; });
  setting(
      cmd->add_flag("--no-matlab-offset", flags->no_matlab_offset,
                    "Project the scans without the protocol's round(u) - 1 pixel offset")
          ->group(kSettings),
      [](auto& f) -> auto& { return f.no_matlab_offset; });
  setting(
      cmd->add_option("--gt-duplicates", flags->gt_duplicates,
                      "Several points on one pixel: nearest (the protocol) or sfmlearner (its "
                      "sub2ind code, bit-exact gt_depths.npz; differs in columns 0 and W-1 "
                      "only)")
          ->check(CLI::IsMember(EnumNames<evaluate::DuplicatePoints>()))
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.gt_duplicates; });
  cmd->add_option("--gt-cache", o.gt_cache,
                  "Read the ground truth from a cache written by --export-gt");
  cmd->add_option("--export-gt", o.export_gt,
                  "Write the ground truth to this cache (.h5; also .npy if sizes agree)");
  setting(
      cmd->add_option("--crop", flags->crop, "garg, eigen or none")
          ->check(CLI::IsMember(EnumNames<evaluate::DepthCrop>()))
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.crop; });
  setting(
      cmd->add_option("--scaling", flags->scaling, "median, none, or fixed:S")
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.scaling; });
  setting(
      cmd->add_option("--min-depth", o.metrics.min_depth_m, "Lower depth cap, m")
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.options.metrics.min_depth_m; });
  setting(
      cmd->add_option("--max-depth", o.metrics.max_depth_m, "Upper depth cap, m")
          ->capture_default_str()
          ->group(kSettings),
      [](auto& f) -> auto& { return f.options.metrics.max_depth_m; });
  cmd->add_flag("--skip-missing", o.skip_missing,
                "Skip test images whose scan or calibration is missing (counted)");
  cmd->add_option("--json", flags->json,
                  "Write the metrics as JSON (schemas/depth_metrics.schema.json)");
  cmd->add_option("--csv", flags->csv, "Write one line of metrics per image");
  cmd->add_option("--report", flags->report,
                  "Write the HTML report of this evaluation (metrics, test images, plots)");
  cmd->add_option("--method", flags->method,
                  "The method's name in the report (default: the predictions' file stem)");
  cmd->add_flag("--force", flags->force, "Overwrite existing outputs");
  auto leakage = std::make_shared<LeakageFlags>();
  AddLeakageFlags(cmd, leakage.get());
  cmd->callback([cmd, flags, overlay, leakage, select] {
    overlay->CheckCovers(*cmd, {"Settings"});
    select([flags, overlay, leakage](std::ostream& out) {
      evaluate::DepthEvalOptions options = flags->Effective(*overlay);
      options.Check();  // a wrong combination fails before --force is asked for
      options.leakage = CheckDepthLeakage(*leakage, options);
      const evaluate::DepthOutputPaths paths{flags->json, flags->csv, flags->force};
      evaluate::CheckDepthOutputs(paths, options);
      if (!flags->report.empty()) CheckFileOutputPath(flags->report, flags->force);
      const evaluate::DepthReport report = evaluate::EvaluateDepth(options);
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
      evaluate::WriteDepthFiles(files, paths);
      if (!flags->report.empty()) WriteFileAtomic(flags->report, html);
      out << files.markdown;
      LogInfo("ground truth " + FormatNumber(report.seconds_ground_truth, 3) +
              " s, predictions and metrics " + FormatNumber(report.seconds_metrics, 3) + " s");
      return 0;
    });
  });
}

}  // namespace idvo::cli
