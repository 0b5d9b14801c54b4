#include "common/child_process.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <thread>
#include <unistd.h>

namespace idvo {
namespace {

TEST(RunInChild, ReportsTheExitStatusASignalAndTheTimeLimit) {
  const ChildOutcome ok = RunInChild([] { return 0; }, 5000);
  EXPECT_TRUE(ok.ran);
  EXPECT_FALSE(ok.failed());
  const ChildOutcome status = RunInChild([] { return 3; }, 5000);
  EXPECT_TRUE(status.failed());
  EXPECT_EQ(status.exit_status, 3);
  EXPECT_EQ(status.Describe(), "failed (exit status 3)");
  const ChildOutcome killed = RunInChild([] { return std::raise(SIGKILL); }, 5000);
  EXPECT_EQ(killed.signal, SIGKILL);
  EXPECT_EQ(killed.Describe(), "crashed (signal 9)");
  const ChildOutcome slow = RunInChild([] { return static_cast<int>(::sleep(30)); }, 50);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_EQ(slow.Describe(), "did not finish");
}

// Held by a thread of the test while a probe runs: a forked child would inherit it locked.
std::mutex held_by_a_thread;

// The test's probe: what the file says it should do.
int ActAsTheFileSays(const std::string& path) {
  std::ifstream in(path);
  std::string what;
  in >> what;
  if (what == "exit3") return 3;
  if (what == "crash") std::abort();  // SIGABRT: a sanitizer would report a SIGSEGV as exit 86
  if (what == "loop") ::sleep(30);
  if (what == "lock") {  // 0 when this process holds no copy of the parent's locks
    if (!held_by_a_thread.try_lock()) return 4;
    held_by_a_thread.unlock();
    return 0;
  }
  if (what == "path") return path.find("a:b") != std::string::npos ? 0 : 5;
  return 0;
}

IDVO_PROBE_SERVER(ServeTestProbe, "child-process-test", &ActAsTheFileSays)

std::string TestFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("idvo-probe-test-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

std::string FileSaying(const std::string& name, const std::string& what) {
  const std::string path = TestFile(name);
  std::ofstream(path) << what << "\n";
  return path;
}

// A second thread of the test, parked until the end of its scope.
class AnotherThread {
 public:
  AnotherThread()
      : thread_([this] {
          std::unique_lock<std::mutex> wait(m_);
          cv_.wait(wait, [this] { return done_; });
        }) {}
  ~AnotherThread() {
    {
      std::lock_guard<std::mutex> g(m_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

// The same outcomes whether the probe forks (one thread) or starts the executable again.
TEST(RunProbe, ReportsTheBodysOutcomeForkedOrStartedAgain) {
  SetProbeStart(ProbeStart::kFreshWhenThreaded);  // tests/test_support.cc sets kFork
  const std::string ok = FileSaying("ok", "fine");
  const std::string exit3 = FileSaying("exit", "exit3");
  const std::string crash = FileSaying("crash", "crash");
  const std::string loop = FileSaying("loop", "loop");
  const std::string colons = FileSaying("a:b", "path");  // the path travels whole
  for (const bool threaded : {false, true}) {
    SCOPED_TRACE(threaded ? "started again" : "forked");
    std::unique_ptr<AnotherThread> thread;
    if (threaded) thread = std::make_unique<AnotherThread>();
    EXPECT_FALSE(RunProbe("child-process-test", &ActAsTheFileSays, ok, 5000).failed());
    EXPECT_EQ(LastProbeWasExec(), threaded);
    EXPECT_EQ(RunProbe("child-process-test", &ActAsTheFileSays, exit3, 5000).exit_status, 3);
    EXPECT_EQ(RunProbe("child-process-test", &ActAsTheFileSays, crash, 5000).signal, SIGABRT);
    EXPECT_TRUE(RunProbe("child-process-test", &ActAsTheFileSays, loop, 100).timed_out);
    EXPECT_FALSE(RunProbe("child-process-test", &ActAsTheFileSays, colons, 5000).failed());
  }
  for (const char* name : {"ok", "exit", "crash", "loop", "a:b"})
    std::filesystem::remove(TestFile(name));
}

// What the exec is for: a lock that another thread holds at the moment of the probe is held in
// a forked child forever; in a fresh process it does not exist.
TEST(RunProbe, TheChildHoldsNoneOfTheLocksOfTheParentsThreads) {
  SetProbeStart(ProbeStart::kFreshWhenThreaded);  // tests/test_support.cc sets kFork
  const std::string lock = FileSaying("lock", "lock");
  std::mutex m;
  std::condition_variable cv;
  bool locked = false;
  bool done = false;
  std::thread holder([&] {
    std::unique_lock<std::mutex> guard(held_by_a_thread);
    {
      std::lock_guard<std::mutex> g(m);
      locked = true;
    }
    cv.notify_all();
    std::unique_lock<std::mutex> wait(m);
    cv.wait(wait, [&] { return done; });
  });
  {
    std::unique_lock<std::mutex> wait(m);
    cv.wait(wait, [&] { return locked; });
  }
  const ChildOutcome fresh = RunProbe("child-process-test", &ActAsTheFileSays, lock, 5000);
  const ChildOutcome forked = RunInChild([&] { return ActAsTheFileSays(lock); }, 5000);
  {
    std::lock_guard<std::mutex> g(m);
    done = true;
  }
  cv.notify_all();
  holder.join();
  std::filesystem::remove(lock);
  EXPECT_TRUE(LastProbeWasExec());
  EXPECT_FALSE(fresh.failed()) << fresh.Describe();
  EXPECT_EQ(forked.exit_status, 4);  // the fork's copy of the lock is held
}

// A task in the environment that this process's parent did not set is not served: the tests
// themselves run with none, and a stray one (another kind, another parent) is ignored.
int MustNotRun(const std::string&) { std::abort(); }

TEST(ServeProbe, IgnoresATaskForAnotherKindOrParent) {
  ::setenv("IDVO_PROBE_TASK", "child-process-test:1:5000:0:/nonexistent", 1);
  ServeProbe("child-process-test", &MustNotRun);  // parent 1 is not ours: returns
  ::setenv("IDVO_PROBE_TASK",
           ("other-kind:" + std::to_string(::getppid()) + ":5000:0:/nonexistent").c_str(), 1);
  ServeProbe("child-process-test", &MustNotRun);  // another kind: returns
  ::unsetenv("IDVO_PROBE_TASK");
}

TEST(ChildLimitMs, ReadsTheVariableInMillisecondsAtLeastOne) {
  const char* name = "IDVO_TEST_CHILD_LIMIT_MS";
  ::unsetenv(name);
  EXPECT_EQ(ChildLimitMs(name, 5000), 5000);
  ::setenv(name, "250", 1);
  EXPECT_EQ(ChildLimitMs(name, 5000), 250);
  ::setenv(name, "0", 1);
  EXPECT_EQ(ChildLimitMs(name, 5000), 1);
  ::unsetenv(name);
}

}  // namespace
}  // namespace idvo
