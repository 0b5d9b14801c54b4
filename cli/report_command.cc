#include "cli/commands.h"
#include "cli/manifest_file.h"
#include "report/report.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace idvo::cli {

void AddReportCommand(CLI::App* app, const CommandRunnerSlot& select) {
  auto o = std::make_shared<report::ReportOptions>();
  CLI::App* cmd = app->add_subcommand(
      "report",
      "Write one self-contained HTML page with plots and tables from the outputs of idvo "
      "evaluate pose/depth and training runs, methods side by side");
  cmd->add_option("--pose", o->pose,
                  "[NAME=]FILE.json of idvo evaluate pose --json FILE --csv-dir DIR (repeat for "
                  "several methods)");
  cmd->add_option("--depth", o->depth,
                  "[NAME=]FILE.json of idvo evaluate depth --json FILE [--csv FILE] (repeatable)");
  cmd->add_option("--run", o->runs, "[NAME=]DIR of idvo train --out DIR: loss curves (repeatable)");
  auto manifest = std::make_shared<std::string>();
  cmd->add_option("--manifest", *manifest,
                  "A batch manifest (.json or .toml, as idvo evaluate batch): every method and "
                  "run evaluated with the manifest's preset, and the tables of mean +- std");
  cmd->add_option("-o,--out", o->output, "The HTML page to write")->required();
  cmd->add_option("--png-dir", o->png_dir, "Also write every plot (and depth panel) as PNG here");
  cmd->add_option("--png-scale", o->settings.png_scale, "PNG pixels per page pixel")
      ->capture_default_str();
  cmd->add_option("--title", o->settings.title, "Title of the page")->capture_default_str();
  cmd->add_option("--depth-images", o->settings.depth_images,
                  "Test images drawn per depth input (lowest, median, highest abs_rel, ...)")
      ->capture_default_str();
  cmd->add_option("--zoom", o->settings.zoom_s, "Length of the zoomed speed/yaw-rate plots, s")
      ->capture_default_str();
  cmd->add_flag("--force", o->force, "Overwrite existing outputs");
  cmd->callback([o, manifest, select] {
    select([o, manifest](std::ostream& out) {
      if (!manifest->empty()) o->manifest = ReadManifestFile(*manifest);
      return report::RunReport(*o, out);
    });
  });
}

}  // namespace idvo::cli
