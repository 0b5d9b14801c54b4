#include "cli/commands.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "evaluate/depth_evaluation.h"
#include "report/report.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace fs = std::filesystem;

void AddEvaluateDepthCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  struct Flags {
    evaluate::DepthEvalOptions options;
    std::string crop = "garg";
    std::string scaling = "median";
    std::string gt_value = "velo-x";
    std::string gt_duplicates = "nearest";
    std::string json, csv, report, method;
    bool force = false;
  };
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
  cmd->add_flag(
      "--resize-disparity", o.resize_disparity,
      "Resize the disparity, then invert (monodepth2) instead of resizing depth (the protocol)");
  cmd->add_option("--gt-value", flags->gt_value,
                  "Ground-truth value: velo-x (published tables) or cam-z (monodepth2)")
      ->check(CLI::IsMember({"velo-x", "cam-z"}))
      ->capture_default_str();
  cmd->add_flag(
      "--no-matlab-offset", [&o](int64_t) { o.projection.pixel_offset = 0; },
      "Project the scans without the protocol's round(u) - 1 pixel offset");
  cmd->add_option("--gt-duplicates", flags->gt_duplicates,
                  "Several points on one pixel: nearest (the protocol) or sfmlearner (its "
                  "sub2ind code, bit-exact gt_depths.npz; differs in columns 0 and W-1 only)")
      ->check(CLI::IsMember({"nearest", "sfmlearner"}))
      ->capture_default_str();
  cmd->add_option("--gt-cache", o.gt_cache,
                  "Read the ground truth from a cache written by --export-gt");
  cmd->add_option("--export-gt", o.export_gt,
                  "Write the ground truth to this cache (.h5; also .npy if sizes agree)");
  cmd->add_option("--crop", flags->crop, "garg, eigen or none")
      ->check(CLI::IsMember({"garg", "eigen", "none"}))
      ->capture_default_str();
  cmd->add_option("--scaling", flags->scaling, "median, none, or fixed:S")->capture_default_str();
  cmd->add_option("--min-depth", o.metrics.min_depth_m, "Lower depth cap, m")
      ->capture_default_str();
  cmd->add_option("--max-depth", o.metrics.max_depth_m, "Upper depth cap, m")
      ->capture_default_str();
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
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      evaluate::DepthEvalOptions options = flags->options;
      options.metrics.crop = evaluate::ParseDepthCropName(flags->crop);
      options.projection.value = evaluate::ParseDepthValueName(flags->gt_value);
      options.projection.duplicates = evaluate::ParseDuplicatePointsName(flags->gt_duplicates);
      if (flags->scaling == "median") {
        options.metrics.scaling = evaluate::DepthScaling::kMedian;
      } else if (flags->scaling == "none") {
        options.metrics.scaling = evaluate::DepthScaling::kNone;
      } else if (flags->scaling.rfind("fixed:", 0) == 0 &&
                 TryParseDouble(flags->scaling.substr(6), &options.metrics.fixed_scale)) {
        options.metrics.scaling = evaluate::DepthScaling::kFixed;
      } else {
        throw InputError("--scaling: expected median, none or fixed:S, found \"" + flags->scaling +
                         "\"");
      }
      options.Check();  // a wrong combination fails before --force is asked for
      for (const std::string* path :
           {&flags->json, &flags->csv, &options.export_gt, &flags->report}) {
        if (!path->empty()) CheckFileOutputPath(*path, flags->force);
      }
      const evaluate::DepthReport report = evaluate::EvaluateDepth(options);
      const std::string csv = evaluate::DepthReportCsv(report);
      const std::string json =
          evaluate::DepthReportJson(report, PathRelativeToFile(flags->csv, flags->json));
      std::string html;
      if (!flags->report.empty()) {
        // Built before anything is written, so a failure leaves no output.
        std::string method = flags->method;
        if (method.empty())
          method = fs::path(options.predictions).lexically_normal().stem().string();
        if (method.empty()) method = "prediction";
        report::ReportInputs inputs;
        inputs.depth.push_back(
            report::DepthInputFromMemory(method, json, csv, "idvo evaluate depth"));
        report::ReportSettings settings;
        settings.title = "Depth evaluation: " + method;
        html = report::BuildReport(inputs, settings, false).html;
      }
      if (!flags->csv.empty()) WriteFileAtomic(flags->csv, csv);
      if (!flags->json.empty()) WriteFileAtomic(flags->json, json);
      if (!flags->report.empty()) WriteFileAtomic(flags->report, html);
      out << evaluate::DepthReportMarkdown(report);
      LogInfo("ground truth " + FormatNumber(report.seconds_ground_truth, 3) +
              " s, predictions and metrics " + FormatNumber(report.seconds_metrics, 3) + " s");
      return 0;
    });
  });
}

}  // namespace idvo::cli
