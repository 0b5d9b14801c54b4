#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/handover.h"
#include "common/error.h"
#include "common/json_schema.h"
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
  auto flags = std::make_shared<dataset::PrepareOptions>();
  CLI::App* cmd = app->add_subcommand("prepare", SummaryOf(DataCommands(), "prepare"));
  AddFieldFlags(cmd, flags.get());
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      const dataset::PrepareOptions& options = *flags;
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
    bool quick = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("inspect", SummaryOf(DataCommands(), "inspect"));
  cmd->add_option("file", flags->file,
                  "A store (.h5), or a prepare report (.csv) with --static-truth")
      ->required();
  cmd->add_option("--static-truth", flags->static_truth,
                  "A static_frames.txt list to score the report's decisions");
  cmd->add_flag("--quick", flags->quick,
                "Check the layout only; by default every frame and depth map is also decoded, so "
                "that a corrupted chunk is found here rather than in the middle of training");
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      if (!flags->static_truth.empty()) {
        PrintScore(dataset::ScoreStaticDecisions(flags->file, flags->static_truth), out);
        return 0;
      }
      // Everything is checked before anything is printed: a broken store prints one error line.
      const dataset::SnippetStore store(flags->file);
      std::vector<std::string> errors = dataset::ValidateStore(flags->file);
      if (errors.empty() && !flags->quick) errors = dataset::CheckStoreData(store);
      if (!errors.empty()) {
        throw InputError(
            flags->file, 0,
            "does not follow schemas/snippet_store.schema.json: " + errors.front() +
                (errors.size() > 1 ? " (and " + std::to_string(errors.size() - 1) + " more)" : ""));
      }
      size_t frames = 0;
      for (const auto& shot : store.shots()) frames += shot.size();
      std::error_code ec;
      const auto bytes = std::filesystem::file_size(flags->file, ec);
      out << "# " << flags->file << "\n\n"
          << "- format idvo.snippet_store version " << dataset::kStoreFormatVersion
          << ", written by idvo " << store.tool_version()
          << "; options: " << DumpJson(store.options()) << "\n"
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
      out << "\nValid: follows schemas/snippet_store.schema.json (layout version "
          << dataset::kStoreFormatVersion << ")"
          << (flags->quick ? "" : "; every frame and depth map decodes") << ".\n";
      return 0;
    });
  });
}

}  // namespace idvo::cli
