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

// A probe: reads `path` with a library that can crash or loop on a corrupted file and returns
// the exit status to report (0: the file read, another value: a finding the caller names).
using ProbeBody = int (*)(const std::string& path);

// Runs `body(path)` in a child process, like RunInChild, but in a fresh one when this process
// runs more than one thread: the executable is started again (/proc/self/exe), finds its task
// in the environment (IDVO_PROBE_TASK) and runs it from the constructor that IDVO_PROBE_SERVER
// defines, before main. A fork of a threaded process copies the locks its other threads held
// (an allocator's, gloo's, LibTorch's pools), and the child can wait on one forever: under
// ASan, whose allocator has no fork handlers, the Distributed suite's probes did (issue 17). A
// fresh process holds none. A process of one thread forks (a millisecond, where a fresh start
// of an executable that links LibTorch takes half a second), and so does one whose body is not
// in the main executable (the Python module, loaded by python3: glibc's allocator is fork-safe,
// a sanitizer's is not) or whose executable cannot be started again. `kind` names the probe
// (one IDVO_PROBE_SERVER per kind, defined in the same source file as the body).
ChildOutcome RunProbe(const char* kind, ProbeBody body, const std::string& path, long limit_ms,
                      size_t extra_address_space = 0);

// Called before main by IDVO_PROBE_SERVER: when this process was started by RunProbe for `kind`,
// runs the body with the task's limits and ends the process with its status; else returns.
void ServeProbe(const char* kind, ProbeBody body);

// Defines the constructor that serves probes of `kind` with `body` (a function of this file).
#define IDVO_PROBE_SERVER(name, kind, body) \
  __attribute__((constructor)) static void name() { ::idvo::ServeProbe(kind, body); }

// How RunProbe starts its children in this process: kFreshWhenThreaded (the default, above) or
// kFork always. The fuzz targets fork: libFuzzer's RSS thread makes every target threaded, a
// fresh start of a target that links LibTorch per input would cost more than the one second an
// input may take, and their other thread only sleeps (LibTorch runs on one thread there). The
// test suites fork too (tests/test_support.cc): a test binary links everything and is slow to
// start.
enum class ProbeStart { kFreshWhenThreaded, kFork };
void SetProbeStart(ProbeStart start);

// How RunProbe ran its last child in this process: true when by starting the executable again,
// false when by a fork (for tests).
bool LastProbeWasExec();

// A child's time limit: the environment variable `variable` in milliseconds (at least 1) when
// set, else `default_ms` (IDVO_HDF5_PROBE_MS, IDVO_CHECKPOINT_PROBE_MS: scripts/fuzz.sh sets
// them below its one-second hang limit).
long ChildLimitMs(const char* variable, long default_ms);

}  // namespace idvo
