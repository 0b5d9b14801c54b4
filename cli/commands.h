#pragma once

#include <functional>
#include <iosfwd>
#include <set>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace idvo::cli {

// Each subcommand registers itself on its parent and returns the function that runs it
// once the command line has been parsed (bound options are captured by the closure).
using CommandRunner = std::function<int(std::ostream& out)>;
using CommandRunnerSlot = std::function<void(CommandRunner)>;

// `idvo evaluate pose` and `idvo evaluate depth`
void AddEvaluatePoseCommand(CLI::App* evaluate, const CommandRunnerSlot& select);
void AddEvaluateDepthCommand(CLI::App* evaluate, const CommandRunnerSlot& select);
// `idvo evaluate batch`: N methods x M sequences x K runs
void AddEvaluateBatchCommand(CLI::App* evaluate, const CommandRunnerSlot& select);
// `idvo evaluate presets`: the protocol presets and the settings each fixes
void AddEvaluatePresetsCommand(CLI::App* evaluate, const CommandRunnerSlot& select);
// `idvo prepare` and `idvo inspect`
void AddPrepareCommand(CLI::App* app, const CommandRunnerSlot& select);
void AddInspectCommand(CLI::App* app, const CommandRunnerSlot& select);
// `idvo synth`
void AddSynthCommand(CLI::App* app, const CommandRunnerSlot& select);
using AddCommand = void (*)(CLI::App* app, const CommandRunnerSlot& select);

// `idvo train` and `idvo infer depth|pose|mean-odometry`: in idvo::cli_model (LibTorch).
void AddTrainCommand(CLI::App* app, const CommandRunnerSlot& select);
void AddInferCommand(CLI::App* app, const CommandRunnerSlot& select);
// `idvo report`
void AddReportCommand(CLI::App* app, const CommandRunnerSlot& select);
// `idvo version`
void AddVersionCommand(CLI::App* app, const CommandRunnerSlot& select);

}  // namespace idvo::cli
