#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace idvo {

// How a function run in a child process ended (RunInChild).
struct ChildOutcome {
  bool ran = false;     // false when no child could be started (the caller goes on without)
  int exit_status = 0;  // the body's return value, or a sanitizer's or allocator's exit status
  int signal = 0;       // the signal that ended the child (0: it exited)
  bool timed_out = false;
  bool failed() const { return ran && (signal != 0 || exit_status != 0); }
  // "did not finish", "crashed (signal 11)" or "failed (exit status 1)".
  std::string Describe() const;
};

// Runs `body` in a forked child process, limited to `limit_ms` of wall time and, when
// `extra_address_space` is not 0, to that many bytes of address space beyond what the process
// has now. The body's return value is the child's exit status; the child exits without running
// exit handlers. For libraries that can crash or loop on a corrupted file (libhdf5, LibTorch's
// archive reader): the file is read in the child first, and a failed child makes the file an
// error instead of the command's end.
ChildOutcome RunInChild(const std::function<int()>& body, long limit_ms,
                        size_t extra_address_space = 0);

// A child's time limit: the environment variable `variable` in milliseconds (at least 1) when
// set, else `default_ms` (IDVO_HDF5_PROBE_MS, IDVO_CHECKPOINT_PROBE_MS: scripts/fuzz.sh sets
// them below its one-second hang limit).
long ChildLimitMs(const char* variable, long default_ms);

}  // namespace idvo
