#pragma once

// View synthesis (protocols §5): back-project the target's pixels with its depth and K^-1,
// move them with the relative pose, project with K and sample the source bilinearly.

#include <torch/torch.h>

namespace idvo::model {

// Euler angles (rx, ry, rz), radians, [N, 3] -> rotations [N, 3, 3], R = Rx Ry Rz (the
// convention of SfMLearner's `euler2mat`).
torch::Tensor EulerToRotation(const torch::Tensor& angles);

// [N, 6] (tx, ty, tz, rx, ry, rz) -> [N, 4, 4] homogeneous [R | t].
torch::Tensor PoseVectorToMatrix(const torch::Tensor& pose);

// Inverse of rigid transforms [N, 4, 4] through the transposed rotation.
torch::Tensor InverseRigid(const torch::Tensor& pose);

// K [N, 3, 3] for an image resized by (sx, sy) (SfMLearner: fx, cx *= sx; fy, cy *= sy).
torch::Tensor ScaleIntrinsics(const torch::Tensor& intrinsics, double sx, double sy);

// Back-projects every pixel: depth [N, 1, H, W] -> camera points [N, 3, H, W].
torch::Tensor BackProject(const torch::Tensor& depth, const torch::Tensor& intrinsics);

struct WarpResult {
  torch::Tensor image;  // [N, C, H, W]: the source seen from the target
  torch::Tensor valid;  // [N, 1, H, W] float 0/1: the pixel lands inside the source, in front
};

// Synthesises the target from `source` [N, C, H, W] given the target's depth [N, 1, H, W],
// `source_from_target` [N, 4, 4] and K [N, 3, 3] (all at this resolution). Pixel centres are
// integer coordinates 0 .. W-1 (align_corners, as SfMLearner normalises them).
WarpResult Warp(const torch::Tensor& source, const torch::Tensor& target_depth,
                const torch::Tensor& source_from_target, const torch::Tensor& intrinsics);

}  // namespace idvo::model
