// Probes of the pose learning problem on a store that holds true poses and depth (idvo synth
// --sensors ...,depth, then idvo prepare): what locates a failure before a 15-minute run does.
// Each prints JSON lines.
//
//   idvo_bench_loss_landscape landscape --store S.h5 [--batches 8] [--scales 4]
//     The photometric objective (L1 + SSIM, the untrained explainability mask) at the true
//     depth and motion with the translation scaled by s and d rad of yaw added per frame: on a
//     well-posed objective the minimum is at s = 1, d = 0.
//   idvo_bench_loss_landscape gradient --store S.h5
//     -dL/dpose at a constant motion (the batch's mean forward translation, no rotation),
//     pair by pair, against the true motion: how good a "label" the photometric gradient is.
//   idvo_bench_loss_landscape readout --store S.h5 --checkpoint C.pt
//     A trained pose network's outputs (zero state) against the true motion of each pair:
//     mean, spread, correlation and slope per component (a constant motion shows as a spread
//     of ~0 and no correlation), and the mean direction of travel (ty / tz, tx / tz).
//   idvo_bench_loss_landscape learn --store S.h5 [--target truth|photometric] [--iterations 400]
//                                   [--lanes 0] [--lr 5e-4] [--depth-norm disparity]
//                                   [--pose-norm none|group] [--w-ssim W] [--w-rec W] [--scales N]
//     A fresh --size cpu pose network trained alone, on the true motion (MSE; translation / 20
//     m) or on the photometric objective with the true depth, from the sampler with --lanes;
//     every 50 iterations the yaw and forward correlation with the truth on the probe windows
//     and the direction of travel. --ema D reads out an exponential moving average of the
//     weights instead; --loss-scale K multiplies the loss (Adam is invariant to it but for its
//     epsilon: 1 and 1e4 gave the same run, so tiny gradients are not the cause).
//
//   idvo_bench_loss_landscape depth --store S.h5 --checkpoint C.pt
//     With the true poses, the photometric objective at the true depth, at the checkpoint's
//     depth (median-scaled per window) and at a constant depth, and the checkpoint's abs_rel in
//     the bottom and top halves of the images: does the objective prefer the truth?
//
// Common flags: --batch 4, --batches 10 (the probe windows: batches x batch, the first of seed 1;
// `learn` trains on seed 2's draws from the same shots, so it measures fit, not generalisation:
// --pose-norm group fitted the yaw to slope 0.6-0.7 in 300-400 iterations against 0.14 and
// did not improve the held-out sequences, README "What bounds the pose"),
// --no-explainability, --no-rcnn, and the network's --pose-scale-rotation (0.01),
// --motion-model free|vehicle, --direction-x / --direction-y (0), --vehicle-lateral (1).
#include "dataset/sampler.h"
#include "dataset/store.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/objective.h"
#include "model/odometry.h"
#include "model/options.h"
#include "model/warp.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

namespace model = idvo::model;

std::string Arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

bool Flag(int argc, char** argv, const char* name) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return true;
  return false;
}

// first_from_cam [B, F, 4, 4] with every translation scaled by s and frame k turned by k*d
// about the camera's y axis (yaw): the relative motions gain d of yaw each.
torch::Tensor Perturb(const torch::Tensor& poses, double s, double d) {
  torch::Tensor out = poses.clone();
  out.slice(2, 0, 3).select(3, 3).mul_(s);
  for (int64_t k = 1; k < poses.size(1); ++k) {
    const double a = d * static_cast<double>(k);
    const torch::Tensor ry =
        torch::tensor({std::cos(a), 0.0, std::sin(a), 0.0, 0.0, 1.0, 0.0, 0.0, -std::sin(a), 0.0,
                       std::cos(a), 0.0, 0.0, 0.0, 0.0, 1.0},
                      poses.options())
            .view({1, 4, 4});
    out.select(1, k).copy_(out.select(1, k).matmul(ry));
  }
  return out;
}

// The true pair motions k_from_k+1 of a batch as pose-network vectors [B, F-1, 6].
torch::Tensor TrueVectors(const torch::Tensor& first_from_cam) {
  const torch::Tensor truth = first_from_cam.to(torch::kDouble);
  const int64_t b = truth.size(0), f = truth.size(1);
  torch::Tensor out = torch::zeros({b, f - 1, 6}, torch::kDouble);
  for (int64_t i = 0; i < b; ++i) {
    for (int64_t k = 0; k + 1 < f; ++k) {
      const torch::Tensor rel = torch::linalg_inv(truth[i][k]).matmul(truth[i][k + 1]);
      idvo::Pose pose;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) pose(r, c) = rel[r][c].item<double>();
      const model::PoseVector v = model::VectorFromPose(pose);
      for (int j = 0; j < 6; ++j) out[i][k][j] = v[j];
    }
  }
  return out;
}

// Mean, spread, correlation and least-squares slope of `pred` against `truth`.
void Fit(const torch::Tensor& truth, const torch::Tensor& pred, const std::string& name) {
  const torch::Tensor x = truth.flatten().to(torch::kDouble);
  const torch::Tensor y = pred.flatten().to(torch::kDouble);
  const torch::Tensor dx = x - x.mean(), dy = y - y.mean();
  const double sxy = (dx * dy).sum().item<double>(), sxx = (dx * dx).sum().item<double>(),
               syy = (dy * dy).sum().item<double>();
  std::printf(
      "{\"probe\": \"%s\", \"pairs\": %ld, \"truth_mean\": %.5f, \"truth_std\": %.5f, "
      "\"pred_mean\": %.5f, \"pred_std\": %.5f, \"correlation\": %.3f, \"slope\": %.4f}\n",
      name.c_str(), static_cast<long>(x.numel()), x.mean().item<double>(),
      dx.pow(2).mean().sqrt().item<double>(), y.mean().item<double>(),
      dy.pow(2).mean().sqrt().item<double>(), sxy / std::sqrt(sxx * syy + 1e-30),
      sxy / (sxx + 1e-30));
}

const char* kComponents[6] = {"tx", "ty", "tz", "pitch", "yaw", "roll"};

// The mean direction of travel in the camera, true and predicted ([N, pairs, 6] vectors): the
// cameras are pitched ~1 degree on the car (KITTI 00-10 and the generated drives: ty / tz ~
// -0.019), which a network that outputs "straight ahead" misses in every window.
void Direction(const torch::Tensor& truth, const torch::Tensor& pred, const std::string& name) {
  auto ratio = [](const torch::Tensor& v, int j) {
    return v.select(2, j).mean().item<double>() / v.select(2, 2).mean().item<double>();
  };
  std::printf(
      "{\"probe\": \"%s\", \"truth_ty_over_tz\": %.4f, \"pred_ty_over_tz\": %.4f, "
      "\"truth_tx_over_tz\": %.4f, \"pred_tx_over_tz\": %.4f}\n",
      name.c_str(), ratio(truth, 1), ratio(pred, 1), ratio(truth, 0), ratio(pred, 0));
}

// The probe windows (the first batches of seed 1) with their true pose vectors.
struct Probe {
  std::vector<model::Batch> data;
  std::vector<torch::Tensor> truth_vectors;
  torch::Tensor truth;
};

Probe ReadProbe(const idvo::dataset::SnippetStore& store, const idvo::dataset::SamplerOptions& so,
                int batches) {
  Probe probe;
  idvo::dataset::ShotSampler sampler(store, so);
  for (int i = 0; i < batches; ++i)
    probe.data.push_back(model::ToBatch(sampler.NextBatch(), torch::kCPU));
  if (!probe.data.front().poses.defined() || !probe.data.front().depth.defined()) return probe;
  for (const auto& b : probe.data) probe.truth_vectors.push_back(TrueVectors(b.poses));
  probe.truth = torch::cat(probe.truth_vectors);
  return probe;
}

// The network of the probes: the CPU size, refined by the flags.
model::TrainOptions ProbeNetwork(int argc, char** argv) {
  model::TrainOptions to;
  to.size = model::ModelSize::kCpu;
  to.ApplyPresets();
  if (Flag(argc, argv, "--no-explainability")) to.network.explainability = false;
  if (Flag(argc, argv, "--no-rcnn")) to.network.rcnn = false;
  to.network.pose_norm =
      idvo::ParseEnum<model::PoseNorm>(Arg(argc, argv, "--pose-norm", "none"), "--pose-norm");
  to.network.rotation_scale = std::stod(Arg(argc, argv, "--pose-scale-rotation", "0.01"));
  to.network.motion_model = idvo::ParseEnum<model::MotionModel>(
      Arg(argc, argv, "--motion-model", "free"), "--motion-model");
  to.network.direction_x = std::stod(Arg(argc, argv, "--direction-x", "0"));
  to.network.direction_y = std::stod(Arg(argc, argv, "--direction-y", "0"));
  to.network.vehicle_lateral = std::stod(Arg(argc, argv, "--vehicle-lateral", "1"));
  return to;
}

// readout: a trained checkpoint's pose components against the truth.
int Readout(int argc, char** argv, const Probe& probe) {
  const auto& data = probe.data;
  const torch::Tensor& truth = probe.truth;
  model::Model trained = model::LoadModel(Arg(argc, argv, "--checkpoint", ""), torch::kCPU);
  trained.train(false);
  std::vector<torch::Tensor> preds;
  for (const auto& b : data) preds.push_back(trained.pose->forward(b.frames).poses);
  const torch::Tensor p = torch::cat(preds);
  for (int j = 0; j < 6; ++j)
    Fit(truth.select(2, j), p.select(2, j), std::string("network_") + kComponents[j]);
  Direction(truth, p, "network_direction");
  return 0;
}

// The objective at the true depth and (perturbed) true motion, metric.
struct MetricObjective {
  model::LossOptions loss;
  model::ObjectiveMode mode;
};

MetricObjective Metric(const model::TrainOptions& to, int argc, char** argv) {
  MetricObjective m;
  m.loss = to.loss;
  m.loss.depth_norm = model::DepthNorm::kNone;  // true depth and poses share the metric scale
  m.loss.dhem = false;
  m.loss.w_3d = 0.0;
  m.loss.scales = std::stoi(Arg(argc, argv, "--scales", "4"));
  m.mode.oracle_pose = m.mode.oracle_depth = true;
  return m;
}

// landscape: the photometric loss along a scaled translation and a yaw offset.
int Landscape(model::Model& untrained, const MetricObjective& m, const Probe& probe) {
  const auto& data = probe.data;
  const model::LossOptions& metric = m.loss;
  const model::ObjectiveMode& both = m.mode;
  auto loss = [&](double s, double d) {
    double total = 0;
    for (const auto& b : data) {
      model::Batch p = b;
      p.poses = Perturb(b.poses, s, d);
      const auto obj = model::ComputeObjective(untrained, p, metric, both);
      total += (obj.term(model::LossTerm::kRec) + obj.term(model::LossTerm::kSsim)).item<double>();
    }
    return total / static_cast<double>(data.size());
  };
  for (double s : {0.0, 0.25, 0.5, 0.75, 0.9, 1.0, 1.1, 1.25, 1.5, 2.0})
    std::printf("{\"probe\": \"translation_scale\", \"s\": %.3f, \"loss\": %.6f}\n", s, loss(s, 0));
  for (double d : {-0.02, -0.01, -0.005, -0.002, 0.0, 0.002, 0.005, 0.01, 0.02})
    std::printf("{\"probe\": \"yaw_offset\", \"d\": %.4f, \"loss\": %.6f}\n", d, loss(1.0, d));
  return 0;
}

// gradient: minus the loss gradient at the mean forward motion, against the offset to the truth.
int Gradient(model::Model& untrained, const MetricObjective& m, const Probe& probe) {
  const auto& data = probe.data;
  const auto& truth_vectors = probe.truth_vectors;
  const model::LossOptions& metric = m.loss;
  const model::ObjectiveMode& both = m.mode;
  std::vector<torch::Tensor> gradients, offsets;
  for (size_t i = 0; i < data.size(); ++i) {
    const torch::Tensor t = truth_vectors[i].to(torch::kFloat);
    torch::Tensor v = torch::zeros_like(t);
    v.select(2, 2).fill_(t.select(2, 2).mean().item<double>());
    v.set_requires_grad(true);
    torch::AutoGradMode grad(true);
    const int64_t b = t.size(0), pairs = t.size(1);
    const torch::Tensor m = model::PoseVectorToMatrix(v.reshape({-1, 6})).view({b, pairs, 4, 4});
    std::vector<torch::Tensor> chain = {torch::eye(4).expand({b, 4, 4})};
    for (int64_t k = 0; k < pairs; ++k) chain.push_back(chain.back().matmul(m.select(1, k)));
    model::Batch p = data[i];
    p.poses = torch::stack(chain, 1);
    const auto obj = model::ComputeObjective(untrained, p, metric, both);
    (obj.term(model::LossTerm::kRec) + obj.term(model::LossTerm::kSsim)).backward();
    gradients.push_back(-v.grad());
    offsets.push_back(t - v.detach());
  }
  const torch::Tensor g = torch::cat(gradients), off = torch::cat(offsets);
  for (int j = 0; j < 6; ++j)
    Fit(off.select(2, j), g.select(2, j), std::string("minus_gradient_") + kComponents[j]);
  return 0;
}

// learn: a fresh pose network trained on the truth or the photometric loss at the true depth.
int Learn(int argc, char** argv, const model::TrainOptions& to,
          const idvo::dataset::SnippetStore& store, const idvo::dataset::SamplerOptions& so,
          const Probe& probe) {
  const auto& data = probe.data;
  const torch::Tensor& truth = probe.truth;
  const std::string target = Arg(argc, argv, "--target", "truth");
  const int iterations = std::stoi(Arg(argc, argv, "--iterations", "400"));
  torch::manual_seed(1);
  model::Model fresh(to.network, store.window());
  fresh.train(true);
  torch::optim::Adam adam(fresh.pose->parameters(),
                          torch::optim::AdamOptions(std::stod(Arg(argc, argv, "--lr", "5e-4"))));
  idvo::dataset::SamplerOptions train_options = so;
  train_options.seed = 2;
  train_options.augment.enabled = true;
  train_options.lanes = std::stoi(Arg(argc, argv, "--lanes", "0"));
  idvo::dataset::ShotSampler train_sampler(store, train_options);
  const torch::Tensor scale = torch::tensor({0.05, 0.05, 0.05, 1.0, 1.0, 1.0}, torch::kDouble);
  model::LossOptions photometric = to.loss;
  photometric.depth_norm = idvo::ParseEnum<model::DepthNorm>(
      Arg(argc, argv, "--depth-norm", "disparity"), "--depth-norm");
  photometric.w_3d = 0;
  photometric.inertia = false;
  photometric.w_ssim =
      std::stod(Arg(argc, argv, "--w-ssim", std::to_string(photometric.w_ssim).c_str()));
  photometric.w_rec =
      std::stod(Arg(argc, argv, "--w-rec", std::to_string(photometric.w_rec).c_str()));
  photometric.scales =
      std::stoi(Arg(argc, argv, "--scales", std::to_string(photometric.scales).c_str()));
  model::ObjectiveMode true_depth;
  true_depth.oracle_depth = true;
  true_depth.warmup = true;  // no DHEM
  const double loss_scale = std::stod(Arg(argc, argv, "--loss-scale", "1"));
  // --ema D: the probe readings use an exponential moving average of the weights (decay D).
  const double ema_decay = std::stod(Arg(argc, argv, "--ema", "0"));
  std::vector<torch::Tensor> ema;
  for (const auto& p : fresh.pose->parameters()) ema.push_back(p.detach().clone());
  double running = 0, grad_rms = 0;
  for (int it = 0; it <= iterations; ++it) {
    if (it % 50 == 0) {
      std::vector<torch::Tensor> preds, saved;
      auto params = fresh.pose->parameters();
      if (ema_decay > 0) {
        for (size_t k = 0; k < params.size(); ++k) {
          saved.push_back(params[k].detach().clone());
          params[k].detach().copy_(ema[k]);
        }
      }
      for (const auto& b : data) preds.push_back(fresh.pose->forward(b.frames).poses);
      for (size_t k = 0; k < saved.size(); ++k) params[k].detach().copy_(saved[k]);
      const torch::Tensor p = torch::cat(preds);
      std::printf("{\"iteration\": %d, \"train_loss\": %.5f, \"grad_rms\": %.3g}\n", it,
                  it > 0 ? running / 50 : 0.0, it > 0 ? grad_rms / 50 : 0.0);
      running = grad_rms = 0;
      Fit(truth.select(2, 4), p.select(2, 4), "learnt_yaw");
      Fit(truth.select(2, 2), p.select(2, 2), "learnt_forward");
      Direction(truth, p, "learnt_direction");
    }
    if (it == iterations) break;
    torch::AutoGradMode grad(true);
    const model::Batch b = model::ToBatch(train_sampler.NextBatch(), torch::kCPU);
    torch::Tensor loss;
    if (target == "photometric") {
      loss = model::ComputeObjective(fresh, b, photometric, true_depth).total;
    } else {
      const torch::Tensor t = (TrueVectors(b.poses) * scale).to(torch::kFloat);
      loss = (fresh.pose->forward(b.frames).poses - t).pow(2).mean() / 1e-4;
    }
    running += loss.item<double>();
    adam.zero_grad();
    (loss * loss_scale).backward();
    double sum = 0, count = 0;
    for (const auto& p : fresh.pose->parameters()) {
      if (!p.grad().defined()) continue;
      sum += p.grad().pow(2).sum().item<double>();
      count += static_cast<double>(p.numel());
    }
    grad_rms += std::sqrt(sum / count);
    adam.step();
    if (ema_decay > 0) {
      auto params = fresh.pose->parameters();
      for (size_t k = 0; k < params.size(); ++k)
        ema[k].mul_(ema_decay).add_(params[k].detach(), 1.0 - ema_decay);
    }
  }
  return 0;
}

// depth: with the true poses, the photometric objective at the true depth, at a trained
// network's depth (scaled per window to the truth's median, so only its shape differs) and at a
// constant depth (the truth's median), each on the pixels that have a true depth; and the
// network's abs_rel there, for its bottom and top halves apart. On a well-posed objective the
// truth scores lowest; a network whose loss is lower than the truth's has found a degenerate
// depth the objective prefers.
int Depth(int argc, char** argv, const MetricObjective& m, const Probe& probe) {
  model::Model trained = model::LoadModel(Arg(argc, argv, "--checkpoint", ""), torch::kCPU);
  trained.train(false);
  double truth_loss = 0, net_loss = 0, flat_loss = 0;
  double rel_bottom = 0, rel_top = 0, n_bottom = 0, n_top = 0;
  auto photometric = [&](const model::Batch& b) {
    const auto obj = model::ComputeObjective(trained, b, m.loss, m.mode);
    return (obj.term(model::LossTerm::kRec) + obj.term(model::LossTerm::kSsim)).item<double>();
  };
  for (const auto& b : probe.data) {
    const int64_t n = b.frames.size(0);
    const torch::Tensor truth = b.depth.to(torch::kFloat);  // [B, F, 1, H, W]
    const torch::Tensor known = truth > 0;
    const torch::Tensor disp = trained.depth->forward(b.frames.flatten(0, 1)).front();
    torch::Tensor net = (1.0 / disp).view_as(truth);
    torch::Tensor flat = torch::ones_like(truth);
    for (int64_t i = 0; i < n; ++i) {
      const torch::Tensor t = truth[i].masked_select(known[i]);
      const double median = t.median().item<double>();
      net[i].mul_(median / net[i].masked_select(known[i]).median().item<double>());
      flat[i].fill_(median);
    }
    net = torch::where(known, net, torch::zeros_like(net));
    flat = torch::where(known, flat, torch::zeros_like(flat));
    model::Batch with_net = b, with_flat = b;
    with_net.depth = net;
    with_flat.depth = flat;
    truth_loss += photometric(b);
    for (double factor : {2.0, 5.0, 40.0}) {  // the truth with its bottom half pushed away
      model::Batch far = b;
      far.depth = truth.clone();
      far.depth.slice(3, truth.size(3) / 2, truth.size(3)).mul_(factor);
      std::printf("{\"probe\": \"bottom_farther\", \"factor\": %.0f, \"loss\": %.6f}\n", factor,
                  photometric(far));
    }
    net_loss += photometric(with_net);
    flat_loss += photometric(with_flat);
    const int64_t h = truth.size(3);
    const torch::Tensor rel = ((net - truth).abs() / truth.clamp_min(1e-3));
    const torch::Tensor bottom = known.clone(), top = known.clone();
    bottom.slice(3, 0, h / 2).fill_(false);
    top.slice(3, h / 2, h).fill_(false);
    rel_bottom += rel.masked_select(bottom).sum().item<double>();
    rel_top += rel.masked_select(top).sum().item<double>();
    n_bottom += bottom.sum().item<double>();
    n_top += top.sum().item<double>();
  }
  const double batches = static_cast<double>(probe.data.size());
  std::printf(
      "{\"probe\": \"depth\", \"loss_truth\": %.6f, \"loss_network\": %.6f, "
      "\"loss_constant\": %.6f, \"abs_rel_bottom\": %.4f, \"abs_rel_top\": %.4f}\n",
      truth_loss / batches, net_loss / batches, flat_loss / batches, rel_bottom / n_bottom,
      rel_top / n_top);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  const std::string store_path = Arg(argc, argv, "--store", "");
  if (store_path.empty() || (command != "landscape" && command != "gradient" &&
                             command != "readout" && command != "learn" && command != "depth")) {
    std::fprintf(
        stderr,
        "usage: idvo_bench_loss_landscape landscape|gradient|readout|learn|depth --store S.h5 "
        "[flags] (see the header of bench/loss_landscape.cc)\n");
    return 2;
  }
  const idvo::dataset::SnippetStore store(store_path);
  idvo::dataset::SamplerOptions so;
  so.batch = std::stoi(Arg(argc, argv, "--batch", "4"));
  so.augment.enabled = false;
  const Probe probe = ReadProbe(store, so, std::stoi(Arg(argc, argv, "--batches", "10")));
  if (!probe.truth.defined()) {
    std::fprintf(stderr, "%s: needs ground-truth poses and depth\n", store_path.c_str());
    return 2;
  }
  const model::TrainOptions to = ProbeNetwork(argc, argv);
  torch::NoGradGuard no_grad;
  if (command == "readout") return Readout(argc, argv, probe);
  if (command == "learn") return Learn(argc, argv, to, store, so, probe);
  torch::manual_seed(1);  // the untrained network's explainability masks weigh the losses
  model::Model untrained(to.network, store.window());
  untrained.train(false);
  const MetricObjective metric = Metric(to, argc, argv);
  if (command == "landscape") return Landscape(untrained, metric, probe);
  if (command == "depth") return Depth(argc, argv, metric, probe);
  return Gradient(untrained, metric, probe);
}
