#pragma once

#include "evaluate/depth_evaluation.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// Named protocol presets for `idvo evaluate depth --preset NAME`: each fixes the ground-truth
// projection (value, pixel offset, duplicate points), the resize, the crop, the caps and the
// scaling. The inputs (data, list, predictions, whether they are disparities) are untouched;
// explicit flags refine a preset; the effective settings are recorded with its name.
struct DepthPreset {
  std::string name;
  std::string summary;
  void (*apply)(DepthEvalOptions* options);
};

const std::vector<DepthPreset>& DepthPresets();

// Resets every setting to the default, applies the preset and records its name. Throws
// InputError listing the known names for an unknown one.
void ApplyDepthPreset(const std::string& name, DepthEvalOptions* options);

// "median", "none" or "fixed:S"; and back (InputError on anything else).
std::string DepthScalingText(const DepthMetricOptions& metrics);
void ParseDepthScaling(const std::string& text, DepthMetricOptions* metrics);

// One line: tool version, preset and every effective setting as key=value.
std::string DepthSettingsLine(const DepthEvalOptions& options);

}  // namespace idvo::evaluate
