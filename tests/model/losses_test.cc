#include "model/losses.h"

#include "model/objective.h"
#include "model/warp.h"

#include <gtest/gtest.h>

#include <functional>

namespace idvo::model {
namespace {

// Windows of relative poses with motion along z only: [1, P, 6].
torch::Tensor Forward(std::vector<double> metres, std::vector<double> yaw = {}) {
  torch::Tensor poses = torch::zeros({1, static_cast<int64_t>(metres.size()), 6}, torch::kDouble);
  for (size_t i = 0; i < metres.size(); ++i) {
    poses[0][i][2] = metres[i];
    if (!yaw.empty()) poses[0][i][4] = yaw[i];
  }
  return poses;
}

TEST(InertiaLoss, IsZeroBelowTheTypicalValues) {
  LossOptions o;
  // A gentle speed-up: 1 % per frame, far below a_typ = 2 (per frame^2), no jerk.
  torch::Tensor poses = Forward({1.0, 1.01, 1.02}).requires_grad_(true);
  const InertiaTerms t = InertiaLoss(poses, o);
  EXPECT_NEAR(t.acceleration[0][0].item<double>(), 0.01 / 1.01, 1e-9);
  EXPECT_NEAR(t.jerk[0][0].item<double>(), 0.0, 1e-9);
  EXPECT_EQ(t.loss.item<double>(), 0.0);
  t.loss.backward();
  EXPECT_EQ(poses.grad().abs().max().item<double>(), 0.0);
}

TEST(InertiaLoss, HasTheHandComputedValueAboveThem) {
  LossOptions o;
  // Steps 0.5, 3.5, 2.0 (mean 2, scaled to the 1 m mean step: 0.25, 1.75, 1.0) with the yaw
  // per frame 0, 0.03, 0.03 rad: a = 1.5 + 100 * 0.03 = 4.5 and -0.75, j = -5.25.
  torch::Tensor poses = Forward({0.5, 3.5, 2.0}, {0.0, 0.03, 0.03}).requires_grad_(true);
  const InertiaTerms t = InertiaLoss(poses, o);
  EXPECT_NEAR(t.acceleration[0][0].item<double>(), 4.5, 1e-9);
  EXPECT_NEAR(t.acceleration[0][1].item<double>(), -0.75, 1e-9);
  EXPECT_NEAR(t.jerk[0][0].item<double>(), -5.25, 1e-9);
  const double expected = (4.5 - 2.0) / 4.5 + (5.25 - 0.5) / 5.25;
  EXPECT_NEAR(t.loss.item<double>(), expected, 1e-9);
  t.loss.backward();
  // The loss pulls the yaw change back (the second pair's yaw), the direction of smoothness.
  EXPECT_GT(poses.grad()[0][1][4].item<double>(), 0.0);
}

TEST(InertiaLoss, WeighsTheAngularChangeByChi) {
  LossOptions o;
  // Constant speed; yaw 0 then 0.01 rad per frame: a = chi * 0.01 = 1 (per frame^2).
  const InertiaTerms t = InertiaLoss(Forward({1.0, 1.0}, {0.0, 0.01}), o);
  EXPECT_NEAR(t.acceleration[0][0].item<double>(), 1.0, 1e-9);
  o.chi = 300.0;
  EXPECT_NEAR(InertiaLoss(Forward({1.0, 1.0}, {0.0, 0.01}), o).acceleration[0][0].item<double>(),
              3.0, 1e-9);
}

TEST(InertiaLoss, IsInvariantToTheGlobalScaleOfTranslation) {
  LossOptions o;
  o.a_typ = 0.3;  // so that every term is active
  o.j_typ = 0.1;
  torch::manual_seed(5);
  const torch::Tensor poses = torch::rand({3, 4, 6}, torch::kDouble) * 0.5;
  const double reference = InertiaLoss(poses, o).loss.item<double>();
  ASSERT_GT(reference, 0.1);
  for (double scale : {0.01, 0.1, 1.0, 30.0}) {
    torch::Tensor scaled = poses.clone();
    scaled.slice(2, 0, 3).mul_(scale);
    scaled.requires_grad_(true);
    const torch::Tensor loss = InertiaLoss(scaled, o).loss;
    EXPECT_NEAR(loss.item<double>(), reference, 1e-9 * reference) << "scale " << scale;
    // No gradient along the scale: d/ds L(s t) = sum(grad . t) = 0.
    loss.backward();
    const double along =
        (scaled.grad().slice(2, 0, 3) * scaled.detach().slice(2, 0, 3)).sum().item<double>();
    EXPECT_NEAR(along, 0.0, 1e-9) << "scale " << scale;
  }
}

TEST(InertiaLoss, SawToothSpeedCostsMoreThanASmoothOneWithTheSameMean) {
  LossOptions o;
  const double saw = InertiaLoss(Forward({0.7, 1.3, 0.7, 1.3}), o).loss.item<double>();
  const double smooth = InertiaLoss(Forward({0.85, 0.95, 1.05, 1.15}), o).loss.item<double>();
  const double constant = InertiaLoss(Forward({1.0, 1.0, 1.0, 1.0}), o).loss.item<double>();
  EXPECT_GT(saw, 0.5);  // each jerk of 1.2 > 0.5 costs (1.2 - 0.5) / 1.2
  EXPECT_NEAR(saw, 2 * (1.2 - 0.5) / 1.2, 1e-9);
  EXPECT_EQ(smooth, 0.0);
  EXPECT_EQ(constant, 0.0);
}

// Central differences against autograd for every input entry.
void ExpectGradientsMatch(const std::function<torch::Tensor(const torch::Tensor&)>& f,
                          torch::Tensor x, double eps, double tolerance) {
  x = x.clone().to(torch::kDouble).requires_grad_(true);
  f(x).backward();
  const torch::Tensor analytic = x.grad().clone();
  torch::NoGradGuard no_grad;
  torch::Tensor flat = x.detach().clone().view(-1);
  for (int64_t i = 0; i < flat.numel(); ++i) {
    const double keep = flat[i].item<double>();
    flat[i] = keep + eps;
    const double plus = f(flat.view(x.sizes())).item<double>();
    flat[i] = keep - eps;
    const double minus = f(flat.view(x.sizes())).item<double>();
    flat[i] = keep;
    const double numeric = (plus - minus) / (2 * eps);
    EXPECT_NEAR(analytic.view(-1)[i].item<double>(), numeric, tolerance) << "entry " << i;
  }
}

TEST(InertiaLoss, GradientMatchesNumericDifferences) {
  LossOptions o;
  torch::manual_seed(2);
  o.a_typ = 0.2;  // every hinge active, none at its kink
  o.j_typ = 0.05;
  const torch::Tensor poses = torch::rand({2, 4, 6}, torch::kDouble) * 0.3;
  ExpectGradientsMatch([&](const torch::Tensor& p) { return InertiaLoss(p, o).loss; }, poses, 1e-7,
                       1e-5);
}

TEST(Ssim, IsOneForIdenticalImagesAndGradientMatches) {
  torch::manual_seed(3);
  const torch::Tensor x = torch::rand({1, 2, 6, 7}, torch::kDouble) * 2 - 1;
  EXPECT_NEAR(Ssim(x, x).min().item<double>(), 1.0, 1e-9);
  const torch::Tensor y = torch::rand({1, 2, 6, 7}, torch::kDouble) * 2 - 1;
  ExpectGradientsMatch([&](const torch::Tensor& a) { return (1 - Ssim(a, y)).mean(); }, x, 1e-6,
                       1e-6);
}

TEST(SecondOrderSmoothness, IsZeroOnAPlaneAndGradientMatches) {
  const torch::Tensor plane = (torch::arange(5, torch::kDouble).view({1, 1, 5, 1}) +
                               2 * torch::arange(6, torch::kDouble).view({1, 1, 1, 6}));
  EXPECT_NEAR(SecondOrderSmoothness(plane).item<double>(), 0.0, 1e-12);
  torch::manual_seed(4);
  ExpectGradientsMatch(SecondOrderSmoothness, torch::rand({1, 1, 5, 6}, torch::kDouble), 1e-7,
                       1e-6);
}

// The photometric term through the warp: its gradient with respect to the pose vector and
// the depth matches numeric differences (bilinear sampling is smooth away from pixel
// centres, which random values avoid).
TEST(Warp, PhotometricGradientMatchesNumericDifferences) {
  torch::manual_seed(5);
  const torch::Tensor source = torch::rand({1, 1, 8, 9}, torch::kDouble);
  const torch::Tensor target = torch::rand({1, 1, 8, 9}, torch::kDouble);
  const torch::Tensor k =
      torch::tensor({{{7.0, 0.0, 4.0}, {0.0, 7.0, 3.5}, {0.0, 0.0, 1.0}}}, torch::kDouble);
  const torch::Tensor depth = 3.0 + torch::rand({1, 1, 8, 9}, torch::kDouble);
  const torch::Tensor pose =
      torch::tensor({{0.05, -0.03, 0.1, 0.01, -0.02, 0.015}}, torch::kDouble);
  auto loss_of_pose = [&](const torch::Tensor& p) {
    const WarpResult w = Warp(source, depth, PoseVectorToMatrix(p), k);
    return ((w.image - target).abs() * w.valid).mean();
  };
  ExpectGradientsMatch(loss_of_pose, pose, 1e-7, 1e-5);
  auto loss_of_depth = [&](const torch::Tensor& d) {
    const WarpResult w = Warp(source, d, PoseVectorToMatrix(pose), k);
    return ((w.image - target).pow(2) * w.valid).mean();
  };
  ExpectGradientsMatch(loss_of_depth, depth, 1e-7, 1e-5);
}

TEST(DhemMasks, BlockTheBandsAtEveryScale) {
  LossOptions o;
  const torch::Tensor k =
      torch::tensor({{{241.7, 0.0, 204.2}, {0.0, 246.3, 59.4}, {0.0, 0.0, 1.0}}});
  // Forward 1 m at 12 m median depth: the target reconstructed from the later frame.
  torch::Tensor target_from_source = torch::eye(4).unsqueeze(0);
  target_from_source[0][2][3] = 1.0;
  const torch::Tensor s_from_t = InverseRigid(target_from_source);
  const auto bands = DhemBands(s_from_t, k, torch::tensor({12.0}), 416, 128, o);
  const torch::Tensor full = DhemMasks(bands, 416, 128, 128, 416, torch::kFloat);
  const torch::Tensor half = DhemMasks(bands, 416, 128, 64, 208, torch::kFloat);
  const double blocked_full = 1.0 - full.mean().item<double>();
  const double blocked_half = 1.0 - half.mean().item<double>();
  EXPECT_GT(blocked_full, 0.05);
  EXPECT_NEAR(blocked_full, blocked_half, 0.03);
  EXPECT_EQ(full[0][0][64][0].item<float>(), 0.0f);    // left band
  EXPECT_EQ(full[0][0][64][208].item<float>(), 1.0f);  // centre kept
  const torch::Tensor none =
      DhemMasks(DhemBands(torch::eye(4).unsqueeze(0), k, torch::tensor({12.0}), 416, 128, o), 416,
                128, 128, 416, torch::kFloat);
  EXPECT_EQ(none.min().item<float>(), 1.0f);
}

// The 3D loss is smallest at the true motion, and one gradient step on a wrong motion moves
// it towards the truth.
TEST(PointCloudAlignmentLoss, PullsTheMotionTowardsTheTruth) {
  LossOptions o;
  o.icp_iterations = 5;
  const torch::Tensor k =
      torch::tensor({{{40.0, 0.0, 29.5}, {0.0, 40.0, 19.5}, {0.0, 0.0, 1.0}}}, torch::kDouble);
  const auto u = torch::arange(60, torch::kDouble).view({1, 1, 1, 60});
  const auto v = torch::arange(40, torch::kDouble).view({1, 1, 40, 1});
  const torch::Tensor depth = 5.0 + 0.6 * torch::sin(u * 0.2) * torch::cos(v * 0.25);
  const torch::Tensor points = BackProject(depth, k);
  // The same surface seen from the source: target = identity motion of the same cloud.
  const torch::Tensor truth = torch::zeros({1, 6}, torch::kDouble);
  const double at_truth =
      PointCloudAlignmentLoss(points, points, PoseVectorToMatrix(truth), k, o).item<double>();
  torch::Tensor wrong =
      torch::tensor({{0.05, 0.0, 0.08, 0.0, 0.01, 0.0}}, torch::kDouble).requires_grad_(true);
  const torch::Tensor loss =
      PointCloudAlignmentLoss(points, points, PoseVectorToMatrix(wrong), k, o);
  EXPECT_LT(at_truth, 1e-6);
  EXPECT_GT(loss.item<double>(), 10 * at_truth + 1e-3);
  loss.backward();
  const torch::Tensor g = wrong.grad();
  // Descending the gradient reduces the translation error.
  EXPECT_GT(g[0][0].item<double>(), 0.0);
  EXPECT_GT(g[0][2].item<double>(), 0.0);
}

TEST(EdgeAwareSmoothness, IsZeroOnAConstantMapScaleFreeAndWeakerAtImageEdges) {
  const torch::Tensor image = torch::zeros({1, 3, 8, 8}, torch::kDouble);
  EXPECT_EQ(
      EdgeAwareSmoothness(torch::full({1, 1, 8, 8}, 3.0, torch::kDouble), image).item<double>(),
      0.0);
  torch::manual_seed(4);
  const torch::Tensor d = 1.0 + torch::rand({1, 1, 8, 8}, torch::kDouble);
  const double plain = EdgeAwareSmoothness(d, image).item<double>();
  EXPECT_NEAR(EdgeAwareSmoothness(7.0 * d, image).item<double>(), plain, 1e-6 * plain);
  // A textured image lowers the penalty of the same disparity.
  const torch::Tensor textured = torch::rand({1, 3, 8, 8}, torch::kDouble) * 2.0 - 1.0;
  EXPECT_LT(EdgeAwareSmoothness(d, textured).item<double>(), plain);
}

namespace {

// A DispNet and pose network small enough for the objective's tests.
NetworkOptions TinyNetwork() {
  NetworkOptions n;
  n.width_divisor = 16;
  n.lstm_hidden = 16;
  return n;
}

// A random 3-frame batch with true poses (forward motion) and depth, for the objective's tests.
Batch TruthBatch(int64_t h, int64_t w) {
  Batch batch;
  batch.frames = torch::rand({2, 3, 3, h, w}) * 2.0 - 1.0;
  batch.intrinsics = torch::tensor({{30.0f, 0.0f, 31.5f}, {0.0f, 30.0f, 15.5f}, {0.0f, 0.0f, 1.0f}})
                         .expand({2, 3, 3});
  batch.dt_s = torch::full({2, 2}, 0.1f);
  batch.poses = torch::eye(4).expand({2, 3, 4, 4}).clone();
  for (int64_t k = 0; k < 3; ++k) batch.poses.select(1, k)[0][2][3] = 0.8 * k;  // z forward
  for (int64_t k = 0; k < 3; ++k) batch.poses.select(1, k)[1][2][3] = 1.1 * k;
  batch.depth = 4.0 + 20.0 * torch::rand({2, 3, 1, h, w});
  return batch;
}

}  // namespace

// The photometric and 3D terms see depth through NormaliseDepth: multiplying every depth map by
// one factor changes none of them ("mean", "disparity"), while metric depth ("none") does.
TEST(Objective, PhotometricAnd3dTermsAreInvariantToTheScaleOfDepth) {
  torch::manual_seed(6);
  Model model(TinyNetwork(), 3);
  Batch batch;
  const int64_t h = 32, w = 64;
  batch.frames = torch::rand({2, 3, 3, h, w}) * 2.0 - 1.0;
  batch.intrinsics = torch::tensor({{30.0f, 0.0f, 31.5f}, {0.0f, 30.0f, 15.5f}, {0.0f, 0.0f, 1.0f}})
                         .expand({2, 3, 3});
  batch.dt_s = torch::full({2, 2}, 0.1f);
  const torch::Tensor depth = 4.0 + 20.0 * torch::rand({2, 3, 1, h, w});
  ObjectiveMode mode;
  mode.oracle_depth = true;
  LossOptions o;
  o.dhem = false;
  auto terms = [&](double scale, DepthNorm norm) {
    o.depth_norm = norm;
    batch.depth = depth * scale;
    torch::NoGradGuard no_grad;
    const Objective obj = ComputeObjective(model, batch, o, mode);
    return std::vector<double>{obj.term(LossTerm::kRec).item<double>(),
                               obj.term(LossTerm::kSsim).item<double>(),
                               obj.term(LossTerm::k3d).item<double>()};
  };
  for (const DepthNorm norm : {DepthNorm::kMean, DepthNorm::kDisparity}) {
    const std::vector<double> reference = terms(1.0, norm);
    ASSERT_GT(reference[0], 0.0);
    ASSERT_GT(reference[2], 0.0);
    for (double scale : {0.01, 0.1, 10.0}) {
      const std::vector<double> scaled = terms(scale, norm);
      for (size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(scaled[i], reference[i], 1e-4 * reference[i])
            << EnumName(norm) << " term " << i << " x" << scale;
      }
    }
  }
  const std::vector<double> metric = terms(1.0, DepthNorm::kNone),
                            metric_scaled = terms(0.1, DepthNorm::kNone);
  EXPECT_GT(std::abs(metric_scaled[0] - metric[0]), 1e-3 * metric[0]);
}

// The moving average of the weights (--ema): d = min(decay, (1 + n) / (10 + n)) after n updates.
TEST(UpdateAverage, MixesTheWeightsWithTheWarmedUpDecay) {
  torch::manual_seed(3);
  Model a(TinyNetwork(), 3), b(TinyNetwork(), 3);
  const torch::Tensor a0 = a.parameters()[0].detach().clone();
  const torch::Tensor b0 = b.parameters()[0].detach().clone();
  ASSERT_FALSE(torch::equal(a0, b0));
  UpdateAverage(&a, b, 0.99, 0);  // d = 0.1
  EXPECT_TRUE(torch::allclose(a.parameters()[0], 0.1 * a0 + 0.9 * b0, 1e-6, 1e-7));
  const torch::Tensor a1 = a.parameters()[0].detach().clone();
  UpdateAverage(&a, b, 0.99, 10000);  // d = 0.99
  EXPECT_TRUE(torch::allclose(a.parameters()[0], 0.99 * a1 + 0.01 * b0, 1e-6, 1e-7));
  CopyWeights(&a, b);
  for (size_t i = 0; i < a.parameters().size(); ++i)
    EXPECT_TRUE(torch::equal(a.parameters()[i], b.parameters()[i]));
}

// A window seen in a mirror (the sampler's --augment-mirror) travels along the mirrored
// direction: with the vehicle model its tx is tz (-direction_x + k yaw), everything else as
// the network gives it; without a mirrored window the objective uses the network's poses.
TEST(Objective, AMirroredWindowTravelsAlongTheMirroredDirectionOfTravel) {
  torch::manual_seed(9);
  NetworkOptions n = TinyNetwork();
  n.motion_model = MotionModel::kVehicle;
  n.direction_x = 0.05;
  n.vehicle_lateral = 1.3;
  Model model(n, 3);
  Batch batch;
  const int64_t h = 32, w = 64;
  // The same window twice, so the network's raw outputs are the same in both rows.
  batch.frames = (torch::rand({1, 3, 3, h, w}) * 2.0 - 1.0).expand({2, 3, 3, h, w}).contiguous();
  batch.intrinsics = torch::tensor({{30.0f, 0.0f, 31.5f}, {0.0f, 30.0f, 15.5f}, {0.0f, 0.0f, 1.0f}})
                         .expand({2, 3, 3});
  batch.dt_s = torch::full({2, 2}, 0.1f);
  LossOptions o;
  o.dhem = false;
  torch::NoGradGuard no_grad;
  const torch::Tensor plain = ComputeObjective(model, batch, o, ObjectiveMode{}).pose.poses;
  EXPECT_TRUE(torch::equal(plain, model.pose->forward(batch.frames).poses));
  batch.mirrored = torch::tensor({1.0f, 0.0f});
  const torch::Tensor p = ComputeObjective(model, batch, o, ObjectiveMode{}).pose.poses;
  EXPECT_TRUE(torch::equal(p[1], plain[1]));
  EXPECT_TRUE(torch::equal(p[0].slice(-1, 1), plain[0].slice(-1, 1)));
  const torch::Tensor tz = p[0].select(-1, 2), yaw = p[0].select(-1, 4);
  EXPECT_TRUE(torch::allclose(p[0].select(-1, 0), tz * (-0.05 + 1.3 * yaw), 1e-6, 1e-9));
  EXPECT_TRUE(torch::allclose(plain[0].select(-1, 0), tz * (0.05 + 1.3 * yaw), 1e-6, 1e-9));
  ASSERT_GT(tz.abs().min().item<double>(), 1e-4);  // the check above is not 0 = 0
}

// SfMLearner runs DispNet on its target frame only and smooths that frame's disparities; the
// objective does the same for the sfmlearner network, and runs it on every frame where every
// frame is a target (iDVO's pairs) or a loss reads the others (3D loss, window-normalised depth).
TEST(Objective, DepthRunsOnTheFramesTheLossesRead) {
  torch::manual_seed(7);
  const int64_t h = 32, w = 64;
  Batch batch;
  batch.frames = torch::rand({2, 3, 3, h, w}) * 2.0 - 1.0;
  batch.intrinsics = torch::tensor({{30.0f, 0.0f, 31.5f}, {0.0f, 30.0f, 15.5f}, {0.0f, 0.0f, 1.0f}})
                         .expand({2, 3, 3});
  batch.dt_s = torch::full({2, 2}, 0.1f);
  TrainOptions preset;  // the sfmlearner preset's network and objective, at a tiny width
  preset.preset = TrainPreset::kSfmLearner;
  preset.ApplyPresets();
  NetworkOptions n = preset.network;
  n.width_divisor = 16;
  n.lstm_hidden = 16;
  Model model(n, 3);
  LossOptions o = preset.loss;
  torch::NoGradGuard no_grad;
  const Objective obj = ComputeObjective(model, batch, o, ObjectiveMode{});
  ASSERT_EQ(obj.disparities.size(), 4u);
  EXPECT_EQ(obj.disparities[0].size(1), 1);  // the target, frame 1
  // Its smoothness: SfMLearner's, over the target's pyramid alone.
  const std::vector<torch::Tensor> target = model.depth->forward(batch.frames.select(1, 1));
  double expected = 0.0, weight = 1.0;
  for (const torch::Tensor& d : target) {
    expected += 0.5 * weight * SecondOrderSmoothness(d).item<double>();
    weight /= 2.3;
  }
  EXPECT_NEAR(obj.term(LossTerm::kSmooth).item<double>(), expected, 1e-6 * expected);
  // A loss that reads the sources' depth, or a window-wide normalisation: every frame.
  o.w_3d = 0.1;
  EXPECT_EQ(ComputeObjective(model, batch, o, ObjectiveMode{}).disparities[0].size(1), 3);
  o.w_3d = 0.0;
  o.depth_norm = DepthNorm::kMean;
  EXPECT_EQ(ComputeObjective(model, batch, o, ObjectiveMode{}).disparities[0].size(1), 3);
  // iDVO's pairs: every frame is a target.
  n.pose_net = PoseNetMode::kIdvo;
  Model idvo(n, 3);
  o.depth_norm = DepthNorm::kNone;
  EXPECT_EQ(ComputeObjective(idvo, batch, o, ObjectiveMode{}).disparities[0].size(1), 3);
}

// loss_resolution "input" (monodepth2) takes every scale's photometric loss at the input size:
// with the true depth (the same full-size map at every scale) each of the 4 scales then scores
// what the finest does, where "scale" scores downsampled images.
TEST(Objective, InputResolutionTakesEveryScaleAtTheInputSize) {
  torch::manual_seed(8);
  NetworkOptions n = TinyNetwork();
  n.explainability = false;  // (its masks are per scale)
  Model model(n, 3);
  const Batch batch = TruthBatch(32, 64);
  ObjectiveMode mode;
  mode.oracle_pose = mode.oracle_depth = true;
  LossOptions o;
  o.dhem = false;
  o.depth_norm = DepthNorm::kNone;
  torch::NoGradGuard no_grad;
  auto rec = [&](int scales, LossResolution resolution) {
    o.scales = scales;
    o.loss_resolution = resolution;
    return ComputeObjective(model, batch, o, mode).term(LossTerm::kRec).item<double>();
  };
  const double finest = rec(1, LossResolution::kScale);
  ASSERT_GT(finest, 0.0);
  EXPECT_NEAR(rec(1, LossResolution::kInput), finest, 1e-9);
  EXPECT_NEAR(rec(4, LossResolution::kInput), 4.0 * finest, 1e-5 * finest);
  EXPECT_GT(std::abs(rec(4, LossResolution::kScale) - 4.0 * finest), 1e-3 * finest);
  // With the network's depth the coarse scales' disparities, upsampled, get gradients.
  torch::AutoGradMode grad(true);
  mode.oracle_depth = false;
  o.scales = 4;
  o.loss_resolution = LossResolution::kInput;
  mode.log_depth_scale = torch::full({}, std::log(10.0));
  const Objective obj = ComputeObjective(model, batch, o, mode);
  ASSERT_EQ(obj.disparities.size(), 4u);
  EXPECT_EQ(obj.disparities[3].size(3), 32 / 8);  // reported at the scale's own size
  model.depth->zero_grad();
  obj.term(LossTerm::kRec).backward();
  int coarsest = 0;
  for (const auto& p : model.depth->named_parameters()) {
    if (p.key().rfind("predict_disp4", 0) != 0) continue;  // the coarsest head
    ++coarsest;
    ASSERT_TRUE(p.value().grad().defined());
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0);
  }
  EXPECT_GT(coarsest, 0);
}

// --oracle-pose: the losses see the network's normalised depth times the learnt metric scale,
// so the photometric terms depend on that scale, and with metric depth_norm ("none") the depth is
// normalised as with "disparity" (the disparity's level stays invisible to them).
TEST(Objective, OraclePoseDepthIsTheNormalisedDepthTimesTheLearntScale) {
  torch::manual_seed(9);
  Model model(TinyNetwork(), 3);
  const Batch batch = TruthBatch(32, 64);
  ObjectiveMode mode;
  mode.oracle_pose = true;
  LossOptions o;
  o.dhem = false;
  o.w_3d = 0.0;
  torch::NoGradGuard no_grad;
  auto rec = [&](double scale, DepthNorm norm) {
    mode.log_depth_scale = torch::full({}, std::log(scale));
    o.depth_norm = norm;
    return ComputeObjective(model, batch, o, mode).term(LossTerm::kRec).item<double>();
  };
  const double at_10 = rec(10.0, DepthNorm::kDisparity);
  EXPECT_NEAR(rec(10.0, DepthNorm::kNone), at_10, 1e-9);
  EXPECT_GT(std::abs(rec(100.0, DepthNorm::kDisparity) - at_10), 1e-3 * at_10);
}

// [1, R, 1, 2] from R rows of two pixels.
torch::Tensor Pixels(std::vector<std::vector<double>> rows) {
  std::vector<double> flat;
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  return torch::tensor(flat, torch::kDouble).view({1, static_cast<int64_t>(rows.size()), 1, 2});
}

// --min-reprojection (monodepth2): each target pixel is scored on the best of its target's
// reconstructions that see it; the terms are means over the targets' pixels.
TEST(PickPhotometric, ScoresEachTargetPixelOnItsBestReconstruction) {
  LossOptions o;
  o.w_ssim = 0.0;
  // Reconstructions 0 and 1 of target 0, 2 of target 1.
  const std::vector<int64_t> target_of = {0, 0, 1};
  const torch::Tensor l1 = Pixels({{0.2, 0.7}, {0.5, 0.1}, {0.3, 0.4}});
  const torch::Tensor sees = torch::ones_like(l1);
  auto rec = [&](const torch::Tensor& weight, bool minimum) {
    return PickPhotometric(l1, {}, weight, target_of, {}, minimum, o).rec.item<double>();
  };
  EXPECT_NEAR(rec(sees, true), (0.2 + 0.1 + 0.3 + 0.4) / 4.0, 1e-12);
  EXPECT_NEAR(rec(sees, false), (0.2 + 0.7 + 0.5 + 0.1 + 0.3 + 0.4) / 6.0, 1e-12);  // the mean
  // Reconstruction 0 does not see pixel 0 (outside its source): pixel 0 of target 0 takes 0.5.
  torch::Tensor weight = sees.clone();
  weight[0][0][0][0] = 0.0;
  EXPECT_NEAR(rec(weight, true), (0.5 + 0.1 + 0.3 + 0.4) / 4.0, 1e-12);
  // Seen by neither: the pixel counts 0.
  weight[0][1][0][0] = 0.0;
  EXPECT_NEAR(rec(weight, true), (0.1 + 0.3 + 0.4) / 4.0, 1e-12);
  // The gradient reaches only the chosen reconstruction of each pixel.
  const torch::Tensor x = l1.clone().requires_grad_(true);
  PickPhotometric(x, {}, sees, target_of, {}, true, o).rec.backward();
  const torch::Tensor expected = Pixels({{0.25, 0.0}, {0.0, 0.25}, {0.25, 0.25}});
  EXPECT_TRUE(torch::allclose(x.grad(), expected)) << x.grad();
}

// The choice is made on the error the objective weighs, w_rec L1 + w_ssim (1 - SSIM) / 2, and
// both terms are then read from the chosen reconstruction.
TEST(PickPhotometric, ChoosesOnTheWeightedSumOfTheTerms) {
  LossOptions o;
  o.w_rec = 0.15;
  o.w_ssim = 0.85;
  const std::vector<int64_t> target_of = {0, 0};
  const torch::Tensor l1 = Pixels({{0.1, 0.1}, {0.4, 0.4}});
  const torch::Tensor ssim = Pixels({{0.5, 0.05}, {0.1, 0.1}});
  // Pixel 0: 0.015 + 0.425 against 0.06 + 0.085 (the second); pixel 1: 0.0575 against 0.145.
  const PhotometricTerms t =
      PickPhotometric(l1, ssim, torch::ones_like(l1), target_of, {}, true, o);
  EXPECT_NEAR(t.rec.item<double>(), (0.4 + 0.1) / 2.0, 1e-12);
  EXPECT_NEAR(t.ssim.item<double>(), (0.1 + 0.05) / 2.0, 1e-12);
}

// --auto-mask: a pixel counts only where the warped error is below the unwarped source's (with
// the minimum: the lowest unwarped error among the target's sources).
TEST(PickPhotometric, AutoMaskKeepsThePixelsTheWarpExplainsBetter) {
  LossOptions o;
  o.w_ssim = 0.0;
  const std::vector<int64_t> target_of = {0, 0};
  const torch::Tensor l1 = Pixels({{0.2, 0.3}, {0.6, 0.4}});
  const torch::Tensor identity = Pixels({{0.25, 0.3}, {0.1, 0.9}});
  const torch::Tensor sees = torch::ones_like(l1);
  // Per reconstruction: 0.2 < 0.25 kept, 0.3 = 0.3 left out (a tie is a static pixel), 0.6 >
  // 0.1 left out, 0.4 < 0.9 kept.
  const PhotometricTerms each = PickPhotometric(l1, {}, sees, target_of, identity, false, o);
  EXPECT_NEAR(each.rec.item<double>(), (0.2 + 0.4) / 4.0, 1e-12);
  EXPECT_NEAR(each.kept.item<double>(), 0.5, 1e-12);
  // With the minimum: pixel 0 takes 0.2, not below the sources' lowest unwarped 0.1; pixel 1
  // takes 0.3, not below 0.3: nothing is kept.
  const PhotometricTerms best = PickPhotometric(l1, {}, sees, target_of, identity, true, o);
  EXPECT_EQ(best.rec.item<double>(), 0.0);
  EXPECT_EQ(best.kept.item<double>(), 0.0);
  // Lower the warped error of pixel 1 below it: that pixel counts again.
  const torch::Tensor better = Pixels({{0.2, 0.25}, {0.6, 0.4}});
  const PhotometricTerms some = PickPhotometric(better, {}, sees, target_of, identity, true, o);
  EXPECT_NEAR(some.rec.item<double>(), 0.25 / 2.0, 1e-12);
  EXPECT_NEAR(some.kept.item<double>(), 0.5, 1e-12);
}

namespace {

// A window of `frames` frames of a random texture on a fronto-parallel plane at 10 m, the camera
// moving right by 1 m per frame (30 px focal: the image shifts 3 px left per frame), true poses
// and depth: every warp by the truth is exact where the source sees the pixel.
Batch ShiftedPlaneBatch(int64_t frames, int64_t h, int64_t w) {
  torch::manual_seed(12);
  const torch::Tensor texture = torch::rand({2, 3, h, w + 3 * frames}) * 2.0 - 1.0;
  Batch batch;
  std::vector<torch::Tensor> images;
  for (int64_t k = 0; k < frames; ++k) images.push_back(texture.slice(3, 3 * k, 3 * k + w));
  batch.frames = torch::stack(images, 1);
  batch.intrinsics =
      torch::tensor(
          {{30.0f, 0.0f, (w - 1) / 2.0f}, {0.0f, 30.0f, (h - 1) / 2.0f}, {0.0f, 0.0f, 1.0f}})
          .expand({2, 3, 3});
  batch.dt_s = torch::full({2, frames - 1}, 0.1f);
  batch.poses = torch::eye(4).expand({2, frames, 4, 4}).clone();
  for (int64_t k = 0; k < frames; ++k)
    batch.poses.select(1, k).select(1, 0).select(1, 3).fill_(1.0 * k);
  batch.depth = torch::full({2, frames, 1, h, w}, 10.0f);
  return batch;
}

}  // namespace

// In the objective: with two frames every target has one reconstruction, so the minimum changes
// nothing; the auto-mask keeps nearly every pixel of a moving window and none of a static one.
TEST(Objective, MinimumReprojectionAndAutoMaskOnMovingAndStaticWindows) {
  NetworkOptions n = TinyNetwork();
  n.explainability = false;
  LossOptions o;
  o.dhem = false;
  o.depth_norm = DepthNorm::kNone;  // the true, metric depth with the true, metric poses
  ObjectiveMode mode;
  mode.oracle_pose = mode.oracle_depth = true;
  torch::NoGradGuard no_grad;
  auto run = [&](Model& model, const Batch& batch, bool minimum, bool mask) {
    o.min_reprojection = minimum;
    o.auto_mask = mask;
    return ComputeObjective(model, batch, o, mode);
  };
  auto photometric = [](const Objective& obj) {
    return obj.term(LossTerm::kRec).item<double>() + obj.term(LossTerm::kSsim).item<double>();
  };
  {
    Model model(n, 2);
    Batch pair = ShiftedPlaneBatch(2, 32, 64);
    pair.frames.select(1, 1).add_(0.3 * torch::rand_like(pair.frames.select(1, 1)));  // not exact
    const Objective plain = run(model, pair, false, false), minimum = run(model, pair, true, false);
    ASSERT_GT(plain.term(LossTerm::kRec).item<double>(), 0.0);
    for (const LossTerm t : {LossTerm::kRec, LossTerm::kSsim}) {
      EXPECT_NEAR(minimum.term(t).item<double>(), plain.term(t).item<double>(),
                  1e-6 * plain.term(t).item<double>());
    }
  }
  Model model(n, 3);
  const Batch moving = ShiftedPlaneBatch(3, 32, 64);
  const Objective masked = run(model, moving, true, true);
  EXPECT_GT(masked.auto_mask_kept, 0.9);
  // The truth reproduces the full-size frames exactly (L1; SSIM's windows reach outside the view
  // at its border): what is left comes from the coarse scales.
  o.scales = 1;
  o.w_ssim = 0.0;
  EXPECT_LT(photometric(run(model, moving, true, true)), 1e-4);
  o.scales = 4;
  o.w_ssim = LossOptions{}.w_ssim;
  // A static window (every frame the same) with the motion still claimed: nothing is kept.
  Batch still = moving;
  still.frames = moving.frames.select(1, 0).unsqueeze(1).expand_as(moving.frames).clone();
  ASSERT_GT(photometric(run(model, still, true, false)), 0.1);
  const Objective none = run(model, still, true, true);
  EXPECT_EQ(none.auto_mask_kept, 0.0);
  EXPECT_EQ(photometric(none), 0.0);
}

// With the network's depth the chosen reconstructions carry the gradient to DispNet.
TEST(Objective, MinimumReprojectionTrainsTheDepthNetwork) {
  torch::manual_seed(13);
  NetworkOptions n = TinyNetwork();
  n.explainability = false;
  Model model(n, 3);
  const Batch batch = ShiftedPlaneBatch(3, 32, 64);
  LossOptions o;
  o.dhem = false;
  o.min_reprojection = o.auto_mask = true;
  ObjectiveMode mode;
  mode.oracle_pose = true;
  mode.log_depth_scale = torch::full({}, std::log(10.0));
  const Objective obj = ComputeObjective(model, batch, o, mode);
  model.depth->zero_grad();
  (obj.term(LossTerm::kRec) + obj.term(LossTerm::kSsim)).backward();
  double gradient = 0.0;
  for (const auto& p : model.depth->parameters())
    if (p.grad().defined()) gradient += p.grad().abs().sum().item<double>();
  EXPECT_GT(gradient, 0.0);
  EXPECT_GT(obj.auto_mask_kept, 0.0);
}

// "mean" divides by the arithmetic mean, "disparity" by the harmonic one (the disparity by its
// mean): far pixels (the sky at the sensor's range) move the first and hardly the second.
// Pixels without depth (0) stay 0 and are left out of both means.
TEST(NormaliseDepth, MeanAndHarmonicMeanLeaveOutMissingDepth) {
  // One window of one frame: depths 2, 4, 100 and a missing pixel.
  const torch::Tensor depth =
      torch::tensor({2.0, 4.0, 100.0, 0.0}, torch::kDouble).view({1, 1, 1, 1, 4});
  const torch::Tensor mean = NormaliseDepth(depth, DepthNorm::kMean);
  const torch::Tensor harmonic = NormaliseDepth(depth, DepthNorm::kDisparity);
  const double arithmetic = (2.0 + 4.0 + 100.0) / 3.0;
  const double inverse = (0.5 + 0.25 + 0.01) / 3.0;
  for (int i = 0; i < 3; ++i) {
    const double d = depth.flatten()[i].item<double>();
    EXPECT_NEAR(mean.flatten()[i].item<double>(), d / arithmetic, 1e-12);
    EXPECT_NEAR(harmonic.flatten()[i].item<double>(), d * inverse, 1e-12);
  }
  EXPECT_EQ(mean.flatten()[3].item<double>(), 0.0);
  EXPECT_EQ(harmonic.flatten()[3].item<double>(), 0.0);
  // The far pixel at 1000 m instead of 100 m: the near pixels' normalised depth changes by
  // 9.5x under "mean", by 1.2 % under "disparity".
  const torch::Tensor farther =
      torch::tensor({2.0, 4.0, 1000.0, 0.0}, torch::kDouble).view({1, 1, 1, 1, 4});
  const double mean_ratio = mean.flatten()[0].item<double>() /
                            NormaliseDepth(farther, DepthNorm::kMean).flatten()[0].item<double>();
  const double harmonic_ratio =
      harmonic.flatten()[0].item<double>() /
      NormaliseDepth(farther, DepthNorm::kDisparity).flatten()[0].item<double>();
  EXPECT_GT(mean_ratio, 8.0);
  EXPECT_LT(std::abs(harmonic_ratio - 1.0), 0.02);
}

}  // namespace
}  // namespace idvo::model
