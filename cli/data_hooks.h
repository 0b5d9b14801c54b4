#pragma once

// The parts of `evaluate pose|batch` that need the data stages: the HTML report (librsvg) and
// the leakage guard (reads an HDF5 store). idvo::cli provides them; in the light `idvo`
// binary they are absent, and a command that needs one is handed over to idvo-data whole.

#include "evaluate/batch.h"
#include "evaluate/outputs.h"

#include <string>
#include <vector>

namespace idvo::cli {

struct LeakageFlags;

struct DataHooks {
  // The self-contained page of one pose evaluation (its rendered files).
  std::string (*pose_report_html)(const std::string& method,
                                  const evaluate::PoseFiles& files) = nullptr;
  // The page of a batch.
  std::string (*batch_report_html)(const evaluate::BatchResult& result,
                                   const evaluate::Manifest& manifest) = nullptr;
  // CheckOdometryLeakage (cli/leakage_check.h).
  std::string (*odometry_leakage)(const LeakageFlags& flags,
                                  const std::vector<std::string>& sequences) = nullptr;
};

// The hooks of the running CLI (RunCliWith sets them), or null in the light binary.
const DataHooks* ActiveDataHooks();
void SetActiveDataHooks(const DataHooks* hooks);

// The hooks, or, when this binary has none, the command line handed over to idvo-data (which
// has them): the caller only continues with hooks in hand.
const DataHooks& DataHooksOrHandOver();

}  // namespace idvo::cli
