#pragma once

// `idvo <args>` in process, for the suites that drive the command line (they link idvo::cli).

#include "cli/cli.h"

#include <sstream>
#include <string>
#include <vector>

namespace idvo::testing {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

// With `model` empty, train and infer are handed over to the idvo-model binary (exec): only
// the model's suite, which links idvo::cli_model, may run them, giving its commands.
inline CliRun Idvo(const std::vector<std::string>& args, const cli::ModelCommands& model = {}) {
  std::ostringstream out, err;
  CliRun r;
  r.code = cli::RunCli(args, out, err, model);
  r.out = out.str();
  r.err = err.str();
  return r;
}

}  // namespace idvo::testing
