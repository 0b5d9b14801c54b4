#include "cli/leakage_flags.h"

#include <CLI/CLI.hpp>

namespace idvo::cli {

void AddLeakageFlags(CLI::App* cmd, LeakageFlags* flags) {
  const char* kGroup = "Leakage guard";
  cmd->add_option("--train-store", flags->train_store,
                  "The training store (idvo prepare) of the evaluated model: evaluating on "
                  "frames it holds is refused")
      ->group(kGroup);
  cmd->add_option("--splits", flags->splits,
                  "Folder with odometry_to_raw.txt (the KITTI devkit's sequence -> raw drive "
                  "map), e.g. shared/data/kitti/splits")
      ->group(kGroup);
  cmd->add_flag("--allow-overlap", flags->allow_overlap,
                "Evaluate anyway; the overlap is recorded in every output")
      ->group(kGroup);
}

bool LeakageGuardGiven(const LeakageFlags& flags) {
  return !flags.train_store.empty() || !flags.splits.empty() || flags.allow_overlap;
}

}  // namespace idvo::cli
