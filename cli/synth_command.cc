#include "cli/commands.h"
#include "common/error.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "synth/synth.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <ostream>

namespace idvo::cli {

void AddSynthCommand(CLI::App* app, const CommandRunnerSlot& select) {
  struct Flags {
    synth::SynthOptions options;
    std::string layout = "raw";
    std::string sensors = "cam2,cam3,velodyne,depth";
  };
  auto flags = std::make_shared<Flags>();
  synth::SynthOptions& o = flags->options;
  CLI::App* cmd = app->add_subcommand(
      "synth",
      "Generate synthetic drives in the KITTI raw or odometry layout, with exact ground truth");
  cmd->add_option("--out", o.output_dir, "Output folder (must not exist unless --force)")
      ->required();
  cmd->add_option("--layout", flags->layout,
                  "raw (<date>/<date>_drive_NNNN_sync) or odometry (sequences/NN)")
      ->check(CLI::IsMember({"raw", "odometry"}))
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Random seed: the same seed gives byte-identical output")
      ->capture_default_str();
  cmd->add_option("--drives", o.drives, "Number of drives (raw) or sequences (odometry)")
      ->capture_default_str();
  cmd->add_option("--test-drives", o.test_drives, "Raw: drives named after KITTI Eigen test scenes")
      ->capture_default_str();
  cmd->add_option("--frames", o.frames, "Frames per drive (~10 Hz)")->capture_default_str();
  cmd->add_option("--width", o.width, "Image width in pixels (intrinsics scale with it)")
      ->capture_default_str();
  cmd->add_option("--height", o.height, "Image height in pixels")->capture_default_str();
  cmd->add_option("--sensors", flags->sensors, "Comma list of cam2, cam3, velodyne, depth")
      ->capture_default_str();
  cmd->add_option("--velodyne-azimuth-step", o.velodyne_model.azimuth_step_deg,
                  "Velodyne azimuth step in degrees (0.17 = the HDL-64E S2 at 10 Hz, as KITTI)")
      ->capture_default_str();
  cmd->add_option("--velodyne-beam-step", o.velodyne_model.beam_step,
                  "Keep every N-th of the 64 beams")
      ->capture_default_str();
  cmd->add_option("--moving-cars", o.moving_cars, "Moving cars per drive")->capture_default_str();
  cmd->add_option("--noise", o.noise_sigma,
                  "Camera noise, grey levels (standard deviation; 0: none)")
      ->capture_default_str();
  cmd->add_option("--stop-interval", o.stop_interval_s,
                  "Mean driving time between stops in s (0: never stop)")
      ->capture_default_str();
  cmd->add_option("--test-frames", o.test_frames_per_drive,
                  "Frames per test drive listed in test_files_eigen.txt")
      ->capture_default_str();
  cmd->add_flag("--force", o.force, "Replace an existing output folder");
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      synth::SynthOptions options = flags->options;
      options.layout = flags->layout == "odometry" ? synth::Layout::kOdometry : synth::Layout::kRaw;
      options.camera_02 = options.camera_03 = options.velodyne = options.depth = false;
      for (const std::string& s : SplitList(flags->sensors)) {
        if (s == "cam2")
          options.camera_02 = true;
        else if (s == "cam3")
          options.camera_03 = true;
        else if (s == "velodyne")
          options.velodyne = true;
        else if (s == "depth")
          options.depth = true;
        else
          throw InputError("--sensors: unknown sensor \"" + s +
                           "\" (expected cam2, cam3, velodyne, depth)");
      }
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
