#pragma once

// The networks together and the training objective of one batch (the paper's Eq. 10).

#include "model/networks.h"
#include "model/options.h"

#include <torch/torch.h>

#include <string>
#include <vector>

namespace idvo::model {

struct Model {
  NetworkOptions options;
  int frames = 0;  // frames per window the pose network takes
  DispNet depth{nullptr};
  PoseNet pose{nullptr};

  Model() = default;
  Model(const NetworkOptions& options, int frames);
  std::vector<torch::Tensor> parameters() const;
  void to(const torch::Device& device);
  void train(bool on);
};

// `to`'s weights become `from`'s (the same networks and options).
void CopyWeights(Model* to, const Model& from);

// One update of an exponential moving average of `model`'s weights held in `average` (Polyak
// averaging), after `updates` earlier ones: average = d average + (1 - d) weights with
// d = min(decay, (1 + updates) / (10 + updates)), so that the first readings follow the weights
// (TensorFlow's ExponentialMovingAverage with num_updates).
void UpdateAverage(Model* average, const Model& model, double decay, int64_t updates);

// One batch of windows at the network's size.
struct Batch {
  torch::Tensor frames;      // [B, F, 3, H, W] float, RGB in [-1, 1]
  torch::Tensor intrinsics;  // [B, 3, 3] K at H x W
  torch::Tensor dt_s;        // [B, F-1] time from each frame to the next, seconds
  torch::Tensor poses;       // [B, F, 4, 4] first_from_cam ground truth (undefined: none)
  torch::Tensor depth;       // [B, F, 1, H, W] ground-truth depth, m, 0 = none (undefined: none)
  // [B] 1 where the window is seen in a mirror (dataset::AugmentOptions::mirror), else 0;
  // undefined when none is.
  torch::Tensor mirrored;
};

// One reconstruction: `target` synthesised from `source` (frame indices in the window).
struct Reconstruction {
  int target = 0;
  int source = 0;
  bool with_3d = false;  // the 3D loss is taken once per pair of frames
};

// The reconstructions of a window: "idvo" both directions of every adjacent pair (2k:
// frame k from k+1, 2k+1: k+1 from k); "sfmlearner" the middle frame from every other.
std::vector<Reconstruction> Reconstructions(PoseNetMode pose_net, int frames);

// source_from_target [B, R, 4, 4] for every reconstruction from the pose network's output.
torch::Tensor SourceFromTarget(PoseNetMode pose_net, const torch::Tensor& poses,
                               const std::vector<Reconstruction>& reconstructions);

// The loss terms, in the order of Objective::terms and of log.csv's columns: the paper's w1-w5
// terms and the smoothness ("smooth" also holds the edge-aware smoothness and the disparity
// level term).
IDVO_ENUM(LossTerm, (kInertia, "inertia"), (kRec, "rec"), (kSsim, "ssim"), (k3d, "3d"),
          (kMask, "mask"), (kSmooth, "smooth"));

// Names of the logged loss terms, in CSV order (EnumNames<LossTerm>()).
const std::vector<std::string>& LossTermNames();

struct Objective {
  torch::Tensor total;
  std::vector<torch::Tensor> terms;  // one per LossTerm, in its order, weighted as in the total
  const torch::Tensor& term(LossTerm t) const { return terms[static_cast<size_t>(t)]; }
  PoseOutput pose;
  std::vector<torch::Tensor> disparities;  // [B, F, 1, h, w] per scale, finest first
  double translation_over_depth = 0.0;     // mean |t| per frame / mean depth (diagnostic)
  // LossOptions::auto_mask: the share of the full-size target pixels it kept (diagnostic).
  double auto_mask_kept = 1.0;
};

// What one evaluation of the objective uses besides the losses' options.
struct ObjectiveMode {
  bool warmup = false;  // the paper's depth pre-training: no inertia loss, no DHEM
  // Ground truth from the batch replaces a network's output in every loss (the trainer's
  // --oracle-pose / --oracle-depth). With the true, metric poses the normalised depth
  // (depth_norm; "disparity" where it is "none") is multiplied by exp(log_depth_scale), a learnt
  // scalar that takes it to metres.
  bool oracle_pose = false;
  bool oracle_depth = false;
  torch::Tensor log_depth_scale;
};

// Runs both networks on `batch` and sums the losses (protocols §5). `state` continues the
// LSTM.
Objective ComputeObjective(Model& model, const Batch& batch, const LossOptions& options,
                           const ObjectiveMode& mode, const LstmState& state = {});

// The depth the losses use at one scale: `depth` [B, F, 1, h, w] divided by each window's mean
// (LossOptions::depth_norm "mean") or by its harmonic mean ("disparity": the disparity divided
// by its mean), pixels without depth (0) left out of the mean and kept at 0; or as it is
// ("none").
torch::Tensor NormaliseDepth(const torch::Tensor& depth, DepthNorm depth_norm);

}  // namespace idvo::model
