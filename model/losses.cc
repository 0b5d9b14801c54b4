#include "model/losses.h"

#include "model/icp.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace idvo::model {

namespace F = torch::nn::functional;

namespace {

// The smallest depth the DHEM band and the ICP gate are computed from (the network's depth is
// >= 1 / 10.01, kMinDisparity in networks.cc; a true depth map may hold smaller values).
constexpr double kMinDepth = 1e-3;
// The ICP of the 3D loss pairs a point with its projective neighbour only within this share of
// the target's median depth. Mahjourian et al. 2018 do not publish a threshold; this value is
// this project's choice (not tuned; protocols.md §5 names the loss, not the gate).
constexpr double kIcpGate = 0.1;

// max(0, (|x| - typical) / |x|): zero below the typical value, approaching 1 far above it.
torch::Tensor Hinge(const torch::Tensor& x, double typical) {
  const torch::Tensor magnitude = x.abs();
  return torch::relu((magnitude - typical) / (magnitude + 1e-9));
}

torch::Tensor Norm3(const torch::Tensor& v) {
  // The epsilon keeps the gradient finite at zero motion.
  return torch::sqrt(v.pow(2).sum(-1) + 1e-24) - 1e-12;
}

// A small square matrix tensor (any device and dtype) as an Eigen matrix.
template <int N>
Eigen::Matrix<double, N, N> ToEigen(const torch::Tensor& m) {
  const torch::Tensor c = m.detach().to(torch::kCPU, torch::kDouble).contiguous();
  return Eigen::Map<const Eigen::Matrix<double, N, N, Eigen::RowMajor>>(c.data_ptr<double>());
}

}  // namespace

InertiaTerms InertiaLoss(const torch::Tensor& poses, const LossOptions& o) {
  const torch::Tensor steps = Norm3(poses.slice(2, 0, 3));  // [B, P] network units per frame
  // One scale for the batch: its mean step becomes inertia_step_m (the epsilon only guards an
  // all-zero output).
  const torch::Tensor v = steps * (o.inertia_step_m / (steps.mean() + 1e-12));
  const torch::Tensor phi = Norm3(poses.slice(2, 3, 6));  // [B, P] rad per frame
  InertiaTerms out;
  const int64_t pairs = poses.size(1);
  torch::Tensor total = torch::zeros({poses.size(0)}, poses.options());
  if (pairs >= 2) {
    out.acceleration = (v.slice(1, 1) - v.slice(1, 0, pairs - 1)) +
                       o.chi * (phi.slice(1, 1) - phi.slice(1, 0, pairs - 1));
    total = total + Hinge(out.acceleration, o.a_typ).sum(1);
    if (pairs >= 3) {
      out.jerk = out.acceleration.slice(1, 1) - out.acceleration.slice(1, 0, pairs - 2);
      total = total + Hinge(out.jerk, o.j_typ).sum(1);
    }
  }
  out.loss = total.mean();
  return out;
}

torch::Tensor EdgeAwareSmoothness(const torch::Tensor& disparity, const torch::Tensor& image) {
  const torch::Tensor d = disparity / (disparity.mean({2, 3}, /*keepdim=*/true) + 1e-7);
  auto dx = [](const torch::Tensor& t) { return t.slice(3, 1) - t.slice(3, 0, t.size(3) - 1); };
  auto dy = [](const torch::Tensor& t) { return t.slice(2, 1) - t.slice(2, 0, t.size(2) - 1); };
  // Images are in [-1, 1]: halved, their gradients are monodepth2's on [0, 1].
  const torch::Tensor wx = torch::exp(-0.5 * dx(image).abs().mean(1, /*keepdim=*/true));
  const torch::Tensor wy = torch::exp(-0.5 * dy(image).abs().mean(1, /*keepdim=*/true));
  return (dx(d).abs() * wx).mean() + (dy(d).abs() * wy).mean();
}

torch::Tensor Ssim(const torch::Tensor& x_in, const torch::Tensor& y_in) {
  const torch::Tensor x =
      F::pad(0.5 * (x_in + 1.0), F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect));
  const torch::Tensor y =
      F::pad(0.5 * (y_in + 1.0), F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect));
  auto pool = [](const torch::Tensor& t) {
    return F::avg_pool2d(t, F::AvgPool2dFuncOptions(3).stride(1));
  };
  // SSIM's stabilisers for a dynamic range of 1 (Wang et al. 2004: K1 = 0.01, K2 = 0.03; as
  // monodepth2's layers.SSIM).
  constexpr double kC1 = 0.01 * 0.01;
  constexpr double kC2 = 0.03 * 0.03;
  const torch::Tensor mu_x = pool(x);
  const torch::Tensor mu_y = pool(y);
  const torch::Tensor sigma_x = pool(x * x) - mu_x * mu_x;
  const torch::Tensor sigma_y = pool(y * y) - mu_y * mu_y;
  const torch::Tensor sigma_xy = pool(x * y) - mu_x * mu_y;
  const torch::Tensor numerator = (2 * mu_x * mu_y + kC1) * (2 * sigma_xy + kC2);
  const torch::Tensor denominator = (mu_x * mu_x + mu_y * mu_y + kC1) * (sigma_x + sigma_y + kC2);
  return numerator / denominator;
}

PhotometricTerms PickPhotometric(const torch::Tensor& l1, const torch::Tensor& dissimilarity,
                                 const torch::Tensor& weight, const std::vector<int64_t>& target_of,
                                 const torch::Tensor& identity, bool minimum,
                                 const LossOptions& o) {
  TORCH_CHECK(l1.dim() == 4 && l1.size(1) == static_cast<int64_t>(target_of.size()),
              "PickPhotometric: l1 must be [B, R, h, w] with R = ", target_of.size());
  const bool with_ssim = dissimilarity.defined();
  torch::Tensor error = o.w_rec * l1;
  if (with_ssim) error = error + o.w_ssim * dissimilarity;
  torch::Tensor picked_l1 = l1, picked_ssim = dissimilarity, picked_weight = weight;
  torch::Tensor picked_error = error.detach(), unwarped = identity;
  if (minimum) {
    // Group the reconstructions by target; a pixel of each target takes the reconstruction
    // with the lowest error among those that see it.
    std::vector<int64_t> targets;
    for (const int64_t t : target_of)
      if (std::find(targets.begin(), targets.end(), t) == targets.end()) targets.push_back(t);
    const torch::Tensor blocked = torch::full({}, 1e30, error.options());
    std::vector<torch::Tensor> l1s, ssims, weights, errors, unwarpeds;
    for (const int64_t t : targets) {
      std::vector<int64_t> members;
      for (size_t r = 0; r < target_of.size(); ++r)
        if (target_of[r] == t) members.push_back(static_cast<int64_t>(r));
      const torch::Tensor idx = torch::tensor(members, torch::kLong).to(l1.device());
      const torch::Tensor w = weight.index_select(1, idx);
      const torch::Tensor e = torch::where(w > 0, error.detach().index_select(1, idx), blocked);
      const torch::Tensor choice = std::get<1>(e.min(1, /*keepdim=*/true));  // [B, 1, h, w]
      l1s.push_back(l1.index_select(1, idx).gather(1, choice));
      if (with_ssim) ssims.push_back(dissimilarity.index_select(1, idx).gather(1, choice));
      weights.push_back(w.gather(1, choice));
      errors.push_back(e.gather(1, choice));
      if (identity.defined()) {
        unwarpeds.push_back(std::get<0>(identity.index_select(1, idx).min(1, /*keepdim=*/true)));
      }
    }
    picked_l1 = torch::cat(l1s, 1);
    if (with_ssim) picked_ssim = torch::cat(ssims, 1);
    picked_weight = torch::cat(weights, 1);
    picked_error = torch::cat(errors, 1);
    if (identity.defined()) unwarped = torch::cat(unwarpeds, 1);
  }
  PhotometricTerms out;
  if (identity.defined()) {
    const torch::Tensor seen = picked_weight > 0;
    const torch::Tensor keep = (picked_error < unwarped.detach()).logical_and(seen);
    const torch::Tensor seen_count = seen.sum().to(torch::kDouble);
    out.kept = torch::where(seen_count > 0, keep.sum().to(torch::kDouble) / seen_count.clamp_min(1),
                            torch::ones_like(seen_count));
    picked_weight = picked_weight * keep.to(picked_weight.scalar_type());
  }
  out.rec = (picked_l1 * picked_weight).mean();
  if (with_ssim) out.ssim = (picked_ssim * picked_weight).mean();
  return out;
}

torch::Tensor SecondOrderSmoothness(const torch::Tensor& d) {
  auto dx = [](const torch::Tensor& t) { return t.slice(3, 1) - t.slice(3, 0, t.size(3) - 1); };
  auto dy = [](const torch::Tensor& t) { return t.slice(2, 1) - t.slice(2, 0, t.size(2) - 1); };
  const torch::Tensor gx = dx(d);
  const torch::Tensor gy = dy(d);
  return dx(gx).abs().mean() + dy(gx).abs().mean() + dx(gy).abs().mean() + dy(gy).abs().mean();
}

std::vector<DhemWidths> DhemBands(const torch::Tensor& source_from_target,
                                  const torch::Tensor& intrinsics,
                                  const torch::Tensor& median_depth, int width, int height,
                                  const LossOptions& o) {
  const int64_t n = source_from_target.size(0);
  // One copy to the CPU for the whole batch, not one per reconstruction.
  const torch::Tensor poses =
      source_from_target.detach().to(torch::kCPU, torch::kDouble).contiguous();
  const torch::Tensor ks = intrinsics.detach().to(torch::kCPU, torch::kDouble).contiguous();
  const torch::Tensor depth = median_depth.detach().to(torch::kCPU, torch::kDouble).contiguous();
  using Matrix3r = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  using Matrix4r = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
  std::vector<DhemWidths> bands;
  bands.reserve(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d k = Eigen::Map<const Matrix3r>(ks.data_ptr<double>() + 9 * i);
    const Pose pose = Eigen::Map<const Matrix4r>(poses.data_ptr<double>() + 16 * i);
    bands.push_back(ComputeDhemWidths(k, pose, std::max(depth.data_ptr<double>()[i], kMinDepth),
                                      width, height, o.dhem_gain, o.dhem_max_fraction));
  }
  return bands;
}

torch::Tensor DhemMasks(const std::vector<DhemWidths>& bands, int width, int height, int64_t h,
                        int64_t w, const torch::TensorOptions& options) {
  const auto n = static_cast<int64_t>(bands.size());
  torch::Tensor masks = torch::ones({n, 1, h, w}, torch::kFloat);
  const double sx = static_cast<double>(w) / width;
  const double sy = static_cast<double>(h) / height;
  for (int64_t i = 0; i < n; ++i) {
    const DhemWidths& band = bands[static_cast<size_t>(i)];
    const int64_t left = std::min<int64_t>(w, std::lround(band.left_px * sx));
    const int64_t right = std::min<int64_t>(w, std::lround(band.right_px * sx));
    const int64_t top = std::min<int64_t>(h, std::lround(band.top_px * sy));
    const int64_t bottom = std::min<int64_t>(h, std::lround(band.bottom_px * sy));
    torch::Tensor m = masks[i][0];
    if (left > 0) m.slice(1, 0, left).zero_();
    if (right > 0) m.slice(1, w - right, w).zero_();
    if (top > 0) m.slice(0, 0, top).zero_();
    if (bottom > 0) m.slice(0, h - bottom, h).zero_();
  }
  return masks.to(options.device(), options.dtype().toScalarType());
}

torch::Tensor PointCloudAlignmentLoss(const torch::Tensor& source_points,
                                      const torch::Tensor& target_points,
                                      const torch::Tensor& target_from_source,
                                      const torch::Tensor& intrinsics, const LossOptions& o) {
  const int64_t n = source_points.size(0);
  const int64_t h = target_points.size(2), w = target_points.size(3);
  const int64_t count = h * w;
  // The same evenly spread subset of pixels for every element.
  const int64_t keep = std::min<int64_t>(count, std::max(o.icp_max_points, 6));
  const torch::Tensor subset =
      torch::linspace(0, static_cast<double>(count - 1), keep, torch::kDouble)
          .round()
          .to(torch::kLong);
  const torch::Tensor source =
      source_points.view({n, 3, count}).index_select(2, subset.to(source_points.device()));
  const torch::Tensor moved = target_from_source.slice(1, 0, 3).slice(2, 0, 3).matmul(source) +
                              target_from_source.slice(1, 0, 3).slice(2, 3, 4);  // [N, 3, K]
  const torch::Tensor moved_cpu = moved.detach().to(torch::kCPU, torch::kDouble).contiguous();
  const torch::Tensor target_cpu =
      target_points.detach().to(torch::kCPU, torch::kDouble).contiguous().view({n, 3, count});
  const torch::Tensor target_flat = target_points.reshape({n, 3, count});
  torch::Tensor total = torch::zeros({}, source_points.options());
  for (int64_t i = 0; i < n; ++i) {
    PointGrid grid;
    grid.width = static_cast<int>(w);
    grid.height = static_cast<int>(h);
    grid.intrinsics = ToEigen<3>(intrinsics[i]);
    grid.points.resize(count);
    const double* t = target_cpu[i].data_ptr<double>();
    std::vector<double> depths(count);
    for (int64_t k = 0; k < count; ++k) {
      grid.points[k] = Eigen::Vector3d(t[k], t[count + k], t[2 * count + k]);
      depths[k] = t[2 * count + k];
    }
    std::nth_element(depths.begin(), depths.begin() + count / 2, depths.end());
    const double max_distance = kIcpGate * std::max(depths[count / 2], kMinDepth);
    std::vector<Eigen::Vector3d> cloud(keep);
    const double* s = moved_cpu[i].data_ptr<double>();
    for (int64_t k = 0; k < keep; ++k)
      cloud[k] = Eigen::Vector3d(s[k], s[keep + k], s[2 * keep + k]);
    const IcpResult icp = ProjectiveIcp(cloud, grid, o.icp_iterations, max_distance);

    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> row_major = icp.correction;
    const torch::Tensor correction = torch::from_blob(row_major.data(), {4, 4}, torch::kDouble)
                                         .to(moved.device(), moved.scalar_type(), false, true);
    const torch::Tensor x = moved[i];  // [3, K]
    const torch::Tensor corrected = correction.slice(0, 0, 3).slice(1, 0, 3).matmul(x) +
                                    correction.slice(0, 0, 3).slice(1, 3, 4);
    torch::Tensor loss = (x - corrected.detach()).abs().mean();
    std::vector<int64_t> from, to;
    for (int64_t k = 0; k < keep; ++k) {
      if (icp.matches[k] >= 0) {
        from.push_back(k);
        to.push_back(icp.matches[k]);
      }
    }
    if (!from.empty()) {
      const torch::Tensor from_index = torch::tensor(from, torch::kLong).to(moved.device());
      const torch::Tensor to_index = torch::tensor(to, torch::kLong).to(moved.device());
      loss =
          loss + (corrected.index_select(1, from_index) - target_flat[i].index_select(1, to_index))
                     .abs()
                     .mean();
    }
    total = total + loss;
  }
  return total / static_cast<double>(n);
}

}  // namespace idvo::model
