#pragma once

// Samples of the store (OpenCV images) to network tensors.

#include "dataset/sampler.h"
#include "model/objective.h"
#include "model/odometry.h"

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include <string>
#include <vector>

namespace idvo::model {

// CV_8UC3 RGB -> [3, H, W] float in [-1, 1] (SfMLearner's (x - 0.5) / 0.5).
torch::Tensor ImageToTensor(const cv::Mat& rgb);

// CV_32F depth (m, 0 = none) -> [1, H, W] float.
torch::Tensor DepthToTensor(const cv::Mat& depth);

// Windows of equal size -> a batch on `device` (frames, K, time steps; the ground-truth poses
// and depth maps when every sample has them).
Batch ToBatch(const std::vector<dataset::Sample>& samples, const torch::Device& device);

// The rows of one window's pose output [P, 6] as vectors (on the CPU, in double).
std::vector<PoseVector> PoseRows(const torch::Tensor& poses);

// "auto" (CUDA when this LibTorch build sees a GPU, else CPU), "cpu" or "cuda" (InputError
// when unavailable); sets LibTorch's intra-op threads (0: every core).
torch::Device ResolveDevice(DeviceChoice device, int threads);

}  // namespace idvo::model
