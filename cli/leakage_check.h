#pragma once

// The checks of the leakage guard (cli/leakage_flags.h): they read the training store, so
// they are part of the data stages (idvo::cli).

#include "cli/leakage_flags.h"
#include "evaluate/depth_evaluation.h"

#include <string>
#include <vector>

namespace idvo::cli {

// "" when no store is given or it holds nothing evaluated. Otherwise throws InputError
// naming every overlap, or with --allow-overlap logs it and returns the line to record.
std::string CheckOdometryLeakage(const LeakageFlags& flags,
                                 const std::vector<std::string>& sequences);
// The drives of the evaluated image list (evaluate::DepthFileList) against the store.
std::string CheckDepthLeakage(const LeakageFlags& flags, const evaluate::DepthEvalOptions& options);

}  // namespace idvo::cli
