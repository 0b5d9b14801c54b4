#pragma once

// Checkpoints: one LibTorch archive holding both networks, the optimizer's state, the LSTM
// state of the sampler's lanes and a JSON record (format, tool version, resolved options,
// iteration, sampler state, input size), written atomically.

#include "model/objective.h"

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <string>

namespace idvo::model {

inline constexpr const char* kCheckpointFormat = "idvo.checkpoint";
inline constexpr int kCheckpointVersion = 1;

// Writes `path` through a temporary sibling. `optimizer` and `lanes` may be null/undefined;
// `average` (TrainOptions::ema, may be null) is stored beside the weights.
void SaveCheckpoint(const std::string& path, Model& model, torch::optim::Adam* optimizer,
                    const LstmState& lanes, nlohmann::json record, Model* average = nullptr);

// The JSON record of a checkpoint; throws InputError naming `path` when the file is not an
// idvo checkpoint or of a newer version.
nlohmann::json ReadCheckpointRecord(const std::string& path);

// A model built from the record's network options and window, with the saved weights;
// `record` (optional) receives the checkpoint's JSON record from the same read.
Model LoadModel(const std::string& path, const torch::Device& device,
                nlohmann::json* record = nullptr);

// Restores the weights (and, when given, the optimizer and lane state) into `model`; into
// `average` (when given) the stored moving average, or the weights where none was stored.
void LoadCheckpointInto(const std::string& path, Model* model, torch::optim::Adam* optimizer,
                        LstmState* lanes, const torch::Device& device, Model* average = nullptr);

// Copies only the depth network of a checkpoint (`--init-depth`).
void LoadDepthInto(const std::string& path, Model* model, const torch::Device& device);

}  // namespace idvo::model
