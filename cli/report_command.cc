#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/handover.h"
#include "cli/manifest_file.h"
#include "report/report.h"

#include <CLI/CLI.hpp>

#include <memory>

namespace idvo::cli {

void AddReportCommand(CLI::App* app, const CommandRunnerSlot& select) {
  auto o = std::make_shared<report::ReportOptions>();
  CLI::App* cmd = app->add_subcommand("report", SummaryOf(DataCommands(), "report"));
  AddFieldFlags(cmd, o.get());
  auto manifest = std::make_shared<std::string>();
  cmd->add_option("--manifest", *manifest,
                  "A batch manifest (.json or .toml, as idvo evaluate batch): every method and "
                  "run evaluated with the manifest's preset, and the tables of mean +- std");
  cmd->callback([o, manifest, select] {
    select([o, manifest](std::ostream& out) {
      if (!manifest->empty()) o->manifest = ReadManifestFile(*manifest);
      return report::RunReport(*o, out);
    });
  });
}

}  // namespace idvo::cli
