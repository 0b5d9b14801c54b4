#pragma once

// Local workers of one data-parallel run (`idvo train --nproc-per-node N`), started the way
// torchrun starts them: each an executable with its own environment (RANK, WORLD_SIZE, ...),
// its output prefixed by its rank, SIGINT/SIGTERM passed on, the run's exit status that of the
// first worker that failed.

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace idvo {

struct WorkerCommand {
  std::vector<std::string> argv;                                 // argv[0]: the executable's path
  std::vector<std::pair<std::string, std::string>> environment;  // set on top of ours
};

struct LaunchOutcome {
  int exit_status = 0;       // 0, or the first failed worker's (128 + signal when killed)
  int first_failed = -1;     // its index, -1 when every worker succeeded
  std::string failure;       // "worker 1 exited with status 1" / "... was killed by signal 9"
  int forwarded_signal = 0;  // SIGINT/SIGTERM the launcher received and passed on (0: none)
};

// Runs every worker to its end. Each line a worker writes to stdout (stderr) is written to
// `out` (`err`) as "[rank] line". When one fails, the others have `grace_s` seconds to end
// (they notice the lost peer themselves) before SIGKILL. Throws std::runtime_error when a
// worker cannot be started.
LaunchOutcome RunWorkers(const std::vector<WorkerCommand>& workers, std::ostream& out,
                         std::ostream& err, double grace_s);

// A TCP port on 127.0.0.1 that was free a moment ago (for MASTER_PORT).
int FreeLocalPort();

}  // namespace idvo
