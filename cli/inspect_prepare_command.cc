#include "cli/commands.h"
#include "common/error.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "dataset/prepare.h"
#include "dataset/store.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace {

void PrintScore(const dataset::PrepareSummary& s, std::ostream& out) {
  out << "\nStatic-frame decisions against the truth list: precision "
      << FormatNumber(s.precision, 4) << ", recall " << FormatNumber(s.recall, 4) << " ("
      << s.true_positives << " true positives, " << s.false_positives << " false positives, "
      << s.false_negatives << " missed)\n";
}

}  // namespace

void AddPrepareCommand(CLI::App* app, const CommandRunnerSlot& select) {
  struct Flags {
    dataset::PrepareOptions options;
    std::string method = "dis";
  };
  auto flags = std::make_shared<Flags>();
  dataset::PrepareOptions& o = flags->options;
  CLI::App* cmd = app->add_subcommand(
      "prepare",
      "KITTI raw or odometry -> shot-ordered HDF5 snippets, static frames removed by optical flow");
  cmd->add_option("--raw", o.raw_root, "KITTI raw root (<root>/<date>/<date>_drive_NNNN_sync)");
  cmd->add_option("--odometry", o.odometry_root,
                  "KITTI odometry root (<root>/sequences/NN, <root>/poses)");
  cmd->add_option("--sequences", o.sequences,
                  "Odometry sequences (default: the training split 00-08)")
      ->delimiter(',');
  cmd->add_option("--drives", o.drives, "Raw: only these drives")->delimiter(',');
  cmd->add_option("--exclude-scenes", o.exclude_scenes_file,
                  "Raw: file of drives to leave out (default: the 28 Eigen test scenes)");
  cmd->add_flag("--include-test-scenes", o.include_test_scenes,
                "Raw: keep the Eigen test scenes (not for training)");
  cmd->add_option("--cameras", o.cameras, "Colour cameras, each a monocular shot")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--out", o.output, "The HDF5 store to write")->required();
  cmd->add_option("--width", o.width, "Working width in pixels")->capture_default_str();
  cmd->add_option("--height", o.height, "Working height in pixels")->capture_default_str();
  cmd->add_option("--crop-top", o.crop_top, "Rows cut from the top of the original image")
      ->capture_default_str();
  cmd->add_option("--crop-bottom", o.crop_bottom, "Rows cut from the bottom of the original image")
      ->capture_default_str();
  cmd->add_option("--window", o.window, "Frames per snippet (3 or 5)")->capture_default_str();
  cmd->add_option("--deflate", o.deflate_level, "Deflate level of the stored frames (0-9)")
      ->capture_default_str();
  cmd->add_option("--flow", flags->method, "Optical flow: dis or farneback")
      ->check(CLI::IsMember(EnumNames<flow::FlowMethod>()))
      ->capture_default_str();
  cmd->add_option("--static-threshold", o.static_options.threshold_px,
                  "Median flow below which a frame is static, px per 416 px of image width")
      ->capture_default_str();
  cmd->add_flag(
      "--keep-static", [&o](int64_t) { o.remove_static = false; }, "Keep static frames");
  cmd->add_option("--report", o.report_csv, "Per-frame CSV (default: <out>.frames.csv)");
  cmd->add_option("--static-truth", o.static_truth,
                  "A static_frames.txt to score the decisions against");
  cmd->add_flag("--skip-bad-frames", o.skip_bad_frames,
                "Drop unreadable frames (the shot is cut there) instead of stopping");
  cmd->add_option("--batch", o.batch_frames, "Frames decoded in parallel at a time")
      ->capture_default_str();
  cmd->add_option("--splits", o.splits_dir,
                  "Splits folder (odometry_to_raw.txt, test_scenes_eigen.txt): warn about and "
                  "record the odometry sequences and Eigen test drives the store holds");
  cmd->add_option("--depth", o.depth,
                  "Ground-truth depth maps: auto (stored when the drive has proj_depth PNGs or, "
                  "raw, Velodyne scans) or none")
      ->check(CLI::IsMember({"auto", "none"}))
      ->capture_default_str();
  cmd->add_flag("--force", o.force, "Replace an existing store and report");
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      dataset::PrepareOptions options = flags->options;
      options.static_options.method = flow::ParseFlowMethodName(flags->method);
      const dataset::PrepareSummary s = dataset::RunPrepare(options);
      out << "| sources | frames in | kept | static removed | bad | in short shots | shots | "
             "snippets | frames/s |\n"
          << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
          << "| " << s.sources << " | " << s.frames_in << " | " << s.frames_kept << " | "
          << s.static_removed << " | " << s.bad_frames << " | " << s.short_shot_frames << " | "
          << s.shots << " | " << s.snippets << " | "
          << FormatNumber(static_cast<double>(s.frames_in) / std::max(s.seconds, 1e-9), 4)
          << " |\n";
      if (s.scored) PrintScore(s, out);
      LogInfo("wrote " + options.output + " in " + FormatNumber(s.seconds, 3) + " s");
      return 0;
    });
  });
}

void AddInspectCommand(CLI::App* app, const CommandRunnerSlot& select) {
  struct Flags {
    std::string file;
    std::string static_truth;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("inspect",
                                      "Summarise and validate a training store, or score a prepare "
                                      "report against a static-frame list");
  cmd->add_option("file", flags->file,
                  "A store (.h5), or a prepare report (.csv) with --static-truth")
      ->required();
  cmd->add_option("--static-truth", flags->static_truth,
                  "A static_frames.txt list to score the report's decisions");
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      if (!flags->static_truth.empty()) {
        PrintScore(dataset::ScoreStaticDecisions(flags->file, flags->static_truth), out);
        return 0;
      }
      const dataset::SnippetStore store(flags->file);
      size_t frames = 0;
      for (const auto& shot : store.shots()) frames += shot.size();
      std::error_code ec;
      const auto bytes = std::filesystem::file_size(flags->file, ec);
      out << "# " << flags->file << "\n\n"
          << "- format idvo.snippet_store version " << dataset::kStoreFormatVersion
          << ", written by idvo " << store.tool_version() << "; options: " << store.options().dump()
          << "\n"
          << "- frames " << store.width() << "x" << store.height() << " RGB, window "
          << store.window() << "\n"
          << "- " << store.shots().size() << " shots, " << frames << " frames, "
          << store.snippets().size() << " snippets, "
          << FormatNumber(static_cast<double>(bytes) / 1e6, 4) << " MB ("
          << FormatNumber(frames ? static_cast<double>(bytes) / frames / 1e3 : 0.0, 4)
          << " kB per frame)\n\n"
          << "| shot | source | drive | camera | frames | first | last | poses "
             "|\n|---|---|---|---:|---:|---:|---:|---|\n";
      for (const auto& shot : store.shots()) {
        out << "| " << shot.name << " | " << shot.meta.kind << " | "
            << (shot.meta.date.empty() ? "" : shot.meta.date + "/") << shot.meta.drive << " | "
            << shot.meta.camera << " | " << shot.size() << " | " << shot.frame_ids.front() << " | "
            << shot.frame_ids.back() << " | " << (shot.poses.empty() ? "no" : "yes") << " |\n";
      }
      const std::vector<std::string> errors = dataset::ValidateStore(flags->file);
      if (!errors.empty()) {
        throw InputError(
            flags->file, 0,
            "does not follow schemas/snippet_store.schema.json: " + errors.front() +
                (errors.size() > 1 ? " (and " + std::to_string(errors.size() - 1) + " more)" : ""));
      }
      out << "\nValid: follows schemas/snippet_store.schema.json (layout version "
          << dataset::kStoreFormatVersion << ").\n";
      return 0;
    });
  });
}

}  // namespace idvo::cli
