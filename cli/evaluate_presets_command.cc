#include "cli/commands.h"
#include "cli/handover.h"
#include "evaluate/depth_presets.h"
#include "evaluate/pose_presets.h"

#include <CLI/CLI.hpp>

#include <ostream>

namespace idvo::cli {

void AddEvaluatePresetsCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  CLI::App* cmd = evaluate->add_subcommand("presets", SummaryOf(DataEvaluateCommands(), "presets"));
  cmd->callback([select] {
    select([](std::ostream& out) {
      out << "# Protocol presets\n\nEach preset fixes every setting; flags given with it refine "
             "it. The settings line is what the outputs record.\n\n## evaluate pose --preset\n\n";
      for (const auto& preset : evaluate::PosePresets()) {
        evaluate::PoseEvalOptions options;
        evaluate::ApplyPosePreset(preset.name, &options);
        out << "- **" << preset.name << "**: " << preset.summary << ".\n  `"
            << evaluate::PoseSettingsLine(options) << "`\n";
      }
      out << "\n## evaluate depth --preset\n\n";
      for (const auto& preset : evaluate::DepthPresets()) {
        evaluate::DepthEvalOptions options;
        evaluate::ApplyDepthPreset(preset.name, &options);
        out << "- **" << preset.name << "**: " << preset.summary << ".\n  `"
            << evaluate::DepthSettingsLine(options) << "`\n";
      }
      return 0;
    });
  });
}

}  // namespace idvo::cli
