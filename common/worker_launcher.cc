#include "common/worker_launcher.h"

#include <arpa/inet.h>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <netinet/in.h>
#include <ostream>
#include <poll.h>
#include <signal.h>
#include <stdexcept>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

namespace idvo {

namespace {

std::atomic<int> g_forward_signal{0};

extern "C" void OnLauncherSignal(int signal) { g_forward_signal = signal; }

// A worker's process and the two pipes of its output.
struct Running {
  pid_t pid = -1;
  int fd[2] = {-1, -1};    // stdout, stderr read ends
  std::string partial[2];  // the current unfinished line of each
  bool done = false;
  int status = 0;
};

void Emit(std::ostream& stream, size_t rank, const std::string& line) {
  stream << "[" << rank << "] " << line << "\n";
  stream.flush();
}

std::string Describe(size_t rank, int status) {
  if (WIFSIGNALED(status))
    return "worker " + std::to_string(rank) + " was killed by signal " +
           std::to_string(WTERMSIG(status));
  return "worker " + std::to_string(rank) + " exited with status " +
         std::to_string(WEXITSTATUS(status));
}

int ExitStatusOf(int status) {
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
}

}  // namespace

int FreeLocalPort() {
  const int s = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t size = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &size) != 0) {
    const std::string why = std::strerror(errno);
    ::close(s);
    throw std::runtime_error("cannot find a free port on 127.0.0.1: " + why);
  }
  ::close(s);
  return ntohs(a.sin_port);
}

LaunchOutcome RunWorkers(const std::vector<WorkerCommand>& workers, std::ostream& out,
                         std::ostream& err, double grace_s) {
  using Clock = std::chrono::steady_clock;
  std::vector<Running> running(workers.size());
  g_forward_signal = 0;
  struct sigaction forward {
  }, previous_int{}, previous_term{};
  forward.sa_handler = OnLauncherSignal;
  sigemptyset(&forward.sa_mask);
  ::sigaction(SIGINT, &forward, &previous_int);
  ::sigaction(SIGTERM, &forward, &previous_term);
  auto restore = [&] {
    ::sigaction(SIGINT, &previous_int, nullptr);
    ::sigaction(SIGTERM, &previous_term, nullptr);
  };
  out.flush();
  err.flush();
  for (size_t i = 0; i < workers.size(); ++i) {
    int pipes[2][2];
    if (::pipe2(pipes[0], O_CLOEXEC) != 0 || ::pipe2(pipes[1], O_CLOEXEC) != 0) {
      restore();
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    }
    std::vector<char*> argv;
    for (const std::string& a : workers[i].argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      restore();
      throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    }
    if (pid == 0) {  // the worker: its output into the pipes, its environment, exec
      ::dup2(pipes[0][1], 1);
      ::dup2(pipes[1][1], 2);
      ::signal(SIGINT, SIG_DFL);
      ::signal(SIGTERM, SIG_DFL);
      for (const auto& [name, value] : workers[i].environment)
        ::setenv(name.c_str(), value.c_str(), 1);
      ::execv(argv[0], argv.data());
      const std::string message =
          std::string("cannot run ") + argv[0] + ": " + std::strerror(errno) + "\n";
      (void)!::write(2, message.data(), message.size());
      ::_exit(127);
    }
    ::close(pipes[0][1]);
    ::close(pipes[1][1]);
    running[i].pid = pid;
    running[i].fd[0] = pipes[0][0];
    running[i].fd[1] = pipes[1][0];
  }

  LaunchOutcome outcome;
  Clock::time_point kill_at = Clock::time_point::max();
  for (;;) {
    // Output first: a worker's last lines come before the note of its end.
    std::vector<pollfd> polls;
    std::vector<std::pair<size_t, int>> owner;
    for (size_t i = 0; i < running.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        if (running[i].fd[k] < 0) continue;
        polls.push_back({running[i].fd[k], POLLIN, 0});
        owner.emplace_back(i, k);
      }
    }
    if (!polls.empty()) {
      if (::poll(polls.data(), polls.size(), 100) > 0) {
        for (size_t p = 0; p < polls.size(); ++p) {
          if ((polls[p].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
          auto [i, k] = owner[p];
          char buffer[65536];
          const ssize_t n = ::read(running[i].fd[k], buffer, sizeof buffer);
          if (n < 0 && errno == EINTR) continue;
          std::ostream& stream = k == 0 ? out : err;
          std::string& partial = running[i].partial[k];
          if (n <= 0) {
            if (!partial.empty()) Emit(stream, i, partial);
            partial.clear();
            ::close(running[i].fd[k]);
            running[i].fd[k] = -1;
            continue;
          }
          partial.append(buffer, static_cast<size_t>(n));
          for (size_t nl; (nl = partial.find('\n')) != std::string::npos;) {
            Emit(stream, i, partial.substr(0, nl));
            partial.erase(0, nl + 1);
          }
        }
      }
    } else {
      ::usleep(20000);
    }
    // Ctrl-C or a TERM to the launcher: passed on once to every worker still running (they
    // agree on the iteration to stop at and write one checkpoint).
    const int signal = g_forward_signal.exchange(0);
    if (signal != 0) {
      outcome.forwarded_signal = signal;
      for (const Running& r : running)
        if (!r.done) ::kill(r.pid, signal);
    }
    bool all_done = true, all_closed = true;
    for (size_t i = 0; i < running.size(); ++i) {
      Running& r = running[i];
      all_closed = all_closed && r.fd[0] < 0 && r.fd[1] < 0;
      if (r.done) continue;
      int status = 0;
      const pid_t got = ::waitpid(r.pid, &status, WNOHANG);
      if (got == r.pid) {
        r.done = true;
        r.status = status;
        const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        if (failed && outcome.first_failed < 0) {
          outcome.first_failed = static_cast<int>(i);
          outcome.exit_status = ExitStatusOf(status);
          outcome.failure = Describe(i, status);
          kill_at = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(grace_s * 1000));
        }
      } else {
        all_done = false;
      }
    }
    if (all_done && all_closed) break;
    if (Clock::now() >= kill_at) {
      for (size_t i = 0; i < running.size(); ++i) {
        if (running[i].done) continue;
        Emit(err, i,
             "still running " + std::to_string(static_cast<int>(grace_s)) + " s after " +
                 outcome.failure + ": killed");
        ::kill(running[i].pid, SIGKILL);
      }
      kill_at = Clock::time_point::max();
    }
  }
  restore();
  return outcome;
}

}  // namespace idvo
