#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/handover.h"
#include "common/error.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "synth/synth.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <ostream>

namespace idvo::cli {

namespace {

// --sensors cam2,cam3,velodyne,depth: which of the four the drives record.
void SetSensors(const std::string& list, synth::SynthOptions* o) {
  o->camera_02 = o->camera_03 = o->velodyne = o->depth = false;
  for (const std::string& s : SplitList(list)) {
    if (s == "cam2") {
      o->camera_02 = true;
    } else if (s == "cam3") {
      o->camera_03 = true;
    } else if (s == "velodyne") {
      o->velodyne = true;
    } else if (s == "depth") {
      o->depth = true;
    } else {
      throw InputError("--sensors: unknown sensor \"" + s +
                       "\" (expected cam2, cam3, velodyne, depth)");
    }
  }
}

}  // namespace

void AddSynthCommand(CLI::App* app, const CommandRunnerSlot& select) {
  struct Flags {
    synth::SynthOptions options;
    std::string sensors = "cam2,cam3,velodyne,depth";
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("synth", SummaryOf(DataCommands(), "synth"));
  AddFieldFlags(cmd, &flags->options);
  cmd->add_option("--sensors", flags->sensors, "Comma list of cam2, cam3, velodyne, depth")
      ->capture_default_str();
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      synth::SynthOptions options = flags->options;
      SetSensors(flags->sensors, &options);
      const synth::SynthSummary summary = synth::RunSynth(options);
      out << "| drive | test | frames | static | stops | length (m) | max speed (m/s) |\n"
          << "|---|---|---:|---:|---:|---:|---:|\n";
      for (const auto& d : summary.drives) {
        out << "| " << (d.date.empty() ? "" : d.date + "/") << d.name << " | "
            << (d.test_drive ? "yes" : "no") << " | " << d.frames << " | " << d.static_frames
            << " | " << d.stops << " | " << FormatNumber(d.length_m, 4) << " | "
            << FormatNumber(d.max_speed_mps, 3) << " |\n";
      }
      LogInfo("wrote " + options.output_dir + " in " + FormatNumber(summary.seconds, 3) + " s");
      return 0;
    });
  });
}

}  // namespace idvo::cli
