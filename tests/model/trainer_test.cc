#include "model/trainer.h"

#include "common/error.h"
#include "model/checkpoint.h"
#include "tests/cli_run.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace idvo::model {
namespace {

using testing::TempDir;

using testing::CliRun;

// The command line as `idvo-model` runs it: train and infer in this process.
CliRun Idvo(const std::vector<std::string>& args) {
  return testing::Idvo(args, {&cli::AddTrainCommand, &cli::AddInferCommand});
}

// Rows of a run's log.csv: iteration -> total loss.
std::vector<std::vector<double>> ReadLog(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(field.empty() ? NAN : std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

// One generated dataset for the suite: two training drives (raw), one Eigen test drive with
// Velodyne and depth, one odometry sequence, and a store at 208x64 with 5-frame windows.
class Trainer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    ASSERT_EQ(Idvo({"-q",
                    "synth",
                    "--out",
                    File("raw"),
                    "--drives",
                    "2",
                    "--test-drives",
                    "1",
                    "--frames",
                    "24",
                    "--width",
                    "416",
                    "--height",
                    "128",
                    "--sensors",
                    "cam2,cam3,velodyne,depth",
                    "--test-frames",
                    "4",
                    "--seed",
                    "21"})
                  .code,
              0);
    ASSERT_EQ(Idvo({"-q", "synth", "--out", File("odo"), "--layout", "odometry", "--drives", "1",
                    "--frames", "24", "--width", "416", "--height", "128", "--sensors", "cam2",
                    "--seed", "22"})
                  .code,
              0);
    const CliRun prepare = Idvo({"-q", "prepare", "--raw", File("raw"), "--out", File("train.h5"),
                                 "--width", "208", "--height", "64", "--window", "5"});
    ASSERT_EQ(prepare.code, 0) << prepare.err;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string File(const std::string& name) { return dir_->File(name); }

  static TrainOptions Tiny(const std::string& run) {
    TrainOptions o;
    o.store = File("train.h5");
    o.run_dir = File(run);
    o.size = "tiny";
    o.ApplyPresets();
    o.batch = 2;
    o.iterations = 6;
    o.validate_every = 0;
    o.checkpoint_every = 3;
    o.log_every = 100;
    o.threads = 1;  // the same reduction order in both runs
    return o;
  }

  static std::unique_ptr<TempDir> dir_;
};

std::unique_ptr<TempDir> Trainer::dir_;

TEST_F(Trainer, ResumeGivesTheSameNextLossesAsAnUninterruptedRun) {
  const TrainSummary straight = RunTrain(Tiny("straight"));
  EXPECT_EQ(straight.iterations, 6);
  TrainOptions first = Tiny("split");
  first.iterations = 3;
  RunTrain(first);
  TrainOptions second = Tiny("split");
  second.resume = true;
  const TrainSummary resumed = RunTrain(second);
  EXPECT_EQ(resumed.first_iteration, 3);
  EXPECT_EQ(resumed.iterations, 6);
  const auto a = ReadLog(File("straight/log.csv"));
  const auto b = ReadLog(File("split/log.csv"));
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(b[i][0], static_cast<double>(i + 1));
    // Every loss term (columns 2..8) of iterations 4-6 continues exactly.
    for (size_t c = 2; c < 9; ++c)
      EXPECT_NEAR(a[i][c], b[i][c], 1e-6 * (1 + std::abs(a[i][c]))) << i << " " << c;
  }
  // The checkpoint records what a run needs to be repeated.
  const nlohmann::json record = ReadCheckpointRecord(File("split/checkpoints/last.pt"));
  EXPECT_EQ(record.at("iteration"), 6);
  EXPECT_EQ(record.at("options").at("size"), "tiny");
  EXPECT_EQ(record.at("input").at("width"), 208);
  EXPECT_TRUE(fs::exists(File("split/options.json")));
}

TEST_F(Trainer, NanLossStopsWithAClearMessageAndKeepsTheLastGoodCheckpoint) {
  TrainOptions o = Tiny("nan");
  o.fail_at_iteration = 5;
  testing::ExpectInputError([&] { RunTrain(o); }, "training diverged at iteration 5",
                            "the last good checkpoint is " + File("nan/checkpoints/last.pt"));
  EXPECT_EQ(ReadCheckpointRecord(File("nan/checkpoints/last.pt")).at("iteration"), 3);
}

TEST_F(Trainer, SigintWritesACheckpointAndStops) {
  TrainOptions o = Tiny("interrupted");
  o.iterations = 100000;
  o.checkpoint_every = 0;
  o.log_every = 1;  // the log is flushed at every progress line
  std::atomic<bool> done{false};
  std::thread interrupter([&] {
    // Wait until training runs, then send what Ctrl-C sends.
    while (!done && (!fs::exists(File("interrupted/log.csv")) ||
                     ReadLog(File("interrupted/log.csv")).size() < 2)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!done) std::raise(SIGINT);
  });
  const TrainSummary s = RunTrain(o);
  done = true;
  interrupter.join();
  EXPECT_TRUE(s.interrupted);
  EXPECT_LT(s.iterations, 100000);
  EXPECT_EQ(ReadCheckpointRecord(File("interrupted/checkpoints/last.pt")).at("iteration"),
            s.iterations);
}

TEST_F(Trainer, ValidationReportsSnippetAteAgainstMeanOdometryAndKeepsTheBest) {
  TrainOptions o = Tiny("validated");
  o.validate_every = 3;
  o.validation_windows = 4;
  const TrainSummary s = RunTrain(o);
  ASSERT_EQ(s.validations.size(), 2u);
  for (const auto& v : s.validations) {
    EXPECT_EQ(v.windows, 4u);
    EXPECT_TRUE(std::isfinite(v.ate));
    EXPECT_GT(v.baseline_ate, 0.0);
    EXPECT_TRUE(std::isfinite(v.loss));
  }
  EXPECT_TRUE(fs::exists(s.best_checkpoint));
  EXPECT_EQ(ReadLog(File("validated/validation.csv")).size(), 2u);
}

TEST_F(Trainer, RefusesAnExistingRunFolderAndAMissingCheckpoint) {
  TrainOptions o = Tiny("exists");
  o.iterations = 0;  // the untrained network, saved for baselines
  RunTrain(o);
  EXPECT_EQ(ReadCheckpointRecord(File("exists/checkpoints/last.pt")).at("iteration"), 0);
  testing::ExpectInputError([&] { RunTrain(o); }, File("exists"), "--resume");
  TrainOptions resume = Tiny("never_ran");
  resume.resume = true;
  testing::ExpectInputError([&] { RunTrain(resume); }, File("never_ran/checkpoints/last.pt"),
                            "no checkpoint to resume from");
  TrainOptions missing = Tiny("missing");
  missing.store = File("nothing.h5");
  EXPECT_THROW(RunTrain(missing), InputError);
}

// A tiny model over-fits one window: the photometric L1 falls by more than 20% in 100
// iterations (measured: ~35% in 150; the true depth and pose would reach ~0.03).
TEST_F(Trainer, TinyModelOverfitsOneWindow) {
  ASSERT_EQ(
      Idvo({"-q", "synth", "--out", File("one"), "--drives", "1", "--test-drives", "0", "--frames",
            "5", "--width", "416", "--height", "128", "--sensors", "cam2", "--seed", "5"})
          .code,
      0);
  ASSERT_EQ(Idvo({"-q", "prepare", "--raw", File("one"), "--cameras", "2", "--out", File("one.h5"),
                  "--width", "208", "--height", "64", "--window", "5"})
                .code,
            0);
  TrainOptions o = Tiny("overfit");
  o.store = File("one.h5");
  o.batch = 1;
  o.iterations = 100;
  o.augment = false;
  o.learning_rate = 1e-3;
  o.loss.w_inertia = 0.0;
  o.network.explainability = false;
  o.threads = 0;
  RunTrain(o);
  const auto rows = ReadLog(File("overfit/log.csv"));
  ASSERT_EQ(rows.size(), 100u);
  double last = 0;
  for (size_t i = 90; i < 100; ++i) last += rows[i][4] / 10.0;  // column 4: rec
  std::printf("photometric L1: first %.4f, mean of the last 10 %.4f\n", rows[0][4], last);
  EXPECT_LT(last, 0.8 * rows[0][4]);
}

// synth -> prepare -> train -> infer -> evaluate through the command line, and a config file
// whose values the flags override.
TEST_F(Trainer, EndToEndThroughTheCommandLine) {
  const std::string config = dir_->Write("train.toml",
                                         "[train]\niterations = 50\nbatch = 2\nsize = \"tiny\"\n"
                                         "validate-every = 0\n");
  const CliRun train = Idvo({"-q", "--config", config, "train", "--store", File("train.h5"),
                             "--run", File("e2e"), "--iterations", "3"});
  ASSERT_EQ(train.code, 0) << train.err;
  EXPECT_NE(train.out.find("trained 3 iterations"), std::string::npos) << train.out;
  const auto options = nlohmann::json::parse(testing::ReadAll(File("e2e/options.json")));
  EXPECT_EQ(options.at("batch"), 2);
  EXPECT_EQ(options.at("size"), "tiny");
  const std::string ckpt = File("e2e/checkpoints/last.pt");

  const CliRun pose = Idvo({"-q", "infer", "pose", "--checkpoint", ckpt, "--odometry", File("odo"),
                            "--sequences", "00", "--out", File("pred")});
  ASSERT_EQ(pose.code, 0) << pose.err;
  EXPECT_TRUE(fs::exists(File("pred/00.txt")));
  EXPECT_TRUE(fs::exists(File("pred/snippets/00/000019.txt")));
  EXPECT_FALSE(fs::exists(File("pred/snippets/00/000020.txt")));
  const CliRun snippets = Idvo({"evaluate", "pose", "--gt", File("odo/poses/00.txt"), "--pred",
                                File("pred/snippets/00"), "--json", File("snip.json")});
  ASSERT_EQ(snippets.code, 0) << snippets.err;
  const auto snip = nlohmann::json::parse(testing::ReadAll(File("snip.json")));
  // Every figure defined (the settings use null for "none", e.g. no preset).
  EXPECT_EQ(snip["sequences"].dump().find("null"), std::string::npos);
  EXPECT_EQ(snip["pooled"].dump().find("null"), std::string::npos);
  const CliRun full =
      Idvo({"evaluate", "pose", "--gt", File("odo/poses/00.txt"), "--pred", File("pred/00.txt")});
  ASSERT_EQ(full.code, 0) << full.err;
  const CliRun mean = Idvo({"-q", "infer", "mean-odometry", "--store", File("train.h5"),
                            "--odometry", File("odo"), "--sequences", "00", "--out", File("mean")});
  ASSERT_EQ(mean.code, 0) << mean.err;
  EXPECT_EQ(Idvo({"evaluate", "pose", "--gt", File("odo/poses/00.txt"), "--pred",
                  File("mean/snippets/00")})
                .code,
            0);

  const CliRun depth =
      Idvo({"-q", "infer", "depth", "--checkpoint", ckpt, "--data", File("raw"), "--files",
            File("raw/test_files_eigen.txt"), "--out", File("depth.npy")});
  ASSERT_EQ(depth.code, 0) << depth.err;
  const CliRun scored =
      Idvo({"evaluate", "depth", "--data", File("raw"), "--pred", File("depth.npy")});
  ASSERT_EQ(scored.code, 0) << scored.err;
  EXPECT_NE(scored.out.find("| 4 |"), std::string::npos) << scored.out;

  // Bad input: one line, exit 1, nothing written.
  const CliRun not_ckpt =
      Idvo({"infer", "depth", "--checkpoint", File("train.h5"), "--data", File("raw"), "--files",
            File("raw/test_files_eigen.txt"), "--out", File("bad.npy")});
  EXPECT_EQ(not_ckpt.code, 1);
  EXPECT_NE(not_ckpt.err.find("not a LibTorch archive"), std::string::npos) << not_ckpt.err;
  EXPECT_FALSE(fs::exists(File("bad.npy")));
  const CliRun again = Idvo({"infer", "pose", "--checkpoint", ckpt, "--odometry", File("odo"),
                             "--sequences", "00", "--out", File("pred")});
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace idvo::model
