#include "common/child_process.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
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
