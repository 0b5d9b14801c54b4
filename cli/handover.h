#pragma once

// Which binary runs what. The CLI is one program in three binaries, so that a command loads
// only what it uses (start-up is part of the user's experience):
//   idvo        the evaluation of poses (common + evaluate + the CLI): starts in milliseconds
//   idvo-data   + the data stages (OpenCV, HDF5, TBB, librsvg): synth, prepare, inspect,
//               report, evaluate depth|presets, and evaluate pose|batch with --report or
//               --train-store
//   idvo-model  + LibTorch: train, infer
// A binary without a command has a stand-in of the same name and description that hands the
// command line over, unchanged (exec), to the binary next to it that has it.

#include "cli/commands.h"

#include <set>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace idvo::cli {

enum class Binary { kData, kModel };

// idvo-data / idvo-model next to the running executable, or $IDVO_DATA_BINARY /
// $IDVO_MODEL_BINARY.
std::string BinaryPath(Binary binary);
std::string ModelBinaryPath();

// glibc's tunable that makes malloc ask for transparent huge pages, and GLIBC_TUNABLES
// (`tunables`, null when unset) with it added unless it sets hugetlb itself.
inline constexpr const char* kHugePageTunable = "glibc.malloc.hugetlb=1";
std::string WithHugePageHeap(const char* tunables);

// Replaces this process by `binary` with `args` (the arguments after the program name).
// The other binary runs with glibc's huge-page heap (WithHugePageHeap) unless
// IDVO_NO_HUGE_HEAP is set. Throws InputError when the binary is missing.
[[noreturn]] void HandOver(Binary binary, const std::vector<std::string>& args);

struct HandedOverCommand {
  const char* name;
  const char* summary;  // the command's description, as in `idvo --help`
  Binary binary;
};

// The commands of idvo-data at the top level and under `evaluate`, and those of idvo-model.
const std::vector<HandedOverCommand>& DataCommands();
const std::vector<HandedOverCommand>& DataEvaluateCommands();
const std::vector<HandedOverCommand>& ModelCommandTable();

// The summary of the command `name` of a table (for the real command's registration).
const char* SummaryOf(const std::vector<HandedOverCommand>& commands, const std::string& name);

// Stand-ins on `parent` for `commands`: every argument after the name, --help included, is the
// other binary's.
void AddHandOverCommands(CLI::App* parent, const std::vector<HandedOverCommand>& commands,
                         const std::vector<std::string>& args, const CommandRunnerSlot& select);

// The config-file sections of handed-over commands ("train", "evaluate.depth"): the binary
// that runs them checks them.
using SectionPath = std::vector<std::string>;
std::set<SectionPath> HandedOverSections(bool data_built_in, bool model_built_in);

}  // namespace idvo::cli
