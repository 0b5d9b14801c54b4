// `idvo train` and `idvo infer` in the `idvo` binary, which does not link LibTorch: the
// command line is handed over, unchanged, to `idvo-model` (see cli/cli.h).
#include "cli/cli.h"
#include "cli/commands.h"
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

std::string ModelBinaryPath() {
  if (const char* env = std::getenv("IDVO_MODEL_BINARY")) return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ((ec ? fs::path(".") : self.parent_path()) / "idvo-model").string();
}

namespace {

[[noreturn]] void HandOver(const std::vector<std::string>& args) {
  const std::string binary = ModelBinaryPath();
  std::error_code ec;
  if (!fs::is_regular_file(binary, ec)) {
    throw InputError(binary, 0,
                     "is missing: train and infer run in idvo-model, which is built with LibTorch "
                     "(IDVO_WITH_TORCH=ON) next to idvo");
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  ::execv(binary.c_str(), argv.data());
  throw std::runtime_error("cannot run " + binary + ": " + std::strerror(errno));
}

}  // namespace

// The commands idvo-model runs, with their descriptions in `idvo --help`.
const std::pair<const char*, const char*> kHandedOver[] = {
    {"train",
     "Train iDVO (or the sfmlearner preset) on a store of idvo prepare (idvo train "
     "--help for its flags; runs in idvo-model, which links LibTorch)"},
    {"infer",
     "Predict depth (.npy) or poses (KITTI files, SfMLearner snippets) with a "
     "checkpoint, or the mean-odometry baseline (runs in idvo-model)"}};

std::set<std::string> HandedOverCommands() {
  std::set<std::string> names;
  for (const auto& command : kHandedOver) names.insert(command.first);
  return names;
}

void AddModelHandOverCommands(CLI::App* app, const std::vector<std::string>& args,
                              const CommandRunnerSlot& select) {
  for (const auto& [name, description] : kHandedOver) {
    CLI::App* cmd = app->add_subcommand(name, description);
    cmd->prefix_command();  // every later argument, --help included, is idvo-model's
    cmd->set_help_flag();
    cmd->callback([args, select] { select([args](std::ostream&) -> int { HandOver(args); }); });
  }
}

}  // namespace idvo::cli
