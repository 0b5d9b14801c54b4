#pragma once

// What the pose and depth presets share: a table of named presets, each a function that
// sets its changes on top of the defaults.

#include "common/error.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// Finds `name` in `presets` (each with `name` and `apply`), resets the settings with `reset`,
// applies the preset and records its name in `options->preset`. Throws InputError listing the
// known names (`kind` is "pose" or "depth").
template <typename Preset, typename Options>
void ApplyNamedPreset(const std::vector<Preset>& presets, const char* kind, const std::string& name,
                      void (*reset)(Options*), Options* options) {
  std::string known;
  for (const Preset& preset : presets) {
    if (preset.name == name) {
      reset(options);
      preset.apply(options);
      options->preset = name;
      return;
    }
    known += (known.empty() ? "" : ", ") + preset.name;
  }
  throw InputError("unknown " + std::string(kind) + " preset \"" + name + "\" (expected one of " +
                   known + ")");
}

}  // namespace idvo::evaluate
