#include "model/readout.h"

#include "model/batch.h"
#include "model/odometry.h"

#include <algorithm>
#include <cmath>

namespace idvo::model {

namespace {

// The carried pass's pair motions [N-1, 6].
torch::Tensor CarriedPoses(Model& model, const torch::Tensor& frames, const torch::Device& device) {
  const auto n = static_cast<size_t>(frames.size(0));
  const int chunk = model.frames;
  std::vector<torch::Tensor> chunks;
  LstmState state;
  for (size_t first = 0; first + 1 < n; first += static_cast<size_t>(chunk - 1)) {
    const size_t last = std::min(n - 1, first + static_cast<size_t>(chunk - 1));
    const torch::Tensor window =
        frames.slice(0, static_cast<int64_t>(first), static_cast<int64_t>(last) + 1)
            .unsqueeze(0)
            .to(device);
    const PoseOutput p = model.pose->forward(window, state);
    state = p.state;
    chunks.push_back(p.poses[0]);
  }
  return chunks.empty() ? torch::zeros({0, 6}) : torch::cat(chunks);
}

}  // namespace

torch::Tensor MirrorFrames(const torch::Tensor& frames, double cx) {
  const int64_t h = frames.size(-2), w = frames.size(-1);
  const torch::Tensor images = frames.reshape({-1, frames.size(-3), h, w});
  const auto options = images.options();
  // align_corners: -1 and 1 are the centres of the first and last pixel.
  const torch::Tensor u = (2.0 * cx - torch::arange(w, options)) * (2.0 / (w - 1)) - 1.0;
  const torch::Tensor v = torch::linspace(-1.0, 1.0, h, options);
  const torch::Tensor grid =
      torch::stack({u.view({1, w}).expand({h, w}), v.view({h, 1}).expand({h, w})}, 2)
          .unsqueeze(0)
          .expand({images.size(0), h, w, 2});
  namespace F = torch::nn::functional;
  return F::grid_sample(images, grid,
                        F::GridSampleFuncOptions().align_corners(true).padding_mode(torch::kBorder))
      .view(frames.sizes());
}

torch::Tensor AverageWithMirror(const NetworkOptions& network, const torch::Tensor& poses,
                                const torch::Tensor& mirrored) {
  const auto f64 = poses.options().dtype(torch::kDouble);
  const torch::Tensor sign = torch::tensor({-1.0, 1.0, 1.0, 1.0, -1.0, -1.0}, f64);  // tx..roll
  return ApplyMotionModel(network, 0.5 * (poses.to(f64) + sign * mirrored.to(f64)));
}

std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device, double mirror_cx) {
  torch::Tensor poses = CarriedPoses(model, frames, device);
  if (std::isfinite(mirror_cx))
    poses = AverageWithMirror(model.options, poses,
                              CarriedPoses(model, MirrorFrames(frames, mirror_cx), device));
  std::vector<Pose> steps;
  for (const PoseVector& r : PoseRows(poses)) steps.push_back(PoseFromVector(r));
  return steps;
}

std::vector<Pose> SnippetFromSteps(const std::vector<Pose>& steps, size_t first, int window) {
  std::vector<Pose> snippet(1, Pose::Identity());
  for (int k = 0; k + 1 < window; ++k) snippet.push_back(snippet.back() * steps.at(first + k));
  return snippet;
}

std::vector<std::vector<Pose>> ColdSnippets(Model& model, const torch::Tensor& frames, int window,
                                            int batch, const torch::Device& device,
                                            double mirror_cx) {
  const bool mirror = std::isfinite(mirror_cx);
  const int64_t n = frames.size(0);
  std::vector<std::vector<Pose>> out;
  for (int64_t first = 0; first + window <= n; first += batch) {
    std::vector<torch::Tensor> windows;
    for (int64_t f = first; f < std::min<int64_t>(first + batch, n - window + 1); ++f)
      windows.push_back(frames.slice(0, f, f + window));
    const torch::Tensor stacked = torch::stack(windows).to(device);
    torch::Tensor poses = model.pose->forward(stacked).poses;
    if (mirror)
      poses = AverageWithMirror(model.options, poses,
                                model.pose->forward(MirrorFrames(stacked, mirror_cx)).poses);
    for (int64_t i = 0; i < poses.size(0); ++i)
      out.push_back(WindowTrajectory(model.options.pose_net, PoseRows(poses[i])));
  }
  return out;
}

}  // namespace idvo::model
