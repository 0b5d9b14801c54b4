#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace idvo::cli {

// Runs `idvo <args...>` (args exclude the program name) and returns the exit status:
// 0 success, 1 bad input (one line on `err` naming the file, the line and what was
// expected), 2 bad command line, 3 internal error. Tables go to `out`.
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace idvo::cli
