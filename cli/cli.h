#pragma once

#include "cli/commands.h"
#include "cli/data_hooks.h"
#include "cli/handover.h"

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

// What idvo::cli (the data stages: OpenCV, HDF5, TBB, librsvg) adds to the light CLI of
// idvo::cli_core: its commands, and the parts of evaluate pose|batch that need it
// (cli/data_hooks.h). Without them (the `idvo` binary) those are handed over to idvo-data
// (cli/handover.h).
struct DataStages {
  AddCommand add_synth = nullptr;
  AddCommand add_prepare = nullptr;
  AddCommand add_inspect = nullptr;
  AddCommand add_report = nullptr;
  AddCommand add_evaluate_depth = nullptr;    // under `evaluate`
  AddCommand add_evaluate_presets = nullptr;  // under `evaluate`
  DataHooks hooks;
};

// Runs `idvo <args...>` (args exclude the program name) and returns the exit status:
// 0 success, 1 bad input (one line on `err` naming the file, the line and what was
// expected), 2 bad command line, 3 internal error. Tables go to `out`. With `data` null the
// data commands are handed over to idvo-data; with `model` empty, train and infer to
// idvo-model.
int RunCliWith(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
               const DataStages* data, const ModelCommands& model = {});

// RunCliWith with every data stage (idvo::cli; idvo-data and idvo-model run this).
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
           const ModelCommands& model = {});

// The arguments of the RunCli call running now (a command that starts copies of itself, such
// as train --nproc-per-node, passes them on).
const std::vector<std::string>& CurrentArguments();

}  // namespace idvo::cli
