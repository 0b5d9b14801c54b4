#pragma once

#include "evaluate/pose_evaluation.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// Named protocol presets for `idvo evaluate pose --preset NAME`. A preset fixes every
// setting of PoseEvalOptions (segment lengths and step, window, alignment and its options,
// association and its limits, RPE delta, precision, smoothness limits); the inputs are
// untouched. Explicit flags given with a preset refine it, and the effective settings are
// recorded with the preset's name in every output.
struct PosePreset {
  std::string name;
  std::string summary;  // one line: which tool and command it reproduces
  void (*apply)(PoseEvalOptions* options);
};

// All pose presets, in the order they are documented.
const std::vector<PosePreset>& PosePresets();

// Resets every setting of `options` to the preset's value (the defaults, then the preset's
// changes) and records the name in `options->preset`. Throws InputError listing the known
// names when `name` is not one.
void ApplyPosePreset(const std::string& name, PoseEvalOptions* options);

// One line with the tool version, the preset and every effective setting, in `key=value`
// form: printed with the Markdown tables and the CSV files so two numbers can always be told
// apart.
std::string PoseSettingsLine(const PoseEvalOptions& options);

}  // namespace idvo::evaluate
