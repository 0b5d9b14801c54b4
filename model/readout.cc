#include "model/readout.h"

#include "model/batch.h"
#include "model/odometry.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace idvo::model {

namespace {

// The encoder's features of every adjacent pair of the `n` frames that `frames` reads, [N-1, D],
// plain and (when `mirror_cx` is finite) mirrored about that column: computed once for the
// readouts whose windows share pairs, `chunk` pairs per pass of the encoder, each chunk's frames
// read once for both, so that neither the frames in memory nor the activations grow with the
// sequence.
std::pair<torch::Tensor, torch::Tensor> SequencePairFeatures(Model& model, int64_t n,
                                                             const FrameReader& frames,
                                                             const torch::Device& device,
                                                             double mirror_cx, int64_t chunk = 16) {
  std::vector<torch::Tensor> plain, mirrored;
  const bool mirror = std::isfinite(mirror_cx);
  for (int64_t first = 0; first + 1 < n; first += chunk) {
    const int64_t last = std::min(n - 1, first + chunk);  // the chunk's last frame
    const torch::Tensor x = frames(first, last + 1).to(device);
    plain.push_back(model.pose->PairFeatures(x.unsqueeze(0))[0]);
    if (mirror)
      mirrored.push_back(model.pose->PairFeatures(MirrorFrames(x, mirror_cx).unsqueeze(0))[0]);
  }
  return {torch::cat(plain), mirror ? torch::cat(mirrored) : torch::Tensor()};
}

// The carried pass's pair motions [N-1, 6]: the recurrence over the sequence's pair features in
// chunks of the training window's pairs, the state carried from chunk to chunk.
torch::Tensor CarriedPoses(Model& model, const torch::Tensor& features) {
  const int64_t pairs = features.size(0), chunk = model.frames - 1;
  std::vector<torch::Tensor> chunks;
  LstmState state;
  for (int64_t first = 0; first < pairs; first += chunk) {
    const PoseOutput p = model.pose->FromPairFeatures(
        features.slice(0, first, std::min(pairs, first + chunk)).unsqueeze(0), state);
    state = p.state;
    chunks.push_back(p.poses[0]);
  }
  return chunks.empty() ? torch::zeros({0, 6}) : torch::cat(chunks);
}

// Every cold snippet's pair motions [S, window-1, 6] from the shared pair features, `batch`
// snippets per pass of the recurrence.
torch::Tensor ColdPoses(Model& model, const torch::Tensor& features, int window, int batch) {
  const int64_t snippets = features.size(0) - (window - 1) + 1;
  std::vector<torch::Tensor> out;
  for (int64_t first = 0; first < snippets; first += batch) {
    std::vector<torch::Tensor> windows;
    for (int64_t f = first; f < std::min<int64_t>(first + batch, snippets); ++f)
      windows.push_back(features.slice(0, f, f + window - 1));
    out.push_back(model.pose->FromPairFeatures(torch::stack(windows)).poses);
  }
  return torch::cat(out);
}

// The snippet network (sfmlearner) reads each window whole: every snippet its own pass.
std::vector<std::vector<Pose>> SnippetNetworkSnippets(Model& model, const torch::Tensor& frames,
                                                      int window, int batch,
                                                      const torch::Device& device) {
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

PairReadings ReadPairs(Model& model, int64_t n, const FrameReader& frames,
                       const torch::Device& device, double mirror_cx, bool carried, int cold_window,
                       int batch) {
  TORCH_CHECK(model.options.pose_net != PoseNetMode::kSfmLearner,
              "the pairwise readings need the pairwise pose network");
  PairReadings out;
  carried = carried && n >= 2;
  const bool cold = cold_window > 0 && n >= cold_window;
  if (!carried && !cold) return out;
  // One pass of the encoder (two with the mirror) for both readings: each pair is encoded once,
  // not once per snippet that holds it (window - 1 times) and once more for the carried pass.
  const std::pair<torch::Tensor, torch::Tensor> both =
      SequencePairFeatures(model, n, frames, device, mirror_cx);
  const torch::Tensor& features = both.first;
  const torch::Tensor& mirrored = both.second;
  auto read = [&](auto&& poses_of) {
    const torch::Tensor poses = poses_of(features);
    return mirrored.defined() ? AverageWithMirror(model.options, poses, poses_of(mirrored)) : poses;
  };
  if (carried) {
    const torch::Tensor poses =
        read([&](const torch::Tensor& f) { return CarriedPoses(model, f); });
    for (const PoseVector& r : PoseRows(poses)) out.carried_steps.push_back(PoseFromVector(r));
  }
  if (cold) {
    const torch::Tensor poses =
        read([&](const torch::Tensor& f) { return ColdPoses(model, f, cold_window, batch); });
    for (int64_t i = 0; i < poses.size(0); ++i)
      out.cold_snippets.push_back(WindowTrajectory(model.options.pose_net, PoseRows(poses[i])));
  }
  return out;
}

PairReadings ReadPairs(Model& model, const torch::Tensor& frames, const torch::Device& device,
                       double mirror_cx, bool carried, int cold_window, int batch) {
  return ReadPairs(
      model, frames.size(0),
      [&frames](int64_t first, int64_t last) { return frames.slice(0, first, last); }, device,
      mirror_cx, carried, cold_window, batch);
}

std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device, double mirror_cx) {
  return ReadPairs(model, frames, device, mirror_cx, /*carried=*/true, /*cold_window=*/0, 0)
      .carried_steps;
}

std::vector<Pose> SnippetFromSteps(const std::vector<Pose>& steps, size_t first, int window) {
  std::vector<Pose> snippet(1, Pose::Identity());
  for (int k = 0; k + 1 < window; ++k) snippet.push_back(snippet.back() * steps.at(first + k));
  return snippet;
}

std::vector<std::vector<Pose>> ColdSnippets(Model& model, const torch::Tensor& frames, int window,
                                            int batch, const torch::Device& device,
                                            double mirror_cx) {
  if (frames.size(0) < window) return {};
  if (model.options.pose_net == PoseNetMode::kSfmLearner)
    return SnippetNetworkSnippets(model, frames, window, batch, device);
  return ReadPairs(model, frames, device, mirror_cx, /*carried=*/false, window, batch)
      .cold_snippets;
}

}  // namespace idvo::model
