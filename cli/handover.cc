#include "cli/handover.h"

#include "cli/cli.h"
#include "common/error.h"

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <unistd.h>

namespace idvo::cli {

namespace fs = std::filesystem;

std::string BinaryPath(Binary binary) {
  const bool data = binary == Binary::kData;
  if (const char* env = std::getenv(data ? "IDVO_DATA_BINARY" : "IDVO_MODEL_BINARY")) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ((ec ? fs::path(".") : self.parent_path()) / (data ? "idvo-data" : "idvo-model")).string();
}

std::string ModelBinaryPath() { return BinaryPath(Binary::kModel); }

std::string WithHugePageHeap(const char* tunables) {
  const std::string current = tunables != nullptr ? tunables : "";
  if (current.find("glibc.malloc.hugetlb") != std::string::npos) return current;
  return current.empty() ? std::string(kHugePageTunable) : current + ":" + kHugePageTunable;
}

void HandOver(Binary binary, const std::vector<std::string>& args) {
  const std::string path = BinaryPath(binary);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path, 0,
                     binary == Binary::kData
                         ? "is missing: this command runs in idvo-data (the data stages: "
                           "OpenCV, HDF5, librsvg), built and installed next to idvo"
                         : "is missing: train and infer run in idvo-model, which is built with "
                           "LibTorch (IDVO_WITH_TORCH=ON) next to idvo");
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(path.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The data stages and the model read, resize and allocate hundreds of megabytes in blocks
  // that glibc maps afresh: on a virtual machine every first touch of a 4 KiB page is a ~10 us
  // fault, 0.9 of the 1.4 s of `evaluate depth` on the Eigen split. glibc's hugetlb tunable
  // makes malloc ask for transparent huge pages (one fault per 2 MiB where the kernel grants
  // them, THP "madvise" or "always"); tunables are read at start-up only, hence here.
  // IDVO_NO_HUGE_HEAP=1, or a hugetlb setting of the caller's own, leaves glibc as it is.
  if (std::getenv("IDVO_NO_HUGE_HEAP") == nullptr)
    ::setenv("GLIBC_TUNABLES", WithHugePageHeap(std::getenv("GLIBC_TUNABLES")).c_str(), 1);
  std::cout.flush();
  std::cerr.flush();
  ::execv(path.c_str(), argv.data());
  throw std::runtime_error("cannot run " + path + ": " + std::strerror(errno));
}

const std::vector<HandedOverCommand>& DataCommands() {
  static const std::vector<HandedOverCommand> commands = {
      {"synth",
       "Generate synthetic drives in the KITTI raw or odometry layout, with exact ground truth",
       Binary::kData},
      {"prepare",
       "KITTI raw or odometry -> shot-ordered HDF5 snippets, static frames removed by optical "
       "flow",
       Binary::kData},
      {"inspect",
       "Summarise and validate a training store, or score a prepare report against a "
       "static-frame list",
       Binary::kData},
      {"report",
       "Write one self-contained HTML page with plots and tables from the outputs of idvo "
       "evaluate pose/depth and training runs, methods side by side",
       Binary::kData}};
  return commands;
}

const std::vector<HandedOverCommand>& DataEvaluateCommands() {
  static const std::vector<HandedOverCommand> commands = {
      {"depth",
       "Score any method's depth predictions on the Eigen split (ground truth from the Velodyne "
       "scans)",
       Binary::kData},
      {"presets",
       "List the protocol presets of `evaluate pose` and `evaluate depth` with every setting "
       "each fixes",
       Binary::kData}};
  return commands;
}

const std::vector<HandedOverCommand>& ModelCommandTable() {
  static const std::vector<HandedOverCommand> commands = {
      {"train",
       "Train iDVO (or the sfmlearner preset) on a store of idvo prepare (idvo train --help for "
       "its flags; runs in idvo-model, which links LibTorch)",
       Binary::kModel},
      {"infer",
       "Predict depth (.npy) or poses (KITTI files, SfMLearner snippets) with a checkpoint, or "
       "the mean-odometry baseline (runs in idvo-model)",
       Binary::kModel}};
  return commands;
}

const char* SummaryOf(const std::vector<HandedOverCommand>& commands, const std::string& name) {
  for (const HandedOverCommand& c : commands)
    if (name == c.name) return c.summary;
  throw std::logic_error("no command " + name + " in the table");
}

void AddHandOverCommands(CLI::App* parent, const std::vector<HandedOverCommand>& commands,
                         const std::vector<std::string>& args, const CommandRunnerSlot& select) {
  for (const HandedOverCommand& command : commands) {
    CLI::App* cmd = parent->add_subcommand(command.name, command.summary);
    cmd->prefix_command();  // every later argument, --help included, is the other binary's
    cmd->set_help_flag();
    const Binary binary = command.binary;
    cmd->callback([args, select, binary] {
      select([args, binary](std::ostream&) -> int { HandOver(binary, args); });
    });
  }
}

std::set<SectionPath> HandedOverSections(bool data_built_in, bool model_built_in) {
  std::set<SectionPath> sections;
  if (!data_built_in) {
    for (const auto& c : DataCommands()) sections.insert({c.name});
    for (const auto& c : DataEvaluateCommands()) sections.insert({"evaluate", c.name});
  }
  if (!model_built_in) {
    for (const auto& c : ModelCommandTable()) sections.insert({c.name});
  }
  return sections;
}

}  // namespace idvo::cli
