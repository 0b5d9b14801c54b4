#include "model/trainer.h"

#include "common/error.h"
#include "dataset/store.h"
#include "evaluate/trajectory_io.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/losses.h"
#include "model/objective.h"
#include "model/odometry.h"
#include "model/readout.h"
#include "tests/cli_run.h"
#include "tests/model/train_log.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace idvo::model {
namespace {

using testing::TempDir;

using testing::CliRun;
using testing::ReadLog;

// The command line as `idvo-model` runs it: train and infer in this process.
CliRun Idvo(const std::vector<std::string>& args) {
  return testing::Idvo(args, {&cli::AddTrainCommand, &cli::AddInferCommand});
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
    o.size = ModelSize::kTiny;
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

// The direction of travel is estimated from the training images when a run starts, recorded
// in the run's network options (so inference and a resume use the same), and "straight" keeps
// straight ahead.
TEST_F(Trainer, DirectionOfTravelIsEstimatedFromTheImagesAndRecorded) {
  TrainOptions images = Tiny("direction_images");
  images.iterations = 0;
  images.network.motion_model = MotionModel::kVehicle;
  RunTrain(images);
  const auto recorded =
      nlohmann::json::parse(testing::ReadAll(File("direction_images/options.json")));
  const double dy = recorded.at("network").at("direction_y").get<double>();
  const double dx = recorded.at("network").at("direction_x").get<double>();
  // An estimate was made (its accuracy is tested in tests/flow on a longer drive: a few dozen
  // pairs, as here, do not give its digits).
  EXPECT_NE(dy, 0.0);
  EXPECT_NE(dx, 0.0);
  EXPECT_LT(std::abs(dy), 0.1);
  EXPECT_LT(std::abs(dx), 0.1);
  EXPECT_EQ(recorded.at("travel_direction").get<std::string>(), "images");
  const Model model = LoadModel(File("direction_images/checkpoints/last.pt"), torch::kCPU);
  EXPECT_EQ(model.options.direction_y, dy);
  EXPECT_EQ(model.options.motion_model, MotionModel::kVehicle);

  TrainOptions straight = Tiny("direction_straight");
  straight.iterations = 0;
  straight.travel_direction = TravelDirectionSource::kStraight;
  RunTrain(straight);
  const auto kept =
      nlohmann::json::parse(testing::ReadAll(File("direction_straight/options.json")));
  EXPECT_EQ(kept.at("network").at("direction_y").get<double>(), 0.0);
  EXPECT_EQ(kept.at("network").at("direction_x").get<double>(), 0.0);
}

// --vehicle-lateral-from poses: the vehicle model's k is fitted to the training shots' truth
// when a run starts and recorded in the network options (so inference and a resume use it).
// The fixture's short drives hardly turn: the fit refuses them with a warning and keeps
// --vehicle-lateral, as "fixed" does.
TEST_F(Trainer, VehicleLateralIsFittedToTheTrainingPosesOrKept) {
  TrainOptions fitted = Tiny("lateral_poses");
  fitted.iterations = 0;
  fitted.network.motion_model = MotionModel::kVehicle;
  fitted.network.vehicle_lateral = 1.25;
  fitted.vehicle_lateral_from = VehicleLateralSource::kPoses;
  const dataset::SnippetStore store(File("train.h5"));
  std::vector<uint32_t> shots(store.shots().size());
  for (uint32_t s = 0; s < shots.size(); ++s) shots[s] = s;
  const LateralFit all = FitVehicleLateral(store, shots, 0.0);
  EXPECT_FALSE(all.valid);
  EXPECT_LT(all.turning, 10u);
  RunTrain(fitted);  // warns that the shots have too few turning pairs
  const auto recorded = nlohmann::json::parse(testing::ReadAll(File("lateral_poses/options.json")));
  EXPECT_EQ(recorded.at("network").at("vehicle_lateral").get<double>(), 1.25);
  EXPECT_EQ(recorded.at("vehicle_lateral_from").get<std::string>(), "poses");
}

// On real drives (KITTI 00-10's camera poses) the fit gives a k of the order the rig's geometry
// implies (k ~ 0.5 + L / step for a camera L metres ahead of the axle the car turns about, so
// smaller on the highway, 01, than in town): positive and below 3.5 in every sequence that turns
// enough, 1-2.5 over all of them pooled. A straight highway (04) gives no fit.
TEST(FitVehicleLateral, GivesKittisLateralSwingOnItsPoses) {
  IDVO_REQUIRE_SHARED_DATA(data);
  std::vector<Pose> pooled;
  std::vector<double> pooled_ratio;
  for (int seq = 0; seq <= 10; ++seq) {
    char name[8];
    std::snprintf(name, sizeof(name), "%02d", seq);
    const evaluate::Trajectory t =
        evaluate::ReadTrajectory(data + "/kitti/odometry/poses/" + name + ".txt");
    std::vector<Pose> steps;
    for (size_t i = 0; i + 1 < t.size(); ++i)
      steps.push_back(idvo::InverseRigid(t.world_from_cam[i]) * t.world_from_cam[i + 1]);
    std::vector<double> ratio;
    for (const Pose& step : steps)
      if (step(2, 3) > 0.1) ratio.push_back(step(0, 3) / step(2, 3));
    pooled.insert(pooled.end(), steps.begin(), steps.end());
    pooled_ratio.insert(pooled_ratio.end(), ratio.begin(), ratio.end());
    std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2),
                     ratio.end());
    const LateralFit fit = FitVehicleLateral(steps, ratio[ratio.size() / 2]);
    std::printf("KITTI %s: k %.3f over %zu pairs (%zu turning)%s\n", name, fit.k, fit.pairs,
                fit.turning, fit.valid ? "" : ": no fit");
    if (seq == 4) {
      EXPECT_FALSE(fit.valid);
      continue;
    }
    ASSERT_TRUE(fit.valid) << name;
    EXPECT_GT(fit.k, 0.3) << name;
    EXPECT_LT(fit.k, 3.5) << name;
  }
  std::nth_element(pooled_ratio.begin(),
                   pooled_ratio.begin() + static_cast<std::ptrdiff_t>(pooled_ratio.size() / 2),
                   pooled_ratio.end());
  const LateralFit all = FitVehicleLateral(pooled, pooled_ratio[pooled_ratio.size() / 2]);
  std::printf("KITTI 00-10 pooled: k %.3f over %zu pairs\n", all.k, all.pairs);
  ASSERT_TRUE(all.valid);
  EXPECT_GT(all.k, 1.0);
  EXPECT_LT(all.k, 2.5);
}

// The fit: a least-squares slope through the origin that ignores outliers (a tenth of the pairs
// here), and no fit without turns.
TEST(FitVehicleLateral, RecoversTheSlopeDespiteOutliersAndNeedsTurns) {
  std::vector<double> lateral, yaw;
  uint64_t state = 12345;
  auto uniform = [&state] {  // a portable LCG in [0, 1)
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < 300; ++i) {
    yaw.push_back(0.06 * (uniform() - 0.5));
    // A tenth of them on another slope: corners on a car turning its own way.
    lateral.push_back(i % 10 == 0 ? 8.0 * yaw.back()
                                  : 2.0 * yaw.back() + 0.004 * (uniform() - 0.5));
  }
  const LateralFit fit = FitVehicleLateral(lateral, yaw);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.k, 2.0, 0.05);
  EXPECT_GT(fit.turning, 150u);
  EXPECT_LT(fit.pairs, 290u);  // the outliers were dropped
  EXPECT_GT(fit.pairs, 260u);
  // Plain least squares on the same samples is pulled away by them (so the check can fail).
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < yaw.size(); ++i) {
    num += yaw[i] * lateral[i];
    den += yaw[i] * yaw[i];
  }
  EXPECT_GT(std::abs(num / den - 2.0), 0.05);
  EXPECT_FALSE(FitVehicleLateral(lateral, std::vector<double>(yaw.size(), 0.001)).valid);
  EXPECT_FALSE(FitVehicleLateral({}, {}).valid);
}

// The mirror reading (model/readout.h): a sequence and its mirror image read out as exact
// mirrors of each other (tx, yaw, roll negated; the vehicle model's rotations), carried and
// cold; the plain reading of the same untrained network is not (so the check can fail).
TEST_F(Trainer, MirrorReadingOfAMirroredSequenceIsTheMirroredMotion) {
  const dataset::SnippetStore store(File("train.h5"));
  std::vector<torch::Tensor> images;
  for (size_t i = 0; i < 9; ++i) images.push_back(ImageToTensor(store.ReadFrame(0, i)));
  const torch::Tensor frames = torch::stack(images);
  const double centre = (frames.size(3) - 1) / 2.0;
  // About the centre column the mirror is a flip; about another column, a shifted flip.
  EXPECT_TRUE(torch::allclose(MirrorFrames(frames, centre), frames.flip(3), 1e-5, 1e-5));
  const torch::Tensor shifted = MirrorFrames(frames, centre - 2.0);
  EXPECT_TRUE(torch::allclose(shifted.slice(3, 0, -4), frames.flip(3).slice(3, 4), 1e-5, 1e-5));
  const torch::Tensor mirrored = MirrorFrames(frames, centre);
  auto mirror_of = [](const Pose& p) {
    PoseVector v = VectorFromPose(p);
    v[0] = -v[0];
    v[4] = -v[4];
    v[5] = -v[5];
    return v;
  };
  // Over components [first, 6): the vehicle model's translation is not mirror-symmetric (the
  // mirrored pass keeps the camera's direction of travel, tx / tz = direction_x), its
  // rotations are.
  int first = 0;
  auto max_difference = [&](const std::vector<Pose>& a, const std::vector<Pose>& b) {
    double worst = 0;
    for (size_t k = 0; k < a.size(); ++k) {
      const PoseVector va = mirror_of(a[k]), vb = VectorFromPose(b[k]);
      for (int j = first; j < 6; ++j) worst = std::max(worst, std::abs(va[j] - vb[j]));
    }
    return worst;
  };
  for (const MotionModel motion : {MotionModel::kFree, MotionModel::kVehicle}) {
    first = motion == MotionModel::kVehicle ? 3 : 0;
    TrainOptions o = Tiny("unused");
    o.network.motion_model = motion;
    o.network.direction_x = 0.01;
    o.network.direction_y = -0.02;
    o.network.rotation_scale = 0.1;
    o.network.init_forward = 0.0;  // LibTorch's initialisation: outputs far from symmetric
    torch::manual_seed(5);
    Model model(o.network, 5);
    model.train(false);
    torch::NoGradGuard no_grad;
    const auto nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<Pose> plain = CarriedSteps(model, frames, torch::kCPU, nan);
    const std::vector<Pose> plain_m = CarriedSteps(model, mirrored, torch::kCPU, nan);
    const std::vector<Pose> a = CarriedSteps(model, frames, torch::kCPU, centre);
    const std::vector<Pose> b = CarriedSteps(model, mirrored, torch::kCPU, centre);
    ASSERT_EQ(a.size(), 8u);
    EXPECT_LT(max_difference(a, b), 1e-6) << EnumName(motion);
    EXPECT_GT(max_difference(plain, plain_m), 1e-4) << EnumName(motion);
    if (motion ==
        MotionModel::kVehicle) {  // the model's tx, ty from the averaged yaw and forward motion
      for (const Pose& p : a) {
        const PoseVector v = VectorFromPose(p);
        EXPECT_NEAR(v[1], -0.02 * v[2], 1e-9);
        EXPECT_NEAR(v[0], v[2] * (0.01 + 1.0 * v[4]), 1e-9);
      }
    }
    const auto cold_a = ColdSnippets(model, frames, 5, 3, torch::kCPU, centre);
    const auto cold_b = ColdSnippets(model, mirrored, 5, 3, torch::kCPU, centre);
    ASSERT_EQ(cold_a.size(), 5u);
    for (size_t w = 0; w < cold_a.size(); ++w)
      EXPECT_LT(max_difference(cold_a[w], cold_b[w]), 1e-6) << EnumName(motion) << " window " << w;
  }
}

// --lr in the warm-up, then the joint rate: constant, or a half cosine from it to 0 over the
// iterations after the warm-up (a resumed run follows the same curve: it depends on the
// iteration alone).
TEST(TrainOptions, LearningRateFollowsTheWarmUpThenTheSchedule) {
  TrainOptions o;
  o.iterations = 1100;
  o.warmup_iterations = 100;
  o.learning_rate = 1e-3;
  o.learning_rate_after_warmup = 4e-4;
  EXPECT_DOUBLE_EQ(o.LearningRate(0), 1e-3);
  EXPECT_DOUBLE_EQ(o.LearningRate(99), 1e-3);
  EXPECT_DOUBLE_EQ(o.LearningRate(100), 4e-4);
  EXPECT_DOUBLE_EQ(o.LearningRate(1099), 4e-4);
  o.lr_schedule = LrSchedule::kCosine;
  EXPECT_DOUBLE_EQ(o.LearningRate(99), 1e-3);
  EXPECT_DOUBLE_EQ(o.LearningRate(100), 4e-4);
  EXPECT_NEAR(o.LearningRate(600), 2e-4, 1e-12);  // half-way: half the rate
  EXPECT_NEAR(o.LearningRate(350), 4e-4 * (0.5 + 0.5 * std::sqrt(0.5)), 1e-12);
  EXPECT_LT(o.LearningRate(1099), 1e-8);
  EXPECT_GT(o.LearningRate(1099), 0.0);
  for (int64_t i = 101; i < 1100; ++i) EXPECT_LT(o.LearningRate(i), o.LearningRate(i - 1)) << i;
  o.learning_rate_after_warmup = 0.0;  // the joint phase then starts from --lr
  EXPECT_DOUBLE_EQ(o.LearningRate(100), 1e-3);
  o.warmup_iterations = 0;
  EXPECT_DOUBLE_EQ(o.LearningRate(0), 1e-3);
  EXPECT_NEAR(o.LearningRate(550), 5e-4, 1e-12);
}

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

// A fresh run folder appears with the untrained network as last.pt: a run that dies before its
// first checkpoint (here at its first iteration) continues with --resume, from the start.
TEST_F(Trainer, ARunThatDiesBeforeItsFirstCheckpointResumesFromTheStart) {
  TrainOptions o = Tiny("early");
  o.fail_at_iteration = 1;
  testing::ExpectInputError([&] { RunTrain(o); }, "training diverged at iteration 1",
                            File("early/checkpoints/last.pt"));
  EXPECT_EQ(ReadCheckpointRecord(File("early/checkpoints/last.pt")).at("iteration"), 0);
  TrainOptions again = Tiny("early");
  again.resume = true;
  const TrainSummary resumed = RunTrain(again);
  EXPECT_EQ(resumed.first_iteration, 0);
  EXPECT_EQ(resumed.iterations, 6);
  const TrainSummary straight = RunTrain(Tiny("early_straight"));
  const auto a = ReadLog(File("early_straight/log.csv"));
  const auto b = ReadLog(File("early/log.csv"));
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 6u);
  for (size_t i = 0; i < 6; ++i)
    for (size_t c = 2; c < 9; ++c) EXPECT_EQ(a[i][c], b[i][c]) << i << " " << c;
  // --force replaces the old folder only once the new one is whole.
  TrainOptions replace = Tiny("early");
  replace.force = true;
  replace.iterations = 1;
  RunTrain(replace);
  EXPECT_EQ(ReadCheckpointRecord(File("early/checkpoints/last.pt")).at("iteration"), 1);
  EXPECT_EQ(ReadLog(File("early/log.csv")).size(), 1u);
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
  // Before the first iteration (the untrained reading), at 3 and at 6.
  ASSERT_EQ(s.validations.size(), 3u);
  EXPECT_EQ(s.validations[0].iteration, 0);
  for (const auto& v : s.validations) {
    EXPECT_EQ(v.loss_windows, 4u);
    EXPECT_GT(v.windows, 4u);  // the pose metrics use every held-out window
    EXPECT_TRUE(std::isfinite(v.ate));
    EXPECT_TRUE(std::isfinite(v.ate_cold));
    EXPECT_GT(v.baseline_ate, 0.0);
    EXPECT_TRUE(std::isfinite(v.loss));
    // The fixture's drives have dense depth: depth is scored against a constant.
    EXPECT_GT(v.depth_images, 0u);
    EXPECT_TRUE(std::isfinite(v.abs_rel));
    EXPECT_GT(v.abs_rel_constant, 0.0);
  }
  EXPECT_TRUE(fs::exists(s.best_checkpoint));
  // best_depth.pt: the validation after the warm-up with the lowest depth abs_rel.
  ASSERT_FALSE(s.best_depth_checkpoint.empty());
  const ValidationRecord* best_depth = nullptr;
  for (const auto& v : s.validations) {
    if (v.iteration > o.warmup_iterations && (!best_depth || v.abs_rel < best_depth->abs_rel))
      best_depth = &v;
  }
  ASSERT_NE(best_depth, nullptr);
  const nlohmann::json depth_record = ReadCheckpointRecord(s.best_depth_checkpoint);
  EXPECT_EQ(depth_record.at("iteration"), best_depth->iteration);
  EXPECT_DOUBLE_EQ(depth_record.at("best_depth_metric").get<double>(), best_depth->abs_rel);
  EXPECT_EQ(ReadLog(File("validated/validation.csv")).size(), 3u);
  // Disparity histograms: 4 scales per validation, shares summing to 1.
  const auto disparity = ReadLog(File("validated/disparity.csv"));
  ASSERT_EQ(disparity.size(), 12u);
  double shares = 0.0;
  for (size_t c = 4; c < disparity[0].size(); ++c) shares += disparity[0][c];
  EXPECT_NEAR(shares, 1.0, 1e-6);
}

TEST_F(Trainer, BestCheckpointIsChosenOnlyAfterTheWarmUp) {
  TrainOptions o = Tiny("warm");
  o.iterations = 2;
  o.validate_every = 2;
  o.validation_windows = 2;
  o.warmup_iterations = 2;
  RunTrain(o);
  EXPECT_FALSE(fs::exists(File("warm/checkpoints/best.pt")));
  o.run_dir = File("warm_then");
  o.iterations = 3;
  o.validate_every = 3;
  RunTrain(o);
  EXPECT_EQ(ReadCheckpointRecord(File("warm_then/checkpoints/best.pt")).at("iteration"), 3);
}

// --ema: the moving average is what validation reads and best.pt keeps; last.pt holds the
// weights and the average, and a resumed run continues both exactly.
TEST_F(Trainer, AMovingAverageOfTheWeightsIsValidatedKeptAndResumed) {
  auto options = [](const std::string& run, int iterations) {
    TrainOptions o = Tiny(run);
    o.ema = 0.9;
    o.iterations = iterations;
    o.warmup_iterations = 2;
    o.validate_every = 6;  // before the first iteration and at 6: best.pt is iteration 6's
    o.validation_windows = 2;
    return o;
  };
  RunTrain(options("ema", 6));
  RunTrain(options("ema_split", 3));
  TrainOptions resumed = options("ema_split", 6);
  resumed.resume = true;
  RunTrain(resumed);
  auto load = [](const std::string& path, Model* weights, Model* average) {
    const nlohmann::json record = ReadCheckpointRecord(path);
    *weights = Model(NetworkOptionsFromJson(record.at("network"), path), 5);
    *average = Model(weights->options, 5);
    LoadCheckpointInto(path, weights, nullptr, nullptr, torch::kCPU, average);
  };
  auto largest_difference = [](const Model& a, const Model& b) {
    double most = 0.0;
    const auto pa = a.parameters(), pb = b.parameters();
    for (size_t i = 0; i < pa.size(); ++i)
      most = std::max(most, (pa[i] - pb[i]).abs().max().item<double>());
    return most;
  };
  Model weights, average, split_weights, split_average;
  load(File("ema/checkpoints/last.pt"), &weights, &average);
  load(File("ema_split/checkpoints/last.pt"), &split_weights, &split_average);
  EXPECT_GT(largest_difference(weights, average), 1e-6);  // the average is not the weights
  EXPECT_LT(largest_difference(weights, split_weights), 1e-6);
  EXPECT_LT(largest_difference(average, split_average), 1e-6);
  // best.pt (iteration 6, the only validation after the warm-up) holds the average.
  const Model best = LoadModel(File("ema/checkpoints/best.pt"), torch::kCPU);
  EXPECT_EQ(ReadCheckpointRecord(File("ema/checkpoints/best.pt")).at("iteration"), 6);
  EXPECT_EQ(largest_difference(best, average), 0.0);
  // Without --ema no average is stored: reading one gives the weights.
  RunTrain(Tiny("no_ema"));
  load(File("no_ema/checkpoints/last.pt"), &weights, &average);
  EXPECT_EQ(largest_difference(weights, average), 0.0);
}

// --warmup-pose constant: in the warm-up the pose network stays at its initialisation except
// the head's bias (the constant motion it outputs), which learns; after it, everything learns.
TEST_F(Trainer, ConstantWarmUpLearnsOnlyThePoseHeadsBias) {
  TrainOptions o = Tiny("constant_init");
  o.warmup_pose = WarmupPose::kConstant;
  o.warmup_iterations = 3;
  o.iterations = 0;
  RunTrain(o);
  o.run_dir = File("constant_warm");
  o.iterations = 3;
  RunTrain(o);
  o.run_dir = File("constant_after");
  o.iterations = 4;
  RunTrain(o);
  const Model init = LoadModel(File("constant_init/checkpoints/last.pt"), torch::kCPU);
  const Model warm = LoadModel(File("constant_warm/checkpoints/last.pt"), torch::kCPU);
  const Model after = LoadModel(File("constant_after/checkpoints/last.pt"), torch::kCPU);
  const auto p0 = init.pose->named_parameters(), p1 = warm.pose->named_parameters(),
             p2 = after.pose->named_parameters();
  size_t changed_after = 0;
  for (const auto& item : p0) {
    const double warm_change = (p1[item.key()] - item.value()).abs().max().item<double>();
    if (item.key() == "pose_head.bias") {
      // Adam's first steps move every component by about the rate (5e-3).
      EXPECT_GT(warm_change, 1e-3) << item.key();
    } else {
      EXPECT_EQ(warm_change, 0.0) << item.key();
    }
    if ((p2[item.key()] - item.value()).abs().max().item<double>() > 0.0) ++changed_after;
  }
  EXPECT_GT(changed_after, p0.size() / 2);
  EXPECT_GT((warm.depth->parameters()[0] - init.depth->parameters()[0]).abs().max().item<double>(),
            0.0);
  o.network.pose_net = PoseNetMode::kSfmLearner;
  EXPECT_THROW(o.Check(), InputError);
}

// What validation reports is what the evaluator computes from `idvo infer pose`'s files, for
// both readings of the LSTM state: a store of the odometry sequence (every frame kept) is the
// validation store, and the checkpoint of that validation is read out on the same frames.
class TrainerReadout : public Trainer, public ::testing::WithParamInterface<bool> {};

TEST_P(TrainerReadout, ValidationReadingsAgreeWithTheEvaluatorOnTheWrittenFiles) {
  const bool mirror = GetParam();
  if (!std::filesystem::exists(File("odo.h5"))) {
    const CliRun prepare = Idvo({"-q", "prepare", "--odometry", File("odo"), "--sequences", "00",
                                 "--cameras", "2", "--out", File("odo.h5"), "--width", "208",
                                 "--height", "64", "--window", "5", "--keep-static"});
    ASSERT_EQ(prepare.code, 0) << prepare.err;
  }
  const std::string run = mirror ? "readout_mirror" : "readout";
  TrainOptions o = Tiny(run);
  o.mirror_readout = mirror;
  o.val_store = File("odo.h5");
  o.iterations = 3;
  o.validate_every = 3;
  o.validation_windows = 2;
  const TrainSummary s = RunTrain(o);
  ASSERT_EQ(s.validations.size(), 2u);
  const ValidationRecord& v = s.validations.back();
  ASSERT_EQ(v.windows, 20u);  // 24 frames, 5-frame windows
  const std::string ckpt = File(run + "/checkpoints/best.pt");
  ASSERT_EQ(ReadCheckpointRecord(ckpt).at("iteration"), 3);
  for (const std::string state : {"carried", "cold"}) {
    const std::string out = File(run + "_" + state);
    const CliRun infer =
        Idvo({"-q", "infer", "pose", "--checkpoint", ckpt, "--odometry", File("odo"), "--sequences",
              "00", "--out", out, "--snippet-state", state});
    ASSERT_EQ(infer.code, 0) << infer.err;
    const auto provenance = nlohmann::json::parse(testing::ReadAll(out + "/inference.json"));
    EXPECT_EQ(provenance.at("snippet_state"), state);
    EXPECT_EQ(provenance.at("mirror"), mirror);  // --mirror auto: as validated
    const CliRun scored = Idvo({"-q", "evaluate", "pose", "--gt", File("odo/poses/00.txt"),
                                "--pred", out + "/snippets/00", "--json", out + ".json"});
    ASSERT_EQ(scored.code, 0) << scored.err;
    const auto json = nlohmann::json::parse(testing::ReadAll(out + ".json"));
    const double files = json.at("sequences")[0].at("snippet_ate").at("mean").get<double>();
    const double validation = state == "carried" ? v.ate : v.ate_cold;
    // The snippet files hold positions with 6 decimals (TUM lines).
    EXPECT_NEAR(files, validation, 2e-5) << state;
  }
  EXPECT_NE(v.ate, v.ate_cold);  // the two readings are different numbers
}

INSTANTIATE_TEST_SUITE_P(PlainAndMirror, TrainerReadout, ::testing::Bool());

// Every 5-frame window (4 relative poses) of a trajectory as the inertia loss's input
// [W, 4, 6], translations multiplied by `scale`.
torch::Tensor WindowsOf(const std::vector<Pose>& world_from_cam, double scale) {
  std::vector<torch::Tensor> windows;
  for (size_t f = 0; f + 5 <= world_from_cam.size(); ++f) {
    torch::Tensor w = torch::empty({4, 6}, torch::kDouble);
    for (int k = 0; k < 4; ++k) {
      const PoseVector v =
          VectorFromPose(InverseRigid(world_from_cam[f + k]) * world_from_cam[f + k + 1]);
      for (int c = 0; c < 6; ++c) w[k][c] = c < 3 ? scale * v[c] : v[c];
    }
    windows.push_back(w);
  }
  return torch::stack(windows);
}

// The inertia loss is right on true motion: on the ground truth of every KITTI odometry
// sequence and of the generated drives, at global translation scales 0.01, 0.1 and 1, it is at
// most 6 % of its value on the same motion with the saw-tooth speed the paper removes (every
// other step 50 % longer, the others 50 % shorter). Measured: at most 5.2 % (KITTI 00, whose
// pitch and roll noise makes the rotation's jerk exceed j_typ now and then), 0 on the
// generated drives. The untrained network's output is printed
// beside it: it is a smooth, near-constant motion (its inertia loss is ~0, as for any constant
// motion), so it cannot serve as the reference the loss must penalise.
TEST_F(Trainer, InertiaLossIsNearlyFreeOnTrueMotion) {
  IDVO_REQUIRE_SHARED_DATA(data);
  const LossOptions loss;
  const dataset::SnippetStore store(File("train.h5"));
  torch::manual_seed(1);
  TrainOptions o;
  o.size = ModelSize::kTiny;
  o.ApplyPresets();
  Model model(o.network, 5);
  model.train(false);
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> outputs;
  std::vector<std::vector<Pose>> drives;
  for (size_t shot = 0; shot < store.shots().size(); ++shot) {
    const dataset::ShotInfo& info = store.shots()[shot];
    std::vector<torch::Tensor> frames;
    for (size_t i = 0; i < info.size(); ++i)
      frames.push_back(ImageToTensor(store.ReadFrame(shot, i)));
    const torch::Tensor all = torch::stack(frames);
    for (int64_t f = 0; f + 5 <= all.size(0); ++f)
      outputs.push_back(model.pose->forward(all.slice(0, f, f + 5).unsqueeze(0)).poses[0]);
    drives.push_back(info.poses);
  }
  std::printf("inertia loss of the untrained network's output: %.4f over %zu windows\n",
              InertiaLoss(torch::stack(outputs).to(torch::kDouble), loss).loss.item<double>(),
              outputs.size());
  for (int seq = 0; seq <= 10; ++seq) {
    char name[8];
    std::snprintf(name, sizeof(name), "%02d", seq);
    drives.push_back(
        evaluate::ReadTrajectory(data + "/kitti/odometry/poses/" + name + ".txt").world_from_cam);
  }
  for (size_t d = 0; d < drives.size(); ++d) {
    const torch::Tensor truth = WindowsOf(drives[d], 1.0);
    torch::Tensor saw = truth.clone();
    saw.slice(1, 0, 4, 2).slice(2, 0, 3).mul_(1.5);
    saw.slice(1, 1, 4, 2).slice(2, 0, 3).mul_(0.5);
    const double reference = InertiaLoss(saw, loss).loss.item<double>();
    for (double scale : {0.01, 0.1, 1.0}) {
      const double value = InertiaLoss(WindowsOf(drives[d], scale), loss).loss.item<double>();
      if (scale == 1.0)
        std::printf("  trajectory %zu: %.5f (saw-tooth %.4f)\n", d, value, reference);
      EXPECT_LE(value, 0.06 * reference) << "trajectory " << d << " at scale " << scale;
    }
  }
}

// Learning regressions (fixed seeds, no timing) on a store of one 5-frame window with dense
// depth, which is also the validation store: a tiny network must learn what the oracles
// leave it to learn there. Validation runs before the first iteration (the untrained reading)
// and at the end; the margins are stated with what was measured.
class Learning : public Trainer {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();  // its own data, not the Trainer suite's
    ASSERT_EQ(Idvo({"-q", "synth", "--out", File("window"), "--drives", "1", "--test-drives", "0",
                    "--frames", "5", "--width", "416", "--height", "128", "--sensors", "cam2,depth",
                    "--seed", "5"})
                  .code,
              0);
    ASSERT_EQ(Idvo({"-q", "prepare", "--raw", File("window"), "--cameras", "2", "--out",
                    File("window.h5"), "--width", "208", "--height", "64", "--window", "5"})
                  .code,
              0);
  }
  static TrainOptions OneWindow(const std::string& run, int iterations) {
    TrainOptions o = Tiny(run);
    o.store = File("window.h5");
    o.val_store = File("window.h5");
    o.batch = 1;
    o.iterations = iterations;
    o.validate_every = iterations;
    o.augment = false;
    o.learning_rate = 1e-3;
    o.loss.icp_max_points = 128;  // the 3D loss's ICP is most of a tiny network's step
    o.threads = 0;
    return o;
  }
};

// The objective's geometry end to end (sampler, batch, reconstructions, warp): on the true
// depth (metric) the true poses give a lower photometric loss than wrong ones, and on the true
// poses the true depth a lower one than a flat or an inverted depth.
TEST_F(Learning, TrueDepthAndPosesGiveTheLowestPhotometricLoss) {
  const dataset::SnippetStore store(File("window.h5"));
  dataset::SamplerOptions so;
  so.batch = 1;
  so.augment.enabled = false;
  dataset::ShotSampler sampler(store, so);
  const Batch truth = ToBatch(sampler.NextBatch(), torch::kCPU);
  ASSERT_TRUE(truth.depth.defined());
  ASSERT_TRUE(truth.poses.defined());
  TrainOptions to;
  to.size = ModelSize::kTiny;
  to.ApplyPresets();
  Model model(to.network, 5);
  LossOptions o;
  o.depth_norm = DepthNorm::kNone;
  o.dhem = false;
  o.scales = 1;
  ObjectiveMode mode;
  mode.oracle_pose = mode.oracle_depth = true;
  torch::NoGradGuard no_grad;
  auto rec = [&](const Batch& b) {
    const Objective obj = ComputeObjective(model, b, o, mode);
    return obj.term(LossTerm::kRec).item<double>() / 0.5;  // the untrained mask is ~0.5 everywhere
  };
  const double at_truth = rec(truth);
  Batch still = truth, backwards = truth, flat = truth, inverted = truth;
  still.poses = torch::eye(4).expand_as(truth.poses).contiguous();
  backwards.poses = truth.poses.clone();
  backwards.poses.slice(2, 0, 3).select(3, 3).mul_(-1.0);
  const torch::Tensor valid = truth.depth > 0;
  const torch::Tensor mean = truth.depth.sum() / valid.sum();
  flat.depth = torch::where(valid, mean.expand_as(truth.depth), truth.depth);
  inverted.depth = torch::where(valid, mean * mean / truth.depth.clamp_min(1e-3), truth.depth);
  std::printf(
      "photometric L1: truth %.4f, no motion %.4f, backwards %.4f, flat depth %.4f, "
      "inverted depth %.4f\n",
      at_truth, rec(still), rec(backwards), rec(flat), rec(inverted));
  EXPECT_LT(at_truth, 0.8 * rec(still));
  EXPECT_LT(at_truth, 0.8 * rec(backwards));
  EXPECT_LT(at_truth, 0.9 * rec(flat));
  EXPECT_LT(at_truth, 0.9 * rec(inverted));
}

TEST_F(Learning, OraclePoseTeachesDepthToBeatAConstant) {
  TrainOptions o = OneWindow("oracle_pose", 100);
  o.oracle_pose = true;
  const TrainSummary s = RunTrain(o);
  ASSERT_EQ(s.validations.size(), 2u);
  const ValidationRecord& v = s.validations.back();
  std::printf("oracle pose: depth abs_rel %.4f (untrained %.4f, constant %.4f)\n", v.abs_rel,
              s.validations.front().abs_rel, v.abs_rel_constant);
  // Measured: 0.359 against 0.718 for the constant (0.50x) after 100 iterations (0.522, 0.73x,
  // while the metric depth was exp(scale) / disparity and the level term pulled against it).
  EXPECT_LT(v.abs_rel, 0.6 * v.abs_rel_constant);
  // best.pt is chosen on the depth: the pose network it does not train reads out the same ATE.
  nlohmann::json record;
  LoadModel(s.best_checkpoint, torch::kCPU, &record);
  EXPECT_DOUBLE_EQ(record.at("best_metric").get<double>(), v.abs_rel);
  // ...so no second depth checkpoint is written.
  EXPECT_TRUE(s.best_depth_checkpoint.empty());
}

TEST_F(Learning, OracleDepthTeachesThePoseNetworkToBeatItsUntrainedSelf) {
  TrainOptions o = OneWindow("oracle_depth", 100);
  o.oracle_depth = true;
  const TrainSummary s = RunTrain(o);
  ASSERT_EQ(s.validations.size(), 2u);
  const ValidationRecord& untrained = s.validations.front();
  const ValidationRecord& v = s.validations.back();
  std::printf("oracle depth: snippet ATE %.4f (untrained %.4f, mean odometry %.4f)\n", v.ate,
              untrained.ate, v.baseline_ate);
  // Measured: 0.0337 against 0.0539 (0.63x) after 100 iterations.
  EXPECT_LT(v.ate, 0.92 * untrained.ate);
  // Its depth network does not learn: no depth checkpoint is chosen.
  EXPECT_TRUE(s.best_depth_checkpoint.empty());
}

TEST_F(Learning, TheFullObjectiveLowersThePhotometricLoss) {
  TrainOptions o = OneWindow("photometric", 100);
  o.validate_every = 0;
  o.warmup_iterations = 30;
  o.network.explainability = false;  // the L1 then is the photometric error itself
  RunTrain(o);
  const auto rows = ReadLog(File("photometric/log.csv"));
  ASSERT_EQ(rows.size(), 100u);
  double first = 0, last = 0;
  for (size_t i = 0; i < 10; ++i) first += rows[i][4] / 10.0;  // column 4: rec
  for (size_t i = 90; i < 100; ++i) last += rows[i][4] / 10.0;
  std::printf("photometric L1: first 10 %.4f, last 10 %.4f\n", first, last);
  // Measured: 0.355 -> 0.179 (0.50x).
  EXPECT_LT(last, 0.7 * first);
}

TEST_F(Trainer, OracleModesRefuseStoresWithoutTheirTruth) {
  const CliRun prepare =
      Idvo({"-q", "prepare", "--raw", File("raw"), "--out", File("nodepth.h5"), "--width", "208",
            "--height", "64", "--window", "5", "--depth", "none"});
  ASSERT_EQ(prepare.code, 0) << prepare.err;
  TrainOptions o = Tiny("no_depth");
  o.store = File("nodepth.h5");
  o.oracle_depth = true;
  testing::ExpectInputError([&] { RunTrain(o); }, File("nodepth.h5"), "--oracle-depth");
  const CliRun both = Idvo({"train", "--store", File("train.h5"), "--run", File("both"),
                            "--oracle-pose", "--oracle-depth"});
  EXPECT_EQ(both.code, 1);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  // The true depth and a frozen pose network: nothing would learn in the warm-up (this was an
  // internal error from autograd at the first step).
  const CliRun frozen = Idvo({"train", "--store", File("train.h5"), "--run", File("frozen"),
                              "--oracle-depth", "--warmup", "5", "--warmup-pose", "frozen"});
  EXPECT_EQ(frozen.code, 1);
  EXPECT_NE(frozen.err.find("nothing to learn in the warm-up"), std::string::npos) << frozen.err;
  EXPECT_FALSE(fs::exists(File("frozen")));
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

TEST_F(Trainer, RefusesFewerLanesThanTheBatch) {
  TrainOptions o = Tiny("lanes");
  o.lanes = 1;  // batch 2
  testing::ExpectInputError([&] { RunTrain(o); }, "--lanes", "--batch");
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
  EXPECT_EQ(options.at("augmentation").at("max_scale"), 1.15);  // what the sampler was given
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
