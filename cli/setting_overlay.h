#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace idvo::cli {

// Lets explicit flags refine a protocol preset. Each setting flag is registered with the
// field it sets; after parsing, the preset is applied to a copy of the parsed options and
// every setting flag the user gave is copied back over it, so `--preset kitti-devkit
// --step 1` means "the devkit, but every frame a start".
template <typename Options>
class SettingOverlay {
 public:
  using Copy = std::function<void(Options& to, const Options& from)>;

  // `field` maps an Options to the member the flag sets, e.g.
  // `[](auto& o) -> auto& { return o.window; }` (generic, so it reads a const one too).
  template <typename Field>
  CLI::Option* Add(CLI::Option* option, Field field) {
    entries_.emplace_back(option,
                          [field](Options& to, const Options& from) { field(to) = field(from); });
    return option;
  }

  // A flag that sets more than one field, or sets them as `copy` decides.
  CLI::Option* AddCopy(CLI::Option* option, Copy copy) {
    entries_.emplace_back(option, std::move(copy));
    return option;
  }

  // The preset's settings (already in `*result`) overridden by every setting flag given.
  void Apply(const Options& parsed, Options* result) const {
    for (const auto& [option, copy] : entries_) {
      if (option->count() > 0) copy(*result, parsed);
    }
  }

  // The options as run: `parsed` when no preset is named; otherwise `apply(preset, &options)`
  // (which resets the settings and sets the preset's) on a copy of `parsed`, every setting
  // flag given copied back over it, and the preset's name recorded in `preset`.
  template <typename ApplyPreset>
  Options WithPreset(const Options& parsed, const std::string& preset, ApplyPreset apply) const {
    if (preset.empty()) return parsed;
    Options effective = parsed;
    apply(preset, &effective);
    Apply(parsed, &effective);
    effective.preset = preset;
    return effective;
  }

  // A programmer's check: every option of the `groups` (the settings a preset fixes) must be
  // registered, or a preset would silently ignore it.
  void CheckCovers(const CLI::App& app, const std::vector<std::string>& groups) const {
    for (const CLI::Option* option : app.get_options()) {
      bool in_group = false;
      for (const auto& g : groups) in_group = in_group || option->get_group() == g;
      if (!in_group) continue;
      bool registered = false;
      for (const auto& entry : entries_) registered = registered || entry.first == option;
      if (!registered) {
        throw std::logic_error("setting flag " + option->get_name() +
                               " is not registered with the preset overlay");
      }
    }
  }

 private:
  std::vector<std::pair<CLI::Option*, Copy>> entries_;
};

}  // namespace idvo::cli
