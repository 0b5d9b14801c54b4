#pragma once

#include "cli/commands.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace idvo::cli {

// How `train` and `infer` run. Loading LibTorch costs ~0.9 s and ~150 MB before main() on
// this machine, so the `idvo` binary does not link it: with no model commands given, it hands
// those two commands to `idvo-model` (installed next to it: the same CLI with the model
// linked, see cli/model_main.cc), and every other command starts in milliseconds.
struct ModelCommands {
  AddCommand add_train = nullptr;  // AddTrainCommand of idvo::cli_model
  AddCommand add_infer = nullptr;  // AddInferCommand of idvo::cli_model
};

// Runs `idvo <args...>` (args exclude the program name) and returns the exit status:
// 0 success, 1 bad input (one line on `err` naming the file, the line and what was
// expected), 2 bad command line, 3 internal error. Tables go to `out`.
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
           const ModelCommands& model = {});

// The arguments of the RunCli call running now (a command that starts copies of itself, such
// as train --nproc-per-node, passes them on).
const std::vector<std::string>& CurrentArguments();

// The `idvo-model` binary next to the running executable (or $IDVO_MODEL_BINARY).
std::string ModelBinaryPath();

}  // namespace idvo::cli
