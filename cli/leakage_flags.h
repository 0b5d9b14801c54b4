#pragma once

// The leakage guard of `idvo evaluate pose|batch|depth`: `--train-store STORE` names the
// store a model was trained on; an evaluation on frames it holds is refused, or flagged with
// `--allow-overlap` (dataset/leakage.h).

#include "evaluate/depth_evaluation.h"

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace idvo::cli {

struct LeakageFlags {
  std::string train_store;  // the training store (.h5) of the evaluated model
  std::string splits;       // folder with odometry_to_raw.txt (and test_scenes_eigen.txt)
  bool allow_overlap = false;
};

void AddLeakageFlags(CLI::App* cmd, LeakageFlags* flags);

// "" when no store is given or it holds nothing evaluated. Otherwise throws InputError
// naming every overlap, or with --allow-overlap logs it and returns the line to record.
std::string CheckOdometryLeakage(const LeakageFlags& flags,
                                 const std::vector<std::string>& sequences);
// The drives of the evaluated image list (evaluate::DepthFileList) against the store.
std::string CheckDepthLeakage(const LeakageFlags& flags, const evaluate::DepthEvalOptions& options);

}  // namespace idvo::cli
