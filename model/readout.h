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

#include "common/geometry.h"
#include "model/objective.h"

#include <torch/torch.h>

#include <vector>

namespace idvo::model {

// The steps k_from_(k+1), k = 0 .. N-2, of the carried pass over `frames` [N, 3, H, W].
std::vector<Pose> CarriedSteps(Model& model, const torch::Tensor& frames,
                               const torch::Device& device);

// The snippet of `window` frames starting at `first`, cut from `steps` (first_from_cam, the
// first pose the identity).
std::vector<Pose> SnippetFromSteps(const std::vector<Pose>& steps, size_t first, int window);

// Every snippet of `window` frames of `frames` [N, 3, H, W] read cold (first_from_cam each), in
// batches of `batch` snippets.
std::vector<std::vector<Pose>> ColdSnippets(Model& model, const torch::Tensor& frames, int window,
                                            int batch, const torch::Device& device);

}  // namespace idvo::model
