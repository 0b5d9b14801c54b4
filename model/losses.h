#pragma once

// The loss terms of iDVO (the paper's Eq. 3-10, protocols §5), each a differentiable
// function of network outputs so it can be tested and checked against numeric gradients.

#include "model/dhem.h"
#include "model/options.h"

#include <torch/torch.h>

#include <vector>

namespace idvo::model {

struct InertiaTerms {
  torch::Tensor loss;          // mean over the batch of sum_t (L_acce + L_jerk)
  torch::Tensor acceleration;  // [B, P-1] the "acceleration" a_t, per frame^2
  torch::Tensor jerk;          // [B, P-2]
};

// The paper's inertia loss (Eq. 1-5) from the relative poses of consecutive pairs, `poses`
// [B, P, 6] (translation, Euler angles), in its per-frame units: v_t = |t_t| and
// phi_t = |angles_t| per frame, a_t = (v_t - v_t-1) + chi (phi_t - phi_t-1), j_t = a_t - a_t-1,
// L = sum_t max(0, (|a_t| - a_typ) / |a_t|) + the same for j (the magnitude in the
// denominator, see protocols §5), averaged over the batch. Monocular translation has no metric
// scale, so the translations are first scaled by one factor for the whole batch, making their
// mean step `inertia_step_m`: the loss is invariant to the network's global scale (its value
// and its gradient along the scale are zero-sum) and a_typ, j_typ keep the paper's meaning for
// a vehicle at KITTI's speed.
InertiaTerms InertiaLoss(const torch::Tensor& poses, const LossOptions& options);

// Edge-aware smoothness (Godard et al., monodepth2) of a disparity map [N, 1, H, W] divided by
// its mean per image, weighted by exp(-|image gradient|) of `image` [N, 3, H, W] in [-1, 1]:
// mean |dx d*| e^-|dx I| + mean |dy d*| e^-|dy I|. Invariant to the scale of the disparity.
torch::Tensor EdgeAwareSmoothness(const torch::Tensor& disparity, const torch::Tensor& image);

// Per-pixel SSIM of two images [N, C, H, W] with values in [-1, 1], over 3x3 windows
// (reflection-padded, constants of Wang et al. for a [0, 1] range): [N, C, H, W].
torch::Tensor Ssim(const torch::Tensor& x, const torch::Tensor& y);

// The photometric terms of a window's reconstructions with monodepth2's per-pixel choices
// (LossOptions::min_reprojection, auto_mask). `l1` and `dissimilarity` [B, R, h, w] are the
// channel means of |target - warped| and of (1 - SSIM) / 2 (undefined: no SSIM term), `weight`
// [B, R, h, w] what each pixel counts (0: outside the source's view, DHEM), `target_of[r]` the
// target frame of reconstruction r, `identity` [B, R, h, w] the error w_rec L1 + w_ssim (1 -
// SSIM) / 2 of the unwarped source (undefined: no auto-mask). With `minimum`, each target pixel
// takes the reconstruction of that target with the lowest error w_rec l1 + w_ssim dissimilarity
// among those whose weight is not 0, and the terms are means over the targets' pixels; without
// it, over every reconstruction's pixels, as without these options. The auto-mask keeps a pixel
// where the (chosen) warped error is below the unwarped one (with `minimum`, the lowest
// unwarped error of that target's sources).
struct PhotometricTerms {
  torch::Tensor rec, ssim;  // scalars, before w_rec and w_ssim (ssim undefined without SSIM)
  // With `identity`: the share of the pixels with weight the auto-mask keeps (a scalar tensor,
  // read only where it is reported: reading it waits for the device).
  torch::Tensor kept;
};
PhotometricTerms PickPhotometric(const torch::Tensor& l1, const torch::Tensor& dissimilarity,
                                 const torch::Tensor& weight, const std::vector<int64_t>& target_of,
                                 const torch::Tensor& identity, bool minimum,
                                 const LossOptions& options);

// SfMLearner's second-order smoothness of one disparity map [N, 1, H, W]: mean |d2/dx2| +
// |d2/dxdy| + |d2/dydx| + |d2/dy2|.
torch::Tensor SecondOrderSmoothness(const torch::Tensor& disparity);

// The DHEM band widths of every reconstruction (pixels at the full size), computed once per
// batch: `source_from_target` [N, 4, 4], K [N, 3, 3] at the full size `width` x `height`, the
// targets' median depth [N]. No gradient.
std::vector<DhemWidths> DhemBands(const torch::Tensor& source_from_target,
                                  const torch::Tensor& intrinsics,
                                  const torch::Tensor& median_depth, int width, int height,
                                  const LossOptions& options);

// Those bands as [N, 1, h, w] 0/1 masks at the scale h x w of a `width` x `height` image (band
// widths scale with the image; a pixel is blocked when its centre lies inside a band).
torch::Tensor DhemMasks(const std::vector<DhemWidths>& bands, int width, int height, int64_t h,
                        int64_t w, const torch::TensorOptions& options);

// Mahjourian et al.'s 3D loss for one scale: the source's points [N, 3, h, w] moved into the
// target's camera by `target_from_source` [N, 4, 4] are aligned by ICP (no gradient) to the
// target's points [N, 3, h, w] (K at this scale for the projective matches). The loss is
// mean |X - sg(C X)| (how far the ICP correction C still moves the points: it carries the
// correction's gradient to the ego-motion and depth, in the same metres as the residuals)
// plus mean |C X - Y| over matched points (the residuals, with gradient to both clouds).
torch::Tensor PointCloudAlignmentLoss(const torch::Tensor& source_points,
                                      const torch::Tensor& target_points,
                                      const torch::Tensor& target_from_source,
                                      const torch::Tensor& intrinsics, const LossOptions& options);

}  // namespace idvo::model
