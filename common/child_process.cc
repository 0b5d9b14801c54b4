#include "common/child_process.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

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

}  // namespace

ChildOutcome RunInChild(const std::function<int()>& body, long limit_ms,
                        size_t extra_address_space) {
  ChildOutcome outcome;
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return outcome;
  if (child == 0) {
    itimerval limit{};
    limit.it_value.tv_sec = limit_ms / 1000;
    limit.it_value.tv_usec = (limit_ms % 1000) * 1000;
    ::signal(SIGALRM, SIG_DFL);
    ::setitimer(ITIMER_REAL, &limit, nullptr);
    if (extra_address_space != 0) LimitAddressSpace(extra_address_space);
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
  outcome.ran = true;
  if (WIFSIGNALED(status)) {
    outcome.signal = WTERMSIG(status);
    outcome.timed_out = outcome.signal == SIGALRM;
  } else if (WIFEXITED(status)) {
    outcome.exit_status = WEXITSTATUS(status);
  }
  return outcome;
}

long ChildLimitMs(const char* variable, long default_ms) {
  const char* value = std::getenv(variable);
  return value != nullptr ? std::max(1L, std::atol(value)) : default_ms;
}

}  // namespace idvo
