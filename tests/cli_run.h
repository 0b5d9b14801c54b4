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

inline CliRun Idvo(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  CliRun r;
  r.code = cli::RunCli(args, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

}  // namespace idvo::testing
