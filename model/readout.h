#pragma once

// How the pose network is read out: one state convention for validation during training and
// for inference (`idvo infer pose`), so that what `best.pt` was chosen on is what its files
// score.
//
// "carried": the RCNN runs over a whole sequence in chunks of `frames` frames that overlap by
// one frame (the training windows: each starts on the previous one's last frame), its LSTM
// state carried from chunk to chunk, from zeros at the sequence's first frame; a snippet is cut
// from the chained steps of that pass. This is how the network is trained.
// "cold": every snippet runs through the network on its own, from a zero state (the reading of
// a network that sees only the snippet; training keeps a share of such windows).
// The snippet network of the sfmlearner preset has no state: both readings are its snippets.
//
// Either reading can be mirror-averaged (TrainOptions::mirror_readout; `mirror_cx` the
// principal point's column at the network's size, NaN: off): the network also reads the
// sequence mirrored about that column, a road scene seen in a mirror, whose motion is the
// original's with tx, yaw and roll negated (R = Rx Ry Rz: S R S with S = diag(-1, 1, 1)), and
// each pair's motion is the mean of the two readings with those signs undone. What the network
// outputs for every window alike (a turn on a straight road) cancels, and a sequence and its
// mirror read out as exact mirrors of each other. With the vehicle motion model the rotations
// and the forward motion are averaged and tx, ty then follow from the model again (the
// mirrored pass applies the unmirrored direction of travel).

#include "common/geometry.h"
#include "model/objective.h"

#include <torch/torch.h>

#include <functional>
#include <limits>
#include <vector>

namespace idvo::model {

// The steps k_from_(k+1), k = 0 .. N-2, of the carried pass over `frames` [N, 3, H, W].
std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device,
                               double mirror_cx = std::numeric_limits<double>::quiet_NaN());

// Both readings of the pairwise (idvo) network from one pass of its encoder over `frames`
// [N, 3, H, W]: the carried pass's steps (when `carried`) and every cold snippet of
// `cold_window` frames (when > 0), in batches of `batch` snippets. CarriedSteps and
// ColdSnippets are its halves; a caller that wants both encodes the sequence once this way.
struct PairReadings {
  std::vector<Pose> carried_steps;
  std::vector<std::vector<Pose>> cold_snippets;
};
PairReadings ReadPairs(Model& model, const torch::Tensor& frames, const torch::Device& device,
                       double mirror_cx, bool carried, int cold_window, int batch);

// A sequence's frames on demand: frames(first, last) gives frames [first, last) as
// [last - first, 3, H, W]. ReadPairs asks for consecutive chunks of 17 frames in order, each
// starting on the previous one's last frame, so a reader that decodes files keeps only those.
using FrameReader = std::function<torch::Tensor(int64_t first, int64_t last)>;
// ReadPairs over the `n` frames that `frames` reads (idvo infer pose: decoded chunk by chunk,
// so that a KITTI sequence never sits in memory whole).
PairReadings ReadPairs(Model& model, int64_t n, const FrameReader& frames,
                       const torch::Device& device, double mirror_cx, bool carried, int cold_window,
                       int batch);

// The snippet of `window` frames starting at `first`, cut from `steps` (first_from_cam, the
// first pose the identity).
std::vector<Pose> SnippetFromSteps(const std::vector<Pose>& steps, size_t first, int window);

// Every snippet of `window` frames of `frames` [N, 3, H, W] read cold (first_from_cam each), in
// batches of `batch` snippets.
std::vector<std::vector<Pose>> ColdSnippets(
    Model& model, const torch::Tensor& frames, int window, int batch, const torch::Device& device,
    double mirror_cx = std::numeric_limits<double>::quiet_NaN());

// Images [..., 3, H, W] mirrored about column `cx` (pixels; (W - 1) / 2 is a plain flip):
// output column u shows input column 2 cx - u, bilinear, the border column repeated.
torch::Tensor MirrorFrames(const torch::Tensor& frames, double cx);

// The mean of pair motions `poses` [..., 6] and the mirrored reading `mirrored` with tx, yaw and
// roll negated, in float64 (the vehicle model's tx, ty recomputed from the mean).
torch::Tensor AverageWithMirror(const NetworkOptions& network, const torch::Tensor& poses,
                                const torch::Tensor& mirrored);

}  // namespace idvo::model
