#include "common/child_process.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <link.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace idvo {

std::string ChildOutcome::Describe() const {
  if (timed_out) return "did not finish";
  if (signal != 0) return "crashed (signal " + std::to_string(signal) + ")";
  return "failed (exit status " + std::to_string(exit_status) + ")";
}

namespace {

void LimitAddressSpace(size_t extra) {
  long pages = 0;
  if (std::FILE* statm = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(statm, "%ld", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  if (pages <= 0) return;
  rlimit limit{};
  limit.rlim_cur = limit.rlim_max =
      static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + extra;
  ::setrlimit(RLIMIT_AS, &limit);
}

// Sets the child's own wall-time limit (SIGALRM ends it) and address-space limit.
void LimitChild(long limit_ms, size_t extra_address_space) {
  itimerval limit{};
  limit.it_value.tv_sec = limit_ms / 1000;
  limit.it_value.tv_usec = (limit_ms % 1000) * 1000;
  ::signal(SIGALRM, SIG_DFL);
  ::setitimer(ITIMER_REAL, &limit, nullptr);
  if (extra_address_space != 0) LimitAddressSpace(extra_address_space);
}

ChildOutcome OutcomeOf(int status) {
  ChildOutcome outcome;
  outcome.ran = true;
  if (WIFSIGNALED(status)) {
    outcome.signal = WTERMSIG(status);
    outcome.timed_out = outcome.signal == SIGALRM;
  } else if (WIFEXITED(status)) {
    outcome.exit_status = WEXITSTATUS(status);
  }
  return outcome;
}

constexpr char kTaskVariable[] = "IDVO_PROBE_TASK";
// A started executable gets this long beyond the probe's own limit to load its libraries and
// reach ServeProbe (LibTorch's take a second or two; under a sanitizer more).
constexpr long kStartAllowanceMs = 60000;

std::atomic<bool> last_probe_exec{false};
std::atomic<ProbeStart> probe_start{ProbeStart::kFreshWhenThreaded};

// Whether `address` lies in the main executable's image (the first object dl_iterate_phdr
// lists), i.e. whether starting /proc/self/exe again runs the constructors of its file.
bool InMainExecutable(const void* address) {
  struct Search {
    uintptr_t address;
    bool found;
  } search{reinterpret_cast<uintptr_t>(address), false};
  ::dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) -> int {
        auto* s = static_cast<Search*>(data);
        for (int i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& header = info->dlpi_phdr[i];
          if (header.p_type != PT_LOAD) continue;
          const uintptr_t start = info->dlpi_addr + header.p_vaddr;
          if (s->address >= start && s->address < start + header.p_memsz) s->found = true;
        }
        return 1;  // the first object only
      },
      &search);
  return search.found;
}

// How many threads this process runs now (/proc/self/status); 0 when it cannot be told.
int ThreadCount() {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return 0;
  char line[256];
  int threads = 0;
  while (std::fgets(line, sizeof line, status) != nullptr) {
    if (std::sscanf(line, "Threads: %d", &threads) == 1) break;
  }
  std::fclose(status);
  return threads;
}

// Starts /proc/self/exe with the task in its environment; -1 when it cannot be started.
pid_t StartProbe(const char* kind, const std::string& path, long limit_ms,
                 size_t extra_address_space) {
  const std::string prefix = std::string(kTaskVariable) + "=";
  const std::string task = prefix + kind + ":" + std::to_string(::getpid()) + ":" +
                           std::to_string(limit_ms) + ":" + std::to_string(extra_address_space) +
                           ":" + path;
  std::vector<char*> environment;
  for (char** entry = environ; entry != nullptr && *entry != nullptr; ++entry) {
    if (std::strncmp(*entry, prefix.c_str(), prefix.size()) != 0) environment.push_back(*entry);
  }
  environment.push_back(const_cast<char*>(task.c_str()));
  environment.push_back(nullptr);
  char name[] = "idvo-probe";
  char* argv[] = {name, nullptr};
  std::fflush(nullptr);
  pid_t child = -1;
  // posix_spawn: glibc's starts the child with vfork semantics, so nothing of ours (no lock, no
  // allocation) runs between the clone and the exec, and an exec failure is returned here.
  if (::posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, argv, environment.data()) != 0)
    return -1;
  return child;
}

// Waits for `child`, killing it when it runs past `deadline_ms` (a start-up that hangs).
int WaitWithDeadline(pid_t child, long deadline_ms) {
  timespec start{};
  ::clock_gettime(CLOCK_MONOTONIC, &start);
  long pause_us = 100;
  bool killed = false;
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(child, &status, killed ? 0 : WNOHANG);
    if (done == child) return status;
    if (done < 0 && errno != EINTR) return 0;
    if (killed) continue;
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    const long elapsed_ms =
        (now.tv_sec - start.tv_sec) * 1000 + (now.tv_nsec - start.tv_nsec) / 1000000;
    if (elapsed_ms > deadline_ms) {
      ::kill(child, SIGALRM);  // reported as "did not finish"
      killed = true;
      continue;
    }
    ::usleep(static_cast<useconds_t>(pause_us));
    pause_us = std::min(pause_us * 2, 10000L);
  }
}

}  // namespace

ChildOutcome RunInChild(const std::function<int()>& body, long limit_ms,
                        size_t extra_address_space) {
  ChildOutcome outcome;
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return outcome;
  if (child == 0) {
    LimitChild(limit_ms, extra_address_space);
    int status = 0;
    try {
      status = body();
    } catch (...) {
      status = 0;  // an error the parent's own read will report
    }
    ::_exit(status);  // no exit handlers: the parent owns the process's libraries and files
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return OutcomeOf(status);
}

ChildOutcome RunProbe(const char* kind, ProbeBody body, const std::string& path, long limit_ms,
                      size_t extra_address_space) {
  // A process of one thread forks safely (no other thread can hold a lock at the fork), and a
  // fork costs a millisecond where a fresh start of an executable that links LibTorch costs
  // half a second.
  if (probe_start == ProbeStart::kFreshWhenThreaded && ThreadCount() != 1 &&
      InMainExecutable(reinterpret_cast<const void*>(body))) {
    const pid_t child = StartProbe(kind, path, limit_ms, extra_address_space);
    if (child > 0) {
      last_probe_exec = true;
      return OutcomeOf(WaitWithDeadline(child, limit_ms + kStartAllowanceMs));
    }
  }
  last_probe_exec = false;
  return RunInChild([&] { return body(path); }, limit_ms, extra_address_space);
}

void ServeProbe(const char* kind, ProbeBody body) {
  const char* task = std::getenv(kTaskVariable);
  if (task == nullptr) return;
  // kind:parent pid:limit ms:extra address space:path (the path last: it may hold colons).
  const char* fields[4] = {task, nullptr, nullptr, nullptr};
  const char* cursor = task;
  for (int i = 1; i < 4; ++i) {
    cursor = std::strchr(cursor, ':');
    if (cursor == nullptr) return;
    fields[i] = ++cursor;
  }
  const char* path = std::strchr(cursor, ':');
  if (path == nullptr) return;
  ++path;
  const size_t kind_length = static_cast<size_t>(fields[1] - 1 - fields[0]);
  if (kind_length != std::strlen(kind) || std::strncmp(fields[0], kind, kind_length) != 0) return;
  // A task left in the environment of a process that RunProbe did not start is not ours.
  if (std::atol(fields[1]) != static_cast<long>(::getppid())) return;
  LimitChild(std::max(1L, std::atol(fields[2])), std::strtoull(fields[3], nullptr, 10));
  int status = 0;
  try {
    status = body(path);
  } catch (...) {
    status = 0;  // an error the parent's own read will report
  }
  ::_exit(status);
}

void SetProbeStart(ProbeStart start) { probe_start = start; }

bool LastProbeWasExec() { return last_probe_exec; }

long ChildLimitMs(const char* variable, long default_ms) {
  const char* value = std::getenv(variable);
  return value != nullptr ? std::max(1L, std::atol(value)) : default_ms;
}

}  // namespace idvo
