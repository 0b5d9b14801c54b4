#include "model/networks.h"

#include "common/error.h"
#include "model/batch.h"
#include "model/objective.h"
#include "model/odometry.h"
#include "model/readout.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace idvo::model {
namespace {

NetworkOptions Tiny(PoseNetMode pose_net = PoseNetMode::kIdvo) {
  NetworkOptions o;
  o.pose_net = pose_net;
  o.width_divisor = 16;
  o.lstm_hidden = 8;
  return o;
}

TEST(SubPixelTransposedConv, EqualsConvTranspose2dForwardAndBackward) {
  torch::manual_seed(8);
  torch::nn::ConvTranspose2d reference(
      torch::nn::ConvTranspose2dOptions(5, 3, 3).stride(2).padding(1).output_padding(1));
  reference->to(torch::kDouble);
  const torch::Tensor x = torch::rand({2, 5, 7, 6}, torch::kDouble).requires_grad_(true);
  const torch::Tensor expected = reference->forward(x);
  const torch::Tensor mine = SubPixelTransposedConv(x, reference->weight, reference->bias);
  ASSERT_EQ(mine.sizes(), expected.sizes());
  EXPECT_LT((mine - expected).abs().max().item<double>(), 1e-12);
  const torch::Tensor g = torch::rand_like(expected);
  const auto grads_expected = torch::autograd::grad({expected}, {x, reference->weight}, {g});
  const auto grads_mine = torch::autograd::grad({mine}, {x, reference->weight}, {g});
  EXPECT_LT((grads_expected[0] - grads_mine[0]).abs().max().item<double>(), 1e-12);
  EXPECT_LT((grads_expected[1] - grads_mine[1]).abs().max().item<double>(), 1e-12);
}

TEST(DispNet, GivesFourDisparityScalesInRange) {
  torch::manual_seed(3);
  DispNet net(Tiny());
  // 100 x 150 is not a multiple of 128: the up-convolutions are cropped to the skips.
  const auto disparities = net->forward(torch::rand({2, 3, 100, 150}) * 2 - 1);
  ASSERT_EQ(disparities.size(), 4u);
  const int64_t heights[] = {100, 50, 25, 13};
  const int64_t widths[] = {150, 75, 38, 19};
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(disparities[s].sizes(), (std::vector<int64_t>{2, 1, heights[s], widths[s]})) << s;
    EXPECT_GE(disparities[s].min().item<double>(), 0.01);
    EXPECT_LE(disparities[s].max().item<double>(), 10.01);
  }
}

TEST(DispNet, HasThePapersParameterCountAtFullWidth) {
  NetworkOptions o;
  DispNet net(o);
  // SfMLearner's DispNetS has ~31.6 M parameters (protocols §5).
  EXPECT_NEAR(CountParameters(*net) / 1e6, 31.6, 0.1);
}

TEST(PoseNet, RcnnGivesOnePosePerPairAndMasksPerReconstruction) {
  torch::manual_seed(4);
  PoseNet net(Tiny(), 5);
  const PoseOutput out = net->forward(torch::rand({3, 5, 3, 64, 96}) * 2 - 1);
  EXPECT_EQ(out.poses.sizes(), (std::vector<int64_t>{3, 4, 6}));
  ASSERT_EQ(out.masks.size(), 4u);
  for (int s = 0; s < 4; ++s) {
    EXPECT_EQ(out.masks[s].sizes(), (std::vector<int64_t>{3, 8, 64 >> s, 96 >> s})) << s;
  }
  EXPECT_EQ(out.state.h.sizes(), (std::vector<int64_t>{2, 3, 8}));
}

// --pose-width-divisor: the pose network's channels follow their own divisor (0: the depth
// network's); DispNet keeps width_divisor's.
TEST(PoseNet, ItsOwnWidthDivisorSetsItsChannelsAlone) {
  NetworkOptions narrow = Tiny();
  NetworkOptions wide = Tiny();
  wide.pose_width_divisor = 2;  // conv5 256 / 2 = 128 channels against 16 (kMinPoseChannels)
  NetworkOptions same = Tiny();
  same.pose_width_divisor = same.width_divisor;
  const int64_t narrow_count = CountParameters(*PoseNet(narrow, 5));
  EXPECT_EQ(CountParameters(*PoseNet(same, 5)), narrow_count);
  PoseNet wide_net(wide, 5);
  EXPECT_GT(CountParameters(*wide_net), 2 * narrow_count);
  EXPECT_EQ(CountParameters(*DispNet(wide)), CountParameters(*DispNet(narrow)));
  const PoseOutput out = wide_net->forward(torch::rand({2, 5, 3, 64, 96}) * 2 - 1);
  EXPECT_EQ(out.poses.sizes(), (std::vector<int64_t>{2, 4, 6}));
}

TEST(PoseNet, CarriedLstmStateChangesTheNextWindowsPoses) {
  torch::manual_seed(5);
  PoseNet net(Tiny(), 3);
  const torch::Tensor first = torch::rand({1, 3, 3, 64, 96}) * 2 - 1;
  const torch::Tensor second = torch::rand({1, 3, 3, 64, 96}) * 2 - 1;
  const PoseOutput a = net->forward(first);
  const PoseOutput fresh = net->forward(second);
  const PoseOutput carried = net->forward(second, a.state);
  EXPECT_GT((fresh.poses - carried.poses).abs().max().item<double>(), 1e-7);
  // Running both windows as one sequence of pairs equals carrying the state across: the
  // state is the LSTM's, not a copy of something else.
  PoseNet joint(Tiny(), 5);
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < net->parameters().size(); ++i)
    joint->parameters()[i].copy_(net->parameters()[i]);
  const torch::Tensor five = torch::cat({first, second.slice(1, 1, 3)}, 1);
  // Pairs of the joint window: (0,1), (1,2) from `first`, then (2,3), (3,4) = second's pairs
  // only if second starts where first ends; make it so.
  const torch::Tensor second_continuing =
      torch::cat({first.slice(1, 2, 3), second.slice(1, 1, 3)}, 1);
  const PoseOutput carried2 = net->forward(second_continuing, a.state);
  const PoseOutput whole = joint->forward(five);
  EXPECT_LT((whole.poses.slice(1, 2, 4) - carried2.poses).abs().max().item<double>(), 1e-6);
}

// Inference encodes every pair once and runs the recurrence on the shared features
// (model/readout.h): the two halves give forward()'s poses and state, with and without the RCNN,
// and the readouts built on them equal reading every window (or chunk) through forward().
TEST(PoseNet, PairFeaturesAndTheRecurrenceGiveForwardsPoses) {
  torch::manual_seed(9);
  torch::NoGradGuard no_grad;
  for (const bool rcnn : {true, false}) {
    NetworkOptions o = Tiny();
    o.rcnn = rcnn;
    PoseNet net(o, 5);
    net->eval();
    const torch::Tensor frames = torch::rand({2, 5, 3, 64, 96}) * 2 - 1;
    const PoseOutput whole = net->forward(frames);
    const PoseOutput halves = net->FromPairFeatures(net->PairFeatures(frames));
    EXPECT_LT((whole.poses - halves.poses).abs().max().item<double>(), 1e-6) << rcnn;
    if (rcnn) {
      EXPECT_LT((whole.state.h - halves.state.h).abs().max().item<double>(), 1e-6);
      const PoseOutput next = net->forward(frames, whole.state);
      const PoseOutput next_halves = net->FromPairFeatures(net->PairFeatures(frames), halves.state);
      EXPECT_LT((next.poses - next_halves.poses).abs().max().item<double>(), 1e-6);
    }
  }
  EXPECT_THROW(
      PoseNet(Tiny(PoseNetMode::kSfmLearner), 3)->PairFeatures(torch::rand({1, 3, 3, 64, 96})),
      c10::Error);
}

TEST(PoseNet, SharedFeatureReadoutsEqualWindowByWindowReadouts) {
  torch::manual_seed(10);
  torch::NoGradGuard no_grad;
  Model model(Tiny(), 3);
  model.train(false);
  const int64_t n = 23;  // 22 pairs: chunks of 2 pairs and encoder passes of 16 both left over
  const torch::Tensor frames = torch::rand({n, 3, 64, 96}) * 2 - 1;
  const int window = 5;
  for (const double cx : {std::numeric_limits<double>::quiet_NaN(), 40.5}) {
    const torch::Tensor input = std::isfinite(cx) ? MirrorFrames(frames, cx) : frames;
    // Cold: every snippet through forward() on its own.
    const std::vector<std::vector<Pose>> cold =
        ColdSnippets(model, frames, window, 4, torch::kCPU, cx);
    ASSERT_EQ(cold.size(), static_cast<size_t>(n - window + 1));
    // Carried: chunks of the training window's frames, overlapping by one, the state carried.
    const std::vector<Pose> carried = CarriedSteps(model, frames, torch::kCPU, cx);
    ASSERT_EQ(carried.size(), static_cast<size_t>(n - 1));
    if (std::isfinite(cx)) continue;  // the mirror's mean is checked by the readout tests
    for (int64_t f = 0; f + window <= n; ++f) {
      const torch::Tensor poses =
          model.pose->forward(input.slice(0, f, f + window).unsqueeze(0)).poses[0];
      const std::vector<Pose> expected = WindowTrajectory(PoseNetMode::kIdvo, PoseRows(poses));
      for (int k = 0; k < window; ++k)
        EXPECT_LT((expected[k].matrix() - cold[f][k].matrix()).cwiseAbs().maxCoeff(), 1e-6)
            << "snippet " << f << " pose " << k;
    }
    LstmState state;
    int64_t pair = 0;
    for (int64_t first = 0; first + 1 < n; first += 2) {
      const int64_t last = std::min(n - 1, first + 2);
      const PoseOutput p = model.pose->forward(input.slice(0, first, last + 1).unsqueeze(0), state);
      state = p.state;
      for (const PoseVector& row : PoseRows(p.poses[0])) {
        EXPECT_LT((PoseFromVector(row).matrix() - carried[pair].matrix()).cwiseAbs().maxCoeff(),
                  1e-6)
            << "pair " << pair;
        ++pair;
      }
    }
    EXPECT_EQ(pair, n - 1);
  }
}

TEST(PoseNet, NoRcnnAndSfmlearnerShapes) {
  torch::manual_seed(6);
  NetworkOptions conv = Tiny();
  conv.rcnn = false;
  PoseNet pointwise(conv, 5);
  EXPECT_EQ(pointwise->forward(torch::rand({2, 5, 3, 64, 96})).poses.sizes(),
            (std::vector<int64_t>{2, 4, 6}));
  PoseNet snippet(Tiny(PoseNetMode::kSfmLearner), 3);
  const PoseOutput out = snippet->forward(torch::rand({2, 3, 3, 128, 192}));
  EXPECT_EQ(out.poses.sizes(), (std::vector<int64_t>{2, 2, 6}));
  EXPECT_EQ(out.masks[0].sizes(), (std::vector<int64_t>{2, 2, 128, 192}));
  EXPECT_FALSE(out.state.defined());
}

// The head's outputs are multiplied by translation_scale and rotation_scale (SfMLearner: 0.01
// both), the initial forward motion is init_forward whatever the scale, and checkpoints
// written before the scales existed read as 0.01.
TEST(PoseNet, OutputScalesMultiplyTheHeadsTranslationAndRotation) {
  for (const PoseNetMode net : {PoseNetMode::kIdvo, PoseNetMode::kSfmLearner}) {
    NetworkOptions base = Tiny(net);
    base.init_forward = 0.0;
    NetworkOptions scaled = base;
    scaled.translation_scale = 0.02;
    scaled.rotation_scale = 0.1;
    torch::manual_seed(7);
    PoseNet a(base, 3);
    torch::manual_seed(7);
    PoseNet b(scaled, 3);
    const torch::Tensor x = torch::rand({2, 3, 3, 128, 192}) * 2 - 1;
    torch::NoGradGuard no_grad;
    const torch::Tensor pa = a->forward(x).poses, pb = b->forward(x).poses;
    EXPECT_GT(pa.abs().max().item<double>(), 1e-6) << net;
    EXPECT_TRUE(torch::allclose(pb.slice(2, 0, 3), 2.0 * pa.slice(2, 0, 3), 1e-5, 1e-9)) << net;
    EXPECT_TRUE(torch::allclose(pb.slice(2, 3, 6), 10.0 * pa.slice(2, 3, 6), 1e-5, 1e-9)) << net;
  }
  NetworkOptions forward = Tiny();
  forward.translation_scale = 0.1;
  PoseNet net(forward, 3);
  const torch::Tensor bias = net->named_parameters()["pose_head.bias"];
  EXPECT_NEAR(bias[2].item<double>() * 0.1, forward.init_forward, 1e-7);
  EXPECT_EQ(bias.abs().sum().item<double>(), bias[2].abs().item<double>());

  nlohmann::json old = ToJson(forward);
  EXPECT_EQ(NetworkOptionsFromJson(old, "test").translation_scale, 0.1);
  old.erase("translation_scale");
  old.erase("rotation_scale");
  const NetworkOptions read = NetworkOptionsFromJson(old, "test");
  EXPECT_EQ(read.translation_scale, 0.01);
  EXPECT_EQ(read.rotation_scale, 0.01);
  forward.rotation_scale = 0.0;
  EXPECT_THROW(forward.Check(), InputError);
}

// --pose-norm group: every encoder convolution is followed by a group normalisation (its
// output has zero mean and unit variance per group, whatever the input's scale), the shapes
// and the head's initial motion are unchanged, and older options read as "none".
TEST(PoseNet, GroupNormNormalisesEveryEncoderLayerAndKeepsTheOutputs) {
  NetworkOptions o = Tiny();
  o.pose_norm = PoseNorm::kGroup;
  torch::manual_seed(4);
  PoseNet net(o, 5);
  int norms = 0;
  for (const auto& m : net->modules(false))
    if (m->as<torch::nn::GroupNormImpl>() != nullptr) ++norms;
  EXPECT_EQ(norms, 5);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::rand({2, 5, 3, 64, 96}) * 2 - 1;
  const PoseOutput out = net->forward(x);
  EXPECT_EQ(out.poses.sizes(), (std::vector<int64_t>{2, 4, 6}));
  // A brighter, higher-contrast input gives the same poses: each layer is normalised.
  const PoseOutput scaled = net->forward(x * 3.0);
  EXPECT_TRUE(torch::allclose(out.poses, scaled.poses, 1e-3, 1e-6));
  // Without the norm the same scaling changes them.
  NetworkOptions plain = Tiny();
  torch::manual_seed(4);
  PoseNet reference(plain, 5);
  EXPECT_FALSE(
      torch::allclose(reference->forward(x).poses, reference->forward(x * 3.0).poses, 1e-3, 1e-6));

  nlohmann::json record = ToJson(o);
  EXPECT_EQ(NetworkOptionsFromJson(record, "test").pose_norm, PoseNorm::kGroup);
  record.erase("pose_norm");
  EXPECT_EQ(NetworkOptionsFromJson(record, "test").pose_norm, PoseNorm::kNone);
}

// The head's bias starts the constant motion along the direction of travel.
TEST(PoseNet, InitialMotionFollowsTheDirectionOfTravel) {
  NetworkOptions o = Tiny();
  o.direction_x = -0.01;
  o.direction_y = -0.02;
  PoseNet net(o, 3);
  const torch::Tensor bias = net->named_parameters()["pose_head.bias"];
  const double scale = o.translation_scale;
  EXPECT_NEAR(bias[0].item<double>() * scale, -0.01 * o.init_forward, 1e-8);
  EXPECT_NEAR(bias[1].item<double>() * scale, -0.02 * o.init_forward, 1e-8);
  EXPECT_NEAR(bias[2].item<double>() * scale, o.init_forward, 1e-8);
  EXPECT_EQ(bias.slice(0, 3, 6).abs().sum().item<double>(), 0.0);
}

// The vehicle motion model: the free network's forward translation and rotations unchanged,
// tx = tz (direction_x + k yaw) and ty = tz direction_y; stored and read with the checkpoint.
TEST(PoseNet, VehicleModelTiesTheTranslationToTheForwardMotionAndYaw) {
  NetworkOptions free = Tiny();
  free.init_forward = 0.0;
  free.rotation_scale = 0.1;
  NetworkOptions vehicle = free;
  vehicle.motion_model = MotionModel::kVehicle;
  vehicle.direction_x = 0.003;
  vehicle.direction_y = -0.019;
  vehicle.vehicle_lateral = 1.5;
  torch::manual_seed(3);
  PoseNet a(free, 3);
  torch::manual_seed(3);
  PoseNet b(vehicle, 3);
  const torch::Tensor x = torch::rand({2, 3, 3, 128, 192}) * 2 - 1;
  torch::NoGradGuard no_grad;
  const torch::Tensor pa = a->forward(x).poses.to(torch::kDouble);
  const torch::Tensor pb = b->forward(x).poses.to(torch::kDouble);
  ASSERT_EQ(pb.sizes(), pa.sizes());
  EXPECT_TRUE(torch::allclose(pb.slice(2, 2, 6), pa.slice(2, 2, 6)));
  const torch::Tensor tz = pa.select(2, 2), yaw = pa.select(2, 4);
  EXPECT_GT(yaw.abs().max().item<double>(), 1e-6);
  EXPECT_TRUE(torch::allclose(pb.select(2, 0), tz * (0.003 + 1.5 * yaw), 1e-5, 1e-9));
  EXPECT_TRUE(torch::allclose(pb.select(2, 1), tz * -0.019, 1e-5, 1e-9));
  EXPECT_FALSE(torch::allclose(pb.select(2, 0), pa.select(2, 0)));

  const NetworkOptions read = NetworkOptionsFromJson(ToJson(vehicle), "test");
  EXPECT_EQ(read.motion_model, MotionModel::kVehicle);
  EXPECT_EQ(read.vehicle_lateral, 1.5);
  EXPECT_EQ(read.direction_y, -0.019);
  nlohmann::json old = ToJson(vehicle);
  for (const char* key : {"motion_model", "vehicle_lateral", "direction_x", "direction_y"})
    old.erase(key);
  const NetworkOptions before = NetworkOptionsFromJson(old, "test");
  EXPECT_EQ(before.motion_model, MotionModel::kFree);
  EXPECT_EQ(before.direction_x, 0.0);
  EXPECT_EQ(before.direction_y, 0.0);
  vehicle.pose_net = PoseNetMode::kSfmLearner;
  EXPECT_THROW(vehicle.Check(), InputError);
  // An unknown name cannot be set; in a record it is refused with the valid ones.
  nlohmann::json unknown = ToJson(Tiny());
  unknown["motion_model"] = "bicycle";
  testing::ExpectInputError([&] { NetworkOptionsFromJson(unknown, "ckpt.pt"); }, "ckpt.pt",
                            "free or vehicle");
}

}  // namespace
}  // namespace idvo::model
