#pragma once

// The flags `idvo evaluate pose` and `idvo evaluate batch` share: the protocol settings a
// preset fixes, and how the prediction is imported. Every flag but --preset and --relative is
// derived from the field declarations of evaluate::PoseEvalOptions (cli/field_flags.h).

#include "cli/evaluate_pose_command.h"
#include "cli/setting_overlay.h"
#include "evaluate/pose_evaluation.h"

#include <string>

namespace CLI {
class App;
}

namespace idvo::cli {

struct PoseFlags {
  evaluate::PoseEvalOptions options;  // as parsed
  PoseOutputs outputs;
  std::string preset;
  SettingOverlay<evaluate::PoseEvalOptions> overlay;  // every setting flag given

  // The options as run: the preset's settings, refined by every setting flag given.
  evaluate::PoseEvalOptions Effective() const;
};

// Which input flags a command takes besides the settings and the import flags.
enum class PoseInputFlags {
  kAll,       // evaluate pose: --gt, --pred, --gt-dir, ... (group "Inputs")
  kFormatDt,  // evaluate batch (its patterns are its own): only --format and --dt
};

// --preset, --relative and every field flag of PoseEvalOptions (the inputs as `inputs` says).
void AddPoseFlags(CLI::App* cmd, PoseFlags* flags, PoseInputFlags inputs);

}  // namespace idvo::cli
