#include "model/readout.h"

#include "model/batch.h"
#include "model/odometry.h"

#include <algorithm>

namespace idvo::model {

std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device) {
  const auto n = static_cast<size_t>(frames.size(0));
  const int chunk = model.frames;
  std::vector<Pose> steps(n > 0 ? n - 1 : 0);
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
    for (size_t k = 0; k < rows.size(); ++k) steps[first + k] = PoseFromVector(rows[k]);
  }
  return steps;
}

std::vector<Pose> SnippetFromSteps(const std::vector<Pose>& steps, size_t first, int window) {
  std::vector<Pose> snippet(1, Pose::Identity());
  for (int k = 0; k + 1 < window; ++k) snippet.push_back(snippet.back() * steps.at(first + k));
  return snippet;
}

std::vector<std::vector<Pose>> ColdSnippets(Model& model, const torch::Tensor& frames, int window,
                                            int batch, const torch::Device& device) {
  const int64_t n = frames.size(0);
  std::vector<std::vector<Pose>> out;
  for (int64_t first = 0; first + window <= n; first += batch) {
    std::vector<torch::Tensor> windows;
    for (int64_t f = first; f < std::min<int64_t>(first + batch, n - window + 1); ++f)
      windows.push_back(frames.slice(0, f, f + window));
    const torch::Tensor poses = model.pose->forward(torch::stack(windows).to(device)).poses;
    for (int64_t i = 0; i < poses.size(0); ++i)
      out.push_back(WindowTrajectory(model.options.pose_net, PoseRows(poses[i])));
  }
  return out;
}

}  // namespace idvo::model
