// Data-parallel training (model/distributed.h) with Gloo over the loopback interface: the
// workers are real `idvo-model` processes, started by `idvo train --nproc-per-node` or with
// torchrun's variables set by hand.
#include "common/worker_launcher.h"
#include "model/checkpoint.h"
#include "model/trainer.h"
#include "tests/cli_run.h"
#include "tests/model/train_log.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace fs = std::filesystem;

namespace idvo::model {
namespace {

using testing::ReadLog;
using testing::TempDir;

// Columns of log.csv: iteration, elapsed, total, the 6 loss terms, t/depth, it/s. (t/depth, a
// ratio of batch means, is the workers' mean of their ratios: not the single process's.)
constexpr size_t kFirstLoss = 2, kEndLoss = 9;

std::vector<std::pair<std::string, std::string>> TorchrunEnvironment(int rank, int world,
                                                                     int port) {
  return {{"RANK", std::to_string(rank)},
          {"LOCAL_RANK", std::to_string(rank)},
          {"WORLD_SIZE", std::to_string(world)},
          {"MASTER_ADDR", "127.0.0.1"},
          {"MASTER_PORT", std::to_string(port)}};
}

struct Ran {
  int code = -1;
  std::string out, err;
};

// idvo-model with `args`, each environment one worker (one empty environment: one process).
Ran RunModel(const std::vector<std::string>& args,
             const std::vector<std::vector<std::pair<std::string, std::string>>>& environments = {
                 {}}) {
  std::vector<WorkerCommand> workers;
  for (const auto& environment : environments) {
    WorkerCommand w;
    w.argv = {IDVO_MODEL_BINARY_PATH};
    w.argv.insert(w.argv.end(), args.begin(), args.end());
    w.environment = environment;
    workers.push_back(w);
  }
  std::ostringstream out, err;
  Ran r;
  r.code = RunWorkers(workers, out, err, 60.0).exit_status;
  r.out = out.str();
  r.err = err.str();
  return r;
}

// A worker started in the background, its stderr in a file (for the fault tests).
pid_t Spawn(const std::vector<std::string>& args,
            const std::vector<std::pair<std::string, std::string>>& environment,
            const std::string& stderr_path) {
  std::vector<std::string> all = {IDVO_MODEL_BINARY_PATH};
  all.insert(all.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    for (const auto& [name, value] : environment) ::setenv(name.c_str(), value.c_str(), 1);
    std::vector<char*> argv;
    for (const std::string& a : all) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit status of `pid`, or -1 when it is still running after `seconds`.
int WaitFor(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

// Two workers of `args` on a fresh port, their stderr in <prefix>0.err and <prefix>1.err.
std::pair<pid_t, pid_t> SpawnTwoWorkers(const std::vector<std::string>& args,
                                        const std::string& stderr_prefix) {
  const int port = FreeLocalPort();
  return {Spawn(args, TorchrunEnvironment(0, 2, port), stderr_prefix + "0.err"),
          Spawn(args, TorchrunEnvironment(1, 2, port), stderr_prefix + "1.err")};
}

// Waits (up to 2 minutes) until `log` has `rows` rows or `pid` has ended.
void WaitForLogRows(const std::string& log, size_t rows, pid_t pid) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline && ::kill(pid, 0) == 0 &&
         (!fs::exists(log) || ReadLog(log).size() < rows))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ExpectLossesNear(const std::vector<std::vector<double>>& a,
                      const std::vector<std::vector<double>>& b, double relative) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i][0], b[i][0]);
    for (size_t c = kFirstLoss; c < kEndLoss; ++c)
      EXPECT_NEAR(a[i][c], b[i][c], relative * (1e-3 + std::abs(a[i][c]))) << i << " " << c;
  }
}

double MaxWeightDifference(const std::string& a, const std::string& b) {
  const Model x = LoadModel(a, torch::kCPU), y = LoadModel(b, torch::kCPU);
  const std::vector<torch::Tensor> p = x.parameters(), q = y.parameters();
  EXPECT_EQ(p.size(), q.size());
  double worst = 0.0;
  for (size_t i = 0; i < p.size() && i < q.size(); ++i)
    worst = std::max(worst, (p[i] - q[i]).abs().max().item<double>());
  return worst;
}

// Four generated drives (one an Eigen test scene that prepare leaves out; two cameras each:
// six shots) at 208x64, 5-frame windows.
class Distributed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    ASSERT_EQ(testing::Idvo({"-q", "synth", "--out", File("raw"), "--drives", "4", "--frames", "24",
                             "--width", "416", "--height", "128", "--sensors", "cam2,cam3,depth",
                             "--seed", "21"})
                  .code,
              0);
    ASSERT_EQ(testing::Idvo({"-q", "prepare", "--raw", File("raw"), "--out", File("train.h5"),
                             "--width", "208", "--height", "64", "--window", "5"})
                  .code,
              0);
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string File(const std::string& name) { return dir_->File(name); }

  // The sfmlearner objective (its loss is a mean over the windows, so a global batch split
  // over workers averages to the same gradient), tiny networks, one thread per worker.
  static std::vector<std::string> Train(const std::string& run, int iterations,
                                        std::vector<std::string> more = {}) {
    std::vector<std::string> args = {
        "-q",     "train",   "--store",      File("train.h5"),
        "--run",  File(run), "--iterations", std::to_string(iterations),
        "--size", "tiny"};
    // Defaults that `more` may replace.
    const std::vector<std::pair<std::string, std::string>> defaults = {
        {"--preset", "sfmlearner"}, {"--validate-every", "5"}, {"--checkpoint-every", "1"},
        {"--log-every", "1"},       {"--threads", "1"},        {"--seed", "3"}};
    for (const auto& [flag, value] : defaults) {
      if (std::find(more.begin(), more.end(), flag) == more.end())
        args.insert(args.end(), {flag, value});
    }
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }

  static std::unique_ptr<TempDir> dir_;
};

std::unique_ptr<TempDir> Distributed::dir_;

// 2 workers x batch 2 follow 1 worker x batch 4 over the same windows (the single process with
// the same 2 sampler shards): the same losses and weights up to float32 summation order (each
// worker's mean over 2 windows, then their mean, against one mean over 4: a few ulps per step,
// ~1e-7 relative over 5 steps). Validation from identical weights is bit-identical although it
// is shared out between the workers. The workers' weights are compared bit for bit at every
// checkpoint (--checkpoint-every 1): a difference would end the run.
TEST_F(Distributed, TwoWorkersFollowOneWorkerOverTheSameWindows) {
  const Ran one = RunModel(Train("one", 5, {"--batch", "4", "--sampler-shards", "2"}));
  ASSERT_EQ(one.code, 0) << one.err;
  const Ran two = RunModel(Train("two", 5, {"--batch", "2", "--nproc-per-node", "2"}));
  ASSERT_EQ(two.code, 0) << two.err;
  ExpectLossesNear(ReadLog(File("one/log.csv")), ReadLog(File("two/log.csv")), 1e-5);
  EXPECT_LT(MaxWeightDifference(File("one/checkpoints/last.pt"), File("two/checkpoints/last.pt")),
            1e-5);
  const auto v1 = ReadLog(File("one/validation.csv")), v2 = ReadLog(File("two/validation.csv"));
  ASSERT_EQ(v1.size(), 2u);
  ASSERT_EQ(v2.size(), 2u);
  EXPECT_EQ(v1[0], v2[0]);  // iteration 0: the same weights
  for (size_t c = 1; c < v1[1].size(); ++c)
    EXPECT_NEAR(v1[1][c], v2[1][c], 1e-5 * (1 + std::abs(v1[1][c]))) << c;
  // Only worker 0 wrote, and the run says how it was trained.
  std::ifstream options(File("two/options.json"));
  const nlohmann::json o = nlohmann::json::parse(options);
  EXPECT_EQ(o.at("workers"), 2);
  EXPECT_EQ(o.at("global_batch"), 4);
  EXPECT_EQ(o.at("sampler_shards"), 2);
  EXPECT_EQ(o.at("dist_backend_used"), "gloo");
  // The summary comes once, from worker 0.
  EXPECT_NE(two.out.find("[0] trained 5 iterations"), std::string::npos) << two.out;
  EXPECT_EQ(two.out.find("[1] trained"), std::string::npos) << two.out;
}

// Workers started as torchrun starts them (the variables set by hand) train exactly as
// --nproc-per-node's; with the idvo objective (the LSTM lanes carried per worker and gathered
// into the checkpoint), a run of 2 resumed on 2 continues bit for bit; fused and bucketed
// gradient all-reduces give the same sums.
TEST_F(Distributed, HandSetEnvironmentTrainsLikeTheLocalLauncher) {
  const std::vector<std::string> idvo = {
      "--preset",           "idvo",     "--batch",          "2", "--warmup", "1",
      "--travel-direction", "straight", "--validate-every", "0"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.end(), idvo.begin(), idvo.end());
    return more;
  };
  // One fused all-reduce after the backward here, buckets overlapped with it below (one of
  // 25 MB, then many of 10 kB): the same sums, bit for bit.
  const Ran launched =
      RunModel(Train("launched", 4, with({"--nproc-per-node", "2", "--dist-bucket-mb", "0"})));
  ASSERT_EQ(launched.code, 0) << launched.err;
  const int port = FreeLocalPort();
  const Ran by_hand = RunModel(Train("by_hand", 4, with({})),
                               {TorchrunEnvironment(0, 2, port), TorchrunEnvironment(1, 2, port)});
  ASSERT_EQ(by_hand.code, 0) << by_hand.err;
  const auto reference = ReadLog(File("launched/log.csv"));
  ExpectLossesNear(reference, ReadLog(File("by_hand/log.csv")), 0.0);
  EXPECT_EQ(MaxWeightDifference(File("launched/checkpoints/last.pt"),
                                File("by_hand/checkpoints/last.pt")),
            0.0);
  ASSERT_EQ(
      RunModel(Train("split", 2, with({"--nproc-per-node", "2", "--dist-bucket-mb", "0.01"}))).code,
      0);
  const Ran resumed = RunModel(
      Train("split", 4, with({"--resume", "--nproc-per-node", "2", "--dist-bucket-mb", "0.01"})));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  ExpectLossesNear(reference, ReadLog(File("split/log.csv")), 0.0);
  // --nproc-per-node inside a worker is a contradiction, not a nested launch.
  const Ran nested = RunModel(Train("nested", 1, {"--nproc-per-node", "2"}),
                              {TorchrunEnvironment(0, 1, FreeLocalPort())});
  EXPECT_EQ(nested.code, 1);
  EXPECT_NE(nested.err.find("already a worker"), std::string::npos) << nested.err;
}

// A run of 2 workers resumes on 2 exactly and on 1 over the same windows (its 2 sampler shards
// divide over 1); a run of 1 resumes on 2 with the sampler drawn afresh, as it warns.
TEST_F(Distributed, ResumesOnAnotherNumberOfWorkers) {
  const std::vector<std::string> quick = {"--validate-every", "0", "--checkpoint-every", "3"};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.end(), quick.begin(), quick.end());
    return more;
  };
  const Ran full = RunModel(Train("full", 6, with({"--batch", "2", "--nproc-per-node", "2"})));
  ASSERT_EQ(full.code, 0) << full.err;
  for (const std::string resumed_on : {"2", "1"}) {
    const std::string run = "from2on" + resumed_on;
    ASSERT_EQ(RunModel(Train(run, 3, with({"--batch", "2", "--nproc-per-node", "2"}))).code, 0);
    std::vector<std::string> args = Train(run, 6, with({"--resume"}));
    if (resumed_on == "2") args.insert(args.end(), {"--nproc-per-node", "2"});
    const Ran resumed = RunModel(args);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    ExpectLossesNear(ReadLog(File("full/log.csv")), ReadLog(File(run + "/log.csv")),
                     resumed_on == "2" ? 0.0 : 1e-5);
  }
  ASSERT_EQ(RunModel(Train("from1", 3, with({"--batch", "4"}))).code, 0);
  const Ran on_two = RunModel(Train("from1", 6, with({"--resume", "--nproc-per-node", "2"})));
  ASSERT_EQ(on_two.code, 0) << on_two.err;
  EXPECT_NE(on_two.err.find("drawn afresh as 2 shards"), std::string::npos) << on_two.err;
  EXPECT_EQ(ReadLog(File("from1/log.csv")).size(), 6u);
  const nlohmann::json record = ReadCheckpointRecord(File("from1/checkpoints/last.pt"));
  EXPECT_EQ(record.at("world"), 2);
  EXPECT_EQ(record.at("global_batch"), 4);
}

// A worker killed with SIGKILL mid-run: the other ends at its next exchange with one error
// line naming itself and the last checkpoint, which loads.
TEST_F(Distributed, AKilledWorkerStopsTheOthersWithTheLastCheckpoint) {
  const auto [rank0, rank1] = SpawnTwoWorkers(
      Train("killed", 100000, {"--batch", "2", "--checkpoint-every", "5", "--dist-timeout", "30"}),
      File("killed"));
  WaitForLogRows(File("killed/log.csv"), 12, rank0);
  ::kill(rank1, SIGKILL);
  WaitFor(rank1, 10);
  const int code = WaitFor(rank0, 60);
  if (code < 0) ::kill(rank0, SIGKILL);
  EXPECT_EQ(code, 1);
  const std::string err = ReadAll(File("killed0.err"));
  EXPECT_NE(err.find("idvo: error: worker 0 of 2: "), std::string::npos) << err;
  EXPECT_NE(err.find("the last checkpoint is " + File("killed/checkpoints/last.pt")),
            std::string::npos)
      << err;
  const nlohmann::json record = ReadCheckpointRecord(File("killed/checkpoints/last.pt"));
  EXPECT_EQ(record.at("iteration").get<int64_t>() % 5, 0);
  EXPECT_NO_THROW(LoadModel(File("killed/checkpoints/last.pt"), torch::kCPU));
}

// A worker that hangs: the others stop once --dist-timeout has passed in an exchange. The
// timeout must exceed the time one worker can fall behind the other in honest work: under a
// sanitizer (IDVO_TEST_SLOWDOWN, set by scripts/sanitize.sh) worker 0's validation and log
// writing ran past 3 s and its peer gave up at iteration 1.
TEST_F(Distributed, AHungWorkerStopsTheOthersAfterTheTimeout) {
  const char* slowdown_text = std::getenv("IDVO_TEST_SLOWDOWN");
  const int slowdown = slowdown_text != nullptr ? std::max(1, std::atoi(slowdown_text)) : 1;
  const std::string timeout = std::to_string(3 * slowdown);
  const auto [rank0, rank1] = SpawnTwoWorkers(
      Train("hung", 100, {"--batch", "2", "--stall-at-iteration", "4", "--dist-timeout", timeout}),
      File("hung"));
  const int code = WaitFor(rank0, 90 * slowdown);
  ::kill(rank1, SIGKILL);
  WaitFor(rank1, 10);
  if (code < 0) ::kill(rank0, SIGKILL);
  EXPECT_EQ(code, 1);
  const std::string err = ReadAll(File("hung0.err"));
  EXPECT_NE(err.find("hung past " + timeout + " s of --dist-timeout"), std::string::npos) << err;
  EXPECT_NE(err.find("at iteration 4"), std::string::npos)
      << err << "the hung worker's: " << ReadAll(File("hung1.err"));
}

// Ctrl-C to the launcher reaches every worker: they stop at the same iteration, worker 0 writes
// one checkpoint there, and the launcher ends with 130 like a single process.
TEST_F(Distributed, InterruptingTheLauncherStopsEveryWorkerWithOneCheckpoint) {
  const pid_t launcher =
      Spawn(Train("interrupted", 100000,
                  {"--batch", "2", "--checkpoint-every", "0", "--nproc-per-node", "2"}),
            {}, File("interrupted.err"));
  WaitForLogRows(File("interrupted/log.csv"), 3, launcher);
  ::kill(launcher, SIGINT);
  const int code = WaitFor(launcher, 60);
  if (code < 0) ::kill(launcher, SIGKILL);
  EXPECT_EQ(code, 130) << ReadAll(File("interrupted.err"));
  const auto rows = ReadLog(File("interrupted/log.csv"));
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(ReadCheckpointRecord(File("interrupted/checkpoints/last.pt")).at("iteration"),
            static_cast<int64_t>(rows.back()[0]));
  EXPECT_EQ(ReadAll(File("interrupted.err")).find("first worker to end in failure"),
            std::string::npos);
}

// A worker that cannot start makes the others stop at once, naming it.
TEST_F(Distributed, AWorkerThatCannotStartStopsTheOthers) {
  fs::create_directories(File("exists"));
  const Ran r = RunModel(Train("exists", 2, {"--batch", "2", "--nproc-per-node", "2"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("[0] idvo: error: " + File("exists") + ": already exists"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("[1] idvo: error: worker 1 of 2: stopped, worker 0 could not start"),
            std::string::npos)
      << r.err;
}

// A worker whose rendezvous never answers gives up after --dist-timeout, naming the address.
TEST_F(Distributed, AWorkerThatCannotReachTheStoreGivesUpAfterTheTimeout) {
  const int port = FreeLocalPort();  // nobody serves it: worker 0 never starts
  const pid_t alone = Spawn(Train("unreachable", 2, {"--batch", "2", "--dist-timeout", "2"}),
                            TorchrunEnvironment(1, 2, port), File("unreachable.err"));
  const int code = WaitFor(alone, 60);
  if (code < 0) ::kill(alone, SIGKILL);
  EXPECT_EQ(code, 1);
  const std::string err = ReadAll(File("unreachable.err"));
  EXPECT_NE(err.find("idvo: error: worker 1 of 2: the rendezvous at 127.0.0.1:" +
                     std::to_string(port) + " (MASTER_ADDR:MASTER_PORT) failed within 2 s"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(File("unreachable")));
}

// A folder of stores, prepared drive by drive, trains exactly as one store of the same shots.
TEST_F(Distributed, AFolderOfStoresTrainsAsOneStore) {
  std::vector<std::string> drives;
  for (const auto& date : fs::directory_iterator(File("raw")))
    if (date.is_directory())
      for (const auto& drive : fs::directory_iterator(date.path()))
        if (drive.is_directory()) drives.push_back(drive.path().filename().string());
  std::sort(drives.begin(), drives.end());
  ASSERT_EQ(drives.size(), 4u);
  fs::create_directories(File("parts"));
  auto prepare = [&](const std::string& out, size_t first, size_t end) {
    std::vector<std::string> args = {"-q",       "prepare", "--raw",   File("raw"), "--out",
                                     out,        "--width", "208",     "--height",  "64",
                                     "--window", "5",       "--drives"};
    args.insert(args.end(), drives.begin() + first, drives.begin() + end);
    ASSERT_EQ(testing::Idvo(args).code, 0);
  };
  prepare(File("parts/a.h5"), 0, 2);
  prepare(File("parts/b.h5"), 2, 4);
  const std::vector<std::string> more = {"--validate-every", "0"};
  std::vector<std::string> folder = Train("folder", 3, more), whole = Train("whole", 3, more);
  std::replace(folder.begin(), folder.end(), File("train.h5"), File("parts"));
  ASSERT_EQ(RunModel(folder).code, 0);
  ASSERT_EQ(RunModel(whole).code, 0);
  ExpectLossesNear(ReadLog(File("whole/log.csv")), ReadLog(File("folder/log.csv")), 0.0);
  EXPECT_EQ(
      MaxWeightDifference(File("whole/checkpoints/last.pt"), File("folder/checkpoints/last.pt")),
      0.0);
}

}  // namespace
}  // namespace idvo::model
