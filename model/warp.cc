#include "model/warp.h"

namespace idvo::model {

namespace {
constexpr double kMinProjectionDepth = 1e-3;
}  // namespace

namespace F = torch::nn::functional;

torch::Tensor EulerToRotation(const torch::Tensor& angles) {
  const torch::Tensor x = angles.select(1, 0);
  const torch::Tensor y = angles.select(1, 1);
  const torch::Tensor z = angles.select(1, 2);
  const torch::Tensor zeros = torch::zeros_like(x);
  const torch::Tensor ones = torch::ones_like(x);
  auto matrix = [](std::initializer_list<torch::Tensor> entries) {
    return torch::stack(std::vector<torch::Tensor>(entries), 1).view({-1, 3, 3});
  };
  const torch::Tensor cx = torch::cos(x), sx = torch::sin(x);
  const torch::Tensor cy = torch::cos(y), sy = torch::sin(y);
  const torch::Tensor cz = torch::cos(z), sz = torch::sin(z);
  const torch::Tensor rx = matrix({ones, zeros, zeros, zeros, cx, -sx, zeros, sx, cx});
  const torch::Tensor ry = matrix({cy, zeros, sy, zeros, ones, zeros, -sy, zeros, cy});
  const torch::Tensor rz = matrix({cz, -sz, zeros, sz, cz, zeros, zeros, zeros, ones});
  return rx.bmm(ry).bmm(rz);
}

torch::Tensor PoseVectorToMatrix(const torch::Tensor& pose) {
  const int64_t n = pose.size(0);
  const torch::Tensor rotation = EulerToRotation(pose.slice(1, 3, 6));
  const torch::Tensor top = torch::cat({rotation, pose.slice(1, 0, 3).unsqueeze(2)}, 2);
  const torch::Tensor bottom =
      torch::tensor({0.0, 0.0, 0.0, 1.0}, pose.options()).view({1, 1, 4}).expand({n, 1, 4});
  return torch::cat({top, bottom}, 1);
}

torch::Tensor InverseRigid(const torch::Tensor& pose) {
  const int64_t n = pose.size(0);
  const torch::Tensor rt = pose.slice(1, 0, 3).slice(2, 0, 3).transpose(1, 2);
  const torch::Tensor t = pose.slice(1, 0, 3).slice(2, 3, 4);
  const torch::Tensor top = torch::cat({rt, -rt.bmm(t)}, 2);
  const torch::Tensor bottom =
      torch::tensor({0.0, 0.0, 0.0, 1.0}, pose.options()).view({1, 1, 4}).expand({n, 1, 4});
  return torch::cat({top, bottom}, 1);
}

torch::Tensor ScaleIntrinsics(const torch::Tensor& intrinsics, double sx, double sy) {
  const torch::Tensor scale =
      torch::tensor({sx, sx, sx, sy, sy, sy, 1.0, 1.0, 1.0}, intrinsics.options()).view({1, 3, 3});
  return intrinsics * scale;
}

namespace {

// Homogeneous pixel coordinates [1, 3, H*W] (u, v, 1).
torch::Tensor PixelGrid(int64_t height, int64_t width, const torch::TensorOptions& options) {
  const torch::Tensor v = torch::arange(height, options).view({height, 1}).expand({height, width});
  const torch::Tensor u = torch::arange(width, options).view({1, width}).expand({height, width});
  return torch::stack({u, v, torch::ones_like(u)}, 0).view({1, 3, height * width});
}

}  // namespace

torch::Tensor BackProject(const torch::Tensor& depth, const torch::Tensor& intrinsics) {
  const int64_t n = depth.size(0), h = depth.size(2), w = depth.size(3);
  const torch::Tensor rays = torch::inverse(intrinsics).matmul(PixelGrid(h, w, depth.options()));
  return (rays * depth.view({n, 1, h * w})).view({n, 3, h, w});
}

WarpResult Warp(const torch::Tensor& source, const torch::Tensor& target_depth,
                const torch::Tensor& source_from_target, const torch::Tensor& intrinsics) {
  const int64_t n = target_depth.size(0), h = target_depth.size(2), w = target_depth.size(3);
  const torch::Tensor points = BackProject(target_depth, intrinsics).view({n, 3, h * w});
  const torch::Tensor rotation = source_from_target.slice(1, 0, 3).slice(2, 0, 3);
  const torch::Tensor translation = source_from_target.slice(1, 0, 3).slice(2, 3, 4);
  const torch::Tensor camera = rotation.matmul(points) + translation;  // [N, 3, HW]
  const torch::Tensor projected = intrinsics.matmul(camera);
  const torch::Tensor z = projected.select(1, 2);
  // A point projects only when it is in front of the camera (kMinProjectionDepth, in the
  // network's depth units); the clamp keeps the division finite for the others.
  const torch::Tensor in_front = z > kMinProjectionDepth;
  const torch::Tensor safe_z = z.clamp_min(kMinProjectionDepth);
  const torch::Tensor u = projected.select(1, 0) / safe_z;
  const torch::Tensor v = projected.select(1, 1) / safe_z;
  const torch::Tensor gx = 2.0 * u / static_cast<double>(std::max<int64_t>(w - 1, 1)) - 1.0;
  const torch::Tensor gy = 2.0 * v / static_cast<double>(std::max<int64_t>(h - 1, 1)) - 1.0;
  const torch::Tensor grid = torch::stack({gx, gy}, 2).view({n, h, w, 2});
  WarpResult result;
  result.image = F::grid_sample(source, grid,
                                F::GridSampleFuncOptions()
                                    .mode(torch::kBilinear)
                                    .padding_mode(torch::kZeros)
                                    .align_corners(true));
  // A pixel on the border stays valid despite round-off (1e-4 of the half-size).
  const torch::Tensor inside = (gx.abs() <= 1.0 + 1e-4) & (gy.abs() <= 1.0 + 1e-4) & in_front;
  result.valid = inside.to(source.dtype()).view({n, 1, h, w}).detach();
  return result;
}

}  // namespace idvo::model
