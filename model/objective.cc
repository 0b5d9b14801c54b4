#include "model/objective.h"

#include "model/losses.h"
#include "model/warp.h"

#include <algorithm>
#include <cmath>

namespace idvo::model {

namespace F = torch::nn::functional;

Model::Model(const NetworkOptions& o, int window) : options(o), frames(window) {
  depth = DispNet(o);
  pose = PoseNet(o, window);
}

std::vector<torch::Tensor> Model::parameters() const {
  std::vector<torch::Tensor> all = depth->parameters();
  for (const auto& p : pose->parameters()) all.push_back(p);
  return all;
}

void Model::to(const torch::Device& device) {
  depth->to(device);
  pose->to(device);
}

void CopyWeights(Model* to, const Model& from) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> target = to->parameters(), source = from.parameters();
  TORCH_CHECK(target.size() == source.size(), "CopyWeights: the networks differ");
  for (size_t i = 0; i < target.size(); ++i) target[i].copy_(source[i]);
}

void UpdateAverage(Model* average, const Model& model, double decay, int64_t updates) {
  torch::NoGradGuard no_grad;
  const double n = static_cast<double>(updates);
  const double d = std::min(decay, (1.0 + n) / (10.0 + n));
  const std::vector<torch::Tensor> target = average->parameters(), source = model.parameters();
  TORCH_CHECK(target.size() == source.size(), "UpdateAverage: the networks differ");
  for (size_t i = 0; i < target.size(); ++i) target[i].mul_(d).add_(source[i].detach(), 1.0 - d);
}

void Model::train(bool on) {
  depth->train(on);
  pose->train(on);
}

std::vector<Reconstruction> Reconstructions(PoseNetMode pose_net, int frames) {
  std::vector<Reconstruction> out;
  if (pose_net == PoseNetMode::kSfmLearner) {
    const int target = frames / 2;
    for (int s = 0; s < frames; ++s)
      if (s != target) out.push_back({target, s, true});
  } else {
    for (int k = 0; k + 1 < frames; ++k) {
      out.push_back({k, k + 1, true});
      out.push_back({k + 1, k, false});
    }
  }
  return out;
}

torch::Tensor SourceFromTarget(PoseNetMode pose_net, const torch::Tensor& poses,
                               const std::vector<Reconstruction>& recs) {
  const int64_t batch = poses.size(0), pairs = poses.size(1);
  const torch::Tensor matrices = PoseVectorToMatrix(poses.reshape({batch * pairs, 6}));
  if (pose_net == PoseNetMode::kSfmLearner)
    return matrices.view({batch, pairs, 4, 4});  // already s_from_t
  // Pair k gives prev_from_curr = k_from_(k+1): the source k+1 of target k needs its inverse.
  const torch::Tensor k_from_next = matrices.view({batch, pairs, 4, 4});
  const torch::Tensor next_from_k = InverseRigid(matrices).view({batch, pairs, 4, 4});
  std::vector<torch::Tensor> out;
  for (size_t r = 0; r < recs.size(); ++r) {
    const int64_t k = static_cast<int64_t>(r / 2);
    out.push_back(r % 2 == 0 ? next_from_k.select(1, k) : k_from_next.select(1, k));
  }
  return torch::stack(out, 1);
}

const std::vector<std::string>& LossTermNames() {
  static const std::vector<std::string> names = EnumNames<LossTerm>();
  return names;
}

torch::Tensor NormaliseDepth(const torch::Tensor& depth, DepthNorm depth_norm) {
  if (depth_norm == DepthNorm::kNone) return depth;
  const torch::Tensor valid = (depth > 0).to(depth.scalar_type());
  const std::vector<int64_t> dims = {1, 2, 3, 4};
  if (depth_norm ==
      DepthNorm::kDisparity) {  // depth x mean disparity (1 / the harmonic mean depth)
    const torch::Tensor disparity =
        torch::where(depth > 0, 1.0 / depth.clamp_min(1e-12), torch::zeros_like(depth));
    const torch::Tensor mean =
        disparity.sum(dims, /*keepdim=*/true) / valid.sum(dims, /*keepdim=*/true).clamp_min(1);
    return depth * mean;
  }
  const torch::Tensor mean =
      (depth * valid).sum(dims, /*keepdim=*/true) / valid.sum(dims, /*keepdim=*/true).clamp_min(1);
  return depth / (mean + 1e-12);
}

namespace {

// source_from_target [B, R, 4, 4] of every reconstruction from the ground truth, first_from_cam
// [B, F, 4, 4]: inv(first_from_source) first_from_target.
torch::Tensor TrueSourceFromTarget(const torch::Tensor& first_from_cam,
                                   const std::vector<Reconstruction>& recs) {
  std::vector<torch::Tensor> out;
  for (const Reconstruction& r : recs) {
    out.push_back(InverseRigid(first_from_cam.select(1, r.source))
                      .matmul(first_from_cam.select(1, r.target)));
  }
  return torch::stack(out, 1);
}

// Ground-truth depth [B, F, 1, H, W] at a scale's size, nearest sample (0 stays "no depth").
torch::Tensor TrueDepthAt(const torch::Tensor& depth, int64_t h, int64_t w) {
  const int64_t b = depth.size(0), f = depth.size(1);
  if (depth.size(3) == h && depth.size(4) == w) return depth;
  return F::interpolate(
             depth.flatten(0, 1),
             F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kNearest))
      .view({b, f, 1, h, w});
}

// The size of every scale of a DispNet at H x W (stride-2 convolutions round up).
std::vector<std::pair<int64_t, int64_t>> ScaleSizes(int64_t height, int64_t width, int scales) {
  std::vector<std::pair<int64_t, int64_t>> sizes;
  for (int s = 0; s < scales; ++s) {
    sizes.emplace_back(height, width);
    height = (height + 1) / 2;
    width = (width + 1) / 2;
  }
  return sizes;
}

// The frames at a scale's size (area-averaged; the full size as it is).
torch::Tensor FramesAt(const torch::Tensor& frames, int s, int64_t h, int64_t w) {
  if (s == 0) return frames;
  const int64_t b = frames.size(0), f = frames.size(1);
  return F::interpolate(
             frames.flatten(0, 1),
             F::InterpolateFuncOptions().size(std::vector<int64_t>{h, w}).mode(torch::kArea))
      .view({b, f, 3, h, w});
}

// The reconstructions of a window as index tensors: target and source frame of each, and
// which of them the 3D loss scores.
struct ReconstructionIndex {
  torch::Tensor target, source, with_3d;
  bool any_3d = false;
};

ReconstructionIndex IndexReconstructions(const std::vector<Reconstruction>& recs,
                                         const torch::Device& device) {
  std::vector<int64_t> target_index, source_index, pair_recs;
  for (size_t i = 0; i < recs.size(); ++i) {
    target_index.push_back(recs[i].target);
    source_index.push_back(recs[i].source);
    if (recs[i].with_3d) pair_recs.push_back(static_cast<int64_t>(i));
  }
  ReconstructionIndex index;
  index.target = torch::tensor(target_index, torch::kLong).to(device);
  index.source = torch::tensor(source_index, torch::kLong).to(device);
  index.with_3d = torch::tensor(pair_recs, torch::kLong).to(device);
  index.any_3d = !pair_recs.empty();
  return index;
}

// The frames DispNet runs on: all (`frames` undefined), or a subset with each
// reconstruction's target as an index into it.
struct DepthFrames {
  torch::Tensor frames, target_slot;  // [F'] frame indices; [R] slots of the targets

  // x [B, F, ...] restricted to the depth frames.
  torch::Tensor Of(const torch::Tensor& x) const {
    return frames.defined() ? x.index_select(1, frames) : x;
  }
};

DepthFrames SelectDepthFrames(const std::vector<Reconstruction>& recs, int64_t frames, bool all,
                              const torch::Device& device) {
  DepthFrames d;
  std::vector<int64_t> slot(static_cast<size_t>(frames), -1), chosen;
  for (const Reconstruction& rec : recs) slot[static_cast<size_t>(rec.target)] = 0;
  for (int64_t k = 0; k < frames; ++k)
    if (all || slot[static_cast<size_t>(k)] == 0) {
      slot[static_cast<size_t>(k)] = static_cast<int64_t>(chosen.size());
      chosen.push_back(k);
    }
  if (static_cast<int64_t>(chosen.size()) == frames) return d;
  std::vector<int64_t> target_slot;
  for (const Reconstruction& rec : recs)
    target_slot.push_back(slot[static_cast<size_t>(rec.target)]);
  d.frames = torch::tensor(chosen, torch::kLong).to(device);
  d.target_slot = torch::tensor(target_slot, torch::kLong).to(device);
  return d;
}

// The depth the losses see at one scale [B, F, 1, h, w], and (oracle depth) which target
// pixels have one.
struct ScaleDepth {
  torch::Tensor depth, target_has_depth;
};

ScaleDepth DepthAtScale(const Batch& batch, const std::vector<torch::Tensor>& disparities, int s,
                        int64_t h, int64_t w, const torch::Tensor& tgt, const LossOptions& o,
                        const ObjectiveMode& mode, Objective* out) {
  const int64_t b = batch.frames.size(0);
  ScaleDepth d;
  if (mode.oracle_depth) {
    const torch::Tensor truth = TrueDepthAt(batch.depth.to(batch.frames.scalar_type()), h, w);
    const torch::Tensor known = truth > 0;
    // Pixels without truth (sky, beyond the sensor) are put at the window's farthest depth
    // for the warp, and left out of the losses as targets.
    const torch::Tensor farthest = std::get<0>(truth.flatten(1).max(1)).view({b, 1, 1, 1, 1});
    d.depth = NormaliseDepth(torch::where(known, truth, farthest.expand_as(truth)), o.depth_norm);
    d.target_has_depth = known.to(batch.frames.scalar_type()).index_select(1, tgt).flatten(0, 1);
  } else {
    torch::Tensor disp =
        disparities[s].view({b, -1, 1, disparities[s].size(2), disparities[s].size(3)});
    out->disparities.push_back(disp);
    if (disp.size(3) != h || disp.size(4) != w) {  // loss_resolution "input": upsampled
      disp = F::interpolate(disparities[s], F::InterpolateFuncOptions()
                                                .size(std::vector<int64_t>{h, w})
                                                .mode(torch::kBilinear)
                                                .align_corners(false))
                 .view({b, -1, 1, h, w});
    }
    // With the true poses the normalised depth times the learnt metric scale: the disparity's
    // level stays invisible to the photometric terms, as without them, so the level term
    // cannot pull against them (it did with exp(scale) / disparity: on the demo's store the
    // validation abs_rel rose from 0.58 at 100 iterations to 1.2 at 200 and 2.3 at 300, the near
    // road at the disparity floor; 0.36 at 200 without the level term; 0.36 at 200 and 0.28 at
    // 600 now).
    const DepthNorm norm = o.depth_norm == DepthNorm::kNone ? DepthNorm::kDisparity : o.depth_norm;
    d.depth = mode.oracle_pose ? torch::exp(mode.log_depth_scale) * NormaliseDepth(1.0 / disp, norm)
                               : NormaliseDepth(1.0 / disp, o.depth_norm);
  }
  return d;
}

// Mahjourian et al.'s 3D loss of the reconstructions that carry it, at one scale, in units of
// the mean depth (the loss cannot shrink by shrinking the scene).
torch::Tensor Loss3dAtScale(const torch::Tensor& depth, const torch::Tensor& k,
                            const ReconstructionIndex& index,
                            const torch::Tensor& source_from_target, const LossOptions& o) {
  const int64_t b = depth.size(0);
  const int64_t r3 = index.with_3d.size(0);
  const torch::Tensor k3 = k.unsqueeze(1).expand({b, r3, 3, 3}).reshape({b * r3, 3, 3});
  const torch::Tensor t_idx = index.target.index_select(0, index.with_3d);
  const torch::Tensor s_idx = index.source.index_select(0, index.with_3d);
  const torch::Tensor target_d = depth.index_select(1, t_idx).flatten(0, 1);
  const torch::Tensor target_points = BackProject(target_d, k3);
  const torch::Tensor source_points = BackProject(depth.index_select(1, s_idx).flatten(0, 1), k3);
  const torch::Tensor target_from_source =
      InverseRigid(source_from_target.index_select(1, index.with_3d).reshape({b * r3, 4, 4}));
  return PointCloudAlignmentLoss(source_points, target_points, target_from_source, k3, o) /
         (target_d.mean() + 1e-12);
}

// The disparity's regularisers at one scale, added to `*smooth_loss`: SfMLearner's
// second-order smoothness (decaying by 2.3 per scale through `*smooth_weight`), the level term
// and monodepth2's edge-aware smoothness (divided by 2^scale).
void AddDisparityRegularisers(const torch::Tensor& disp_flat, const torch::Tensor& images, int s,
                              const LossOptions& o, const ObjectiveMode& mode, double w_edge,
                              double* smooth_weight, torch::Tensor* smooth_loss) {
  if (o.w_smooth != 0.0) {
    *smooth_loss = *smooth_loss + o.w_smooth * *smooth_weight * SecondOrderSmoothness(disp_flat);
    *smooth_weight /= 2.3;  // SfMLearner's decay over scales
  }
  if (o.w_disparity_level != 0.0 && (o.depth_norm != DepthNorm::kNone || mode.oracle_pose)) {
    const torch::Tensor level = torch::log(disp_flat.mean({1, 2, 3}));
    *smooth_loss = *smooth_loss + o.w_disparity_level * level.pow(2).mean();
  }
  if (w_edge != 0.0) {  // monodepth2: divided by 2^scale
    *smooth_loss = *smooth_loss + w_edge / static_cast<double>(1 << s) *
                                      EdgeAwareSmoothness(disp_flat, images.flatten(0, 1));
  }
}

// SSIM's dissimilarity (1 - SSIM) / 2 per pixel and channel, in [0, 1].
torch::Tensor Dissimilarity(const torch::Tensor& x, const torch::Tensor& y) {
  return torch::clamp(0.5 * (1.0 - Ssim(x, y)), 0.0, 1.0);
}

// The photometric terms of one scale with monodepth2's per-pixel choices (min_reprojection,
// auto_mask): targets, sources and the warped sources [B*R, 3, h, w], weight [B*R, 1, h, w].
PhotometricTerms PickReconstructions(const torch::Tensor& targets, const torch::Tensor& sources,
                                     const torch::Tensor& warped, const torch::Tensor& weight,
                                     const std::vector<int64_t>& target_of, int64_t b,
                                     const LossOptions& o, Objective* out, bool report) {
  const int64_t r = static_cast<int64_t>(target_of.size());
  const int64_t h = targets.size(2), w = targets.size(3);
  auto per_pixel = [&](const torch::Tensor& x) { return x.mean(1).reshape({b, r, h, w}); };
  const torch::Tensor l1 = per_pixel((targets - warped).abs());
  torch::Tensor ssim;
  if (o.w_ssim != 0.0) ssim = per_pixel(Dissimilarity(targets, warped));
  torch::Tensor identity;
  if (o.auto_mask) {
    torch::NoGradGuard no_grad;
    identity = o.w_rec * per_pixel((targets - sources).abs());
    if (o.w_ssim != 0.0)
      identity = identity + o.w_ssim * per_pixel(Dissimilarity(targets, sources));
  }
  PhotometricTerms picked = PickPhotometric(l1, ssim, weight.reshape({b, r, h, w}), target_of,
                                            identity, o.min_reprojection, o);
  if (report && picked.kept.defined()) out->auto_mask_kept = picked.kept.item<double>();
  return picked;
}

}  // namespace

Objective ComputeObjective(Model& model, const Batch& batch, const LossOptions& o,
                           const ObjectiveMode& mode, const LstmState& state) {
  const PoseNetMode net = model.options.pose_net;
  const int64_t b = batch.frames.size(0), f = batch.frames.size(1);
  const int64_t height = batch.frames.size(3), width = batch.frames.size(4);
  const auto options = batch.frames.options();
  TORCH_CHECK(!mode.oracle_pose || batch.poses.defined(), "--oracle-pose needs ground-truth poses");
  TORCH_CHECK(!mode.oracle_depth || batch.depth.defined(),
              "--oracle-depth needs ground-truth depth");
  Objective out;

  const std::vector<Reconstruction> recs = Reconstructions(net, static_cast<int>(f));
  const int64_t r = static_cast<int64_t>(recs.size());
  const ReconstructionIndex index = IndexReconstructions(recs, options.device());
  std::vector<int64_t> target_of;
  for (const Reconstruction& rec : recs) target_of.push_back(rec.target);
  // The frames whose depth a loss reads: the targets of the reconstructions, and every frame
  // where the 3D loss also reads the sources' or the depth is normalised over the window. So the
  // SfMLearner objective runs DispNet on its target frame only, as SfMLearner does (and its
  // smoothness covers that frame only); iDVO's pairs make every frame a target.
  const DepthFrames depth_frames = SelectDepthFrames(
      recs, f,
      mode.oracle_depth || o.depth_norm != DepthNorm::kNone || (o.w_3d != 0.0 && index.any_3d),
      options.device());
  const torch::Tensor& tgt = index.target;
  const torch::Tensor& tgt_slot =
      depth_frames.target_slot.defined() ? depth_frames.target_slot : tgt;

  std::vector<torch::Tensor> disparities;  // [B*F', 1, h, w] per scale, finest first
  if (!mode.oracle_depth) {
    disparities = model.depth->forward(depth_frames.Of(batch.frames).flatten(0, 1));
  }
  out.pose = model.pose->forward(batch.frames, state);
  if (batch.mirrored.defined() && net == PoseNetMode::kIdvo &&
      model.options.motion_model == MotionModel::kVehicle && model.options.direction_x != 0.0) {
    // A window seen in a mirror travels along the mirrored direction (tx / tz negated): the
    // vehicle model's tx = tz (direction_x + k yaw) is tz (-direction_x + k yaw) there.
    const torch::Tensor m = batch.mirrored.to(out.pose.poses.scalar_type()).view({b, 1});
    const torch::Tensor& p = out.pose.poses;
    const torch::Tensor tx =
        p.select(-1, 0) - 2.0 * model.options.direction_x * m * p.select(-1, 2);
    out.pose.poses = torch::cat({tx.unsqueeze(-1), p.slice(-1, 1)}, -1);
  }
  const torch::Tensor source_from_target =
      mode.oracle_pose ? TrueSourceFromTarget(batch.poses.to(options.dtype()), recs)
                       : SourceFromTarget(net, out.pose.poses, recs);  // [B,R,4,4]
  const torch::Tensor s_from_t = source_from_target.reshape({b * r, 4, 4});

  const bool use_dhem = o.dhem && !mode.warmup;
  std::vector<DhemWidths> bands;  // per reconstruction, from the full-size median depth
  torch::Tensor zero = torch::zeros({}, options);
  torch::Tensor rec_loss = zero, ssim_loss = zero, loss_3d = zero, mask_loss = zero,
                smooth_loss = zero;
  const int scales =
      mode.oracle_depth ? o.scales : std::min<int>(o.scales, static_cast<int>(disparities.size()));
  const auto sizes = ScaleSizes(height, width, scales);
  const double w_edge = mode.warmup ? o.w_edge_smooth : o.w_edge_smooth_after;
  double smooth_weight = 1.0;
  const bool at_input = o.loss_resolution == LossResolution::kInput;
  for (int s = 0; s < scales; ++s) {
    // The scale's own size, and the size its photometric loss is taken at.
    const int64_t sh = mode.oracle_depth ? sizes[s].first : disparities[s].size(2);
    const int64_t sw = mode.oracle_depth ? sizes[s].second : disparities[s].size(3);
    const int64_t h = at_input ? height : sh, w = at_input ? width : sw;
    const torch::Tensor images = FramesAt(batch.frames, at_input ? 0 : s, h, w);
    const ScaleDepth scale_depth =
        DepthAtScale(batch, disparities, s, h, w, tgt_slot, o, mode, &out);
    const torch::Tensor& depth = scale_depth.depth;
    const torch::Tensor k = ScaleIntrinsics(batch.intrinsics, static_cast<double>(w) / width,
                                            static_cast<double>(h) / height);
    const torch::Tensor k_rep = k.unsqueeze(1).expand({b, r, 3, 3}).reshape({b * r, 3, 3});
    const torch::Tensor targets = images.index_select(1, tgt).flatten(0, 1);
    const torch::Tensor sources = images.index_select(1, index.source).flatten(0, 1);
    const torch::Tensor target_depth = depth.index_select(1, tgt_slot).flatten(0, 1);
    if (s == 0) {
      const torch::Tensor t = s_from_t.slice(1, 0, 3).select(2, 3).detach();
      out.translation_over_depth =
          (t.norm(2, 1).mean() / target_depth.detach().mean()).item<double>();
      if (use_dhem) {
        bands = DhemBands(s_from_t, k_rep, std::get<0>(target_depth.detach().flatten(1).median(1)),
                          static_cast<int>(width), static_cast<int>(height), o);
      }
    }
    const WarpResult warp = Warp(sources, target_depth, s_from_t, k_rep);
    torch::Tensor weight = warp.valid;
    if (scale_depth.target_has_depth.defined()) weight = weight * scale_depth.target_has_depth;
    if (!out.pose.masks.empty()) {
      torch::Tensor explain = out.pose.masks[s].reshape({b * r, 1, sh, sw});
      if (sh != h || sw != w) {
        explain = F::interpolate(explain, F::InterpolateFuncOptions()
                                              .size(std::vector<int64_t>{h, w})
                                              .mode(torch::kBilinear)
                                              .align_corners(false));
      }
      weight = weight * explain;
      mask_loss = mask_loss - torch::log(explain + 1e-6).mean();
    }
    if (use_dhem) {
      weight = weight * DhemMasks(bands, static_cast<int>(width), static_cast<int>(height), h, w,
                                  weight.options());
    }
    if (o.min_reprojection || o.auto_mask) {
      const PhotometricTerms picked =
          PickReconstructions(targets, sources, warp.image, weight, target_of, b, o, &out, s == 0);
      rec_loss = rec_loss + picked.rec;
      if (picked.ssim.defined()) ssim_loss = ssim_loss + picked.ssim;
    } else {
      rec_loss = rec_loss + ((targets - warp.image).abs() * weight).mean();
      if (o.w_ssim != 0.0) {
        ssim_loss = ssim_loss + (Dissimilarity(targets, warp.image) * weight).mean();
      }
    }
    if (o.w_3d != 0.0 && index.any_3d) {
      loss_3d = loss_3d + Loss3dAtScale(depth, k, index, source_from_target, o);
    }
    if (!mode.oracle_depth) {
      AddDisparityRegularisers(
          disparities[s], depth_frames.Of(at_input ? FramesAt(batch.frames, s, sh, sw) : images), s,
          o, mode, w_edge, &smooth_weight, &smooth_loss);
    }
  }

  torch::Tensor inertia = zero;
  if (o.inertia && !mode.warmup && !mode.oracle_pose && net != PoseNetMode::kSfmLearner) {
    inertia = InertiaLoss(out.pose.poses, o).loss;
  }
  out.terms.assign(EnumEntries<LossTerm>().size(), zero);
  auto set = [&out](LossTerm t, const torch::Tensor& value) {
    out.terms[static_cast<size_t>(t)] = value;
  };
  set(LossTerm::kInertia, o.w_inertia * inertia);
  set(LossTerm::kRec, o.w_rec * rec_loss);
  set(LossTerm::kSsim, o.w_ssim * ssim_loss);
  set(LossTerm::k3d, o.w_3d * loss_3d);
  set(LossTerm::kMask, o.w_mask * mask_loss);
  set(LossTerm::kSmooth, smooth_loss);
  out.total = out.terms[0];
  for (size_t i = 1; i < out.terms.size(); ++i) out.total = out.total + out.terms[i];
  return out;
}

}  // namespace idvo::model
