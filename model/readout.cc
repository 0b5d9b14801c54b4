#include "model/readout.h"

#include "model/batch.h"
#include "model/odometry.h"

#include <algorithm>
#include <cmath>

namespace idvo::model {

namespace {

// The carried pass's pair motions (network vectors).
std::vector<PoseVector> CarriedRows(Model& model, const torch::Tensor& frames,
                                    const torch::Device& device) {
  const auto n = static_cast<size_t>(frames.size(0));
  const int chunk = model.frames;
  std::vector<PoseVector> steps(n > 0 ? n - 1 : 0);
  LstmState state;
  for (size_t first = 0; first + 1 < n; first += static_cast<size_t>(chunk - 1)) {
    const size_t last = std::min(n - 1, first + static_cast<size_t>(chunk - 1));
    const torch::Tensor window =
        frames.slice(0, static_cast<int64_t>(first), static_cast<int64_t>(last) + 1)
            .unsqueeze(0)
            .to(device);
    const PoseOutput p = model.pose->forward(window, state);
    state = p.state;
    const std::vector<PoseVector> rows = PoseRows(p.poses[0]);
    for (size_t k = 0; k < rows.size(); ++k) steps[first + k] = rows[k];
  }
  return steps;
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

void AverageWithMirror(const NetworkOptions& network, std::vector<PoseVector>* rows,
                       const std::vector<PoseVector>& mirrored) {
  static constexpr double kSign[6] = {-1, 1, 1, 1, -1, -1};  // tx ty tz pitch yaw roll
  for (size_t k = 0; k < rows->size(); ++k) {
    PoseVector& r = (*rows)[k];
    for (int j = 0; j < 6; ++j) r[j] = 0.5 * (r[j] + kSign[j] * mirrored.at(k)[j]);
    if (network.motion_model == "vehicle") {
      r[0] = r[2] * (network.direction_x + network.vehicle_lateral * r[4]);
      r[1] = r[2] * network.direction_y;
    }
  }
}

std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device, double mirror_cx) {
  std::vector<PoseVector> rows = CarriedRows(model, frames, device);
  if (std::isfinite(mirror_cx))
    AverageWithMirror(model.options, &rows,
                      CarriedRows(model, MirrorFrames(frames, mirror_cx), device));
  std::vector<Pose> steps;
  steps.reserve(rows.size());
  for (const PoseVector& r : rows) steps.push_back(PoseFromVector(r));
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
    const torch::Tensor poses = model.pose->forward(stacked).poses;
    const torch::Tensor mirrored =
        mirror ? model.pose->forward(MirrorFrames(stacked, mirror_cx)).poses : torch::Tensor();
    for (int64_t i = 0; i < poses.size(0); ++i) {
      std::vector<PoseVector> rows = PoseRows(poses[i]);
      if (mirror) AverageWithMirror(model.options, &rows, PoseRows(mirrored[i]));
      out.push_back(WindowTrajectory(model.options.pose_net, rows));
    }
  }
  return out;
}

}  // namespace idvo::model
