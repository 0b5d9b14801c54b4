#pragma once

// The leakage guard of `idvo evaluate pose|batch|depth`: `--train-store STORE` names the
// store a model was trained on; an evaluation on frames it holds is refused, or flagged with
// `--allow-overlap` (dataset/leakage.h).

#include <string>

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

// Whether any flag of the guard was given (its checks read a store: cli/leakage_check.h, in
// the data stages).
bool LeakageGuardGiven(const LeakageFlags& flags);

}  // namespace idvo::cli
