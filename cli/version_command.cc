#include "cli/commands.h"
#include "common/version.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include <ostream>

namespace idvo::cli {

void AddVersionCommand(CLI::App* app, const CommandRunnerSlot& select) {
  CLI::App* cmd = app->add_subcommand("version", "Print the version and the libraries built in");
  cmd->callback([select] {
    select([](std::ostream& out) {
      out << "idvo " << kVersion << "\n"
          << "Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
          << EIGEN_MINOR_VERSION << "\n";
      return 0;
    });
  });
}

}  // namespace idvo::cli
