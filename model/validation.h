#pragma once

// Validation during training (model/trainer.cc): the held-out shots and windows, the pose,
// depth and loss readings of one validation shared out between the workers, and the
// disparity histograms of disparity.csv.

#include "dataset/store.h"
#include "model/objective.h"
#include "model/trainer.h"

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace idvo::model {

class Workers;

// A window of a shot: its first frame.
struct WindowRef {
  uint32_t shot = 0;
  uint32_t start = 0;
};

// Held-out shots spread evenly over the store (deterministic).
std::vector<uint32_t> SpreadShots(size_t count, size_t held);

// Windows of the validation shots whose loss is computed (each frame starts one), spread
// evenly when there are more than `limit` (0: all).
std::vector<WindowRef> LossWindows(const dataset::SnippetStore& store,
                                   const std::vector<uint32_t>& shots, int window, int limit);

// Bins of disparity / its image's mean in disparity.csv (the last is open).
const std::vector<double>& DisparityBinEdges();

struct DisparityStats {
  std::vector<double> saturated;            // per scale: count of disparity > 9.9 (depth < 0.1)
  std::vector<std::vector<double>> counts;  // per scale and bin
  std::vector<double> pixels;               // per scale
  void Add(const std::vector<torch::Tensor>& disparities);
};

// One validation, shared out between the workers: batch k of the loss windows and shot k of
// the validation shots go to worker k mod world; the per-batch and per-window values come back
// to every worker and are put together in the single-process order, so the record is the one
// a single process computes with the same `batch` (the global batch).
ValidationRecord ValidateModel(Model& model, const dataset::SnippetStore& store,
                               const std::vector<uint32_t>& shots,
                               const std::vector<WindowRef>& loss_windows, int window,
                               const LossOptions& loss, const ObjectiveMode& training_mode,
                               int batch, const torch::Device& device, const Pose* mean_motion,
                               DisparityStats* disparity, bool mirror, Workers* workers);

}  // namespace idvo::model
