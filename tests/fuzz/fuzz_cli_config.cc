// `--config FILE` (TOML/INI read by CLI11 for every command) through the real entry point,
// cli::RunCli, with cheap commands: `version` and `evaluate presets`. RunCli turns exceptions
// into exit codes: 0 success, 1 bad input, 2 bad command line (a bad config is one), 3 internal
// error. Exit code 3 is a bug: it is rethrown so that libFuzzer reports it.
// Each input runs one of the two commands (by the parity of its size: a one-byte mutation
// switches it), not both: building the whole command line is the target's fixed cost, and
// once per input doubles the rate (about 200 executions per second on a free core under ASan).

#include "cli/cli.h"
#include "tests/fuzz/fuzz_support.h"

#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("config.toml", data, size);
  const std::vector<std::vector<std::string>> commands = {
      {"--config", path, "version"},
      {"--config", path, "evaluate", "presets"},
  };
  const std::vector<std::string>& args = commands[size % commands.size()];
  std::ostringstream out, err;
  const int status = cli::RunCli(args, out, err);
  if (fuzz::Verbose()) std::fprintf(stderr, "  exit %d: %.300s\n", status, err.str().c_str());
  if (status == 3 || status < 0 || status > 3) {
    throw std::logic_error("RunCli exit " + std::to_string(status) + ": " + err.str());
  }
  return 0;
}
