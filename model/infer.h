#pragma once

// `idvo infer`: predictions from a trained checkpoint, in the files the evaluators (and the
// community's scripts) read. Torch-free interface for the CLI.

#include "model/options.h"

#include <string>
#include <vector>

namespace idvo::model {

struct InferSummary {
  size_t items = 0;  // images (depth) or frames (pose)
  double seconds = 0.0;
  std::vector<std::string> outputs;
};

// Depth for every image of an Eigen-style list (test_files_eigen.txt), cropped and resized as
// the training store was, to one .npy N x H x W float32 of depths (1 / disparity) at the
// network's size; `idvo evaluate depth` resizes them to the ground truth as SfMLearner does.
// With `constant_m` the network is not run: the constant-depth baseline at the same size
// (with median scaling, which the protocol applies, any constant scores the same).
InferSummary RunInferDepth(const InferDepthOptions& options);

// Poses for KITTI odometry sequences: <out>/NN.txt, the full trajectory (KITTI 12 columns,
// camera 2, relative poses chained; the RCNN's LSTM state carried along the sequence), and
// <out>/snippets/NN/%06d.txt, SfMLearner snippet files (TUM, times from times.txt) of every
// `snippet_window` consecutive frames (the RCNN run on each window from a fresh state). The
// folder appears atomically.
InferSummary RunInferPose(const InferPoseOptions& options);

// The "Mean Odom." baseline in the same files: every step predicted as the mean ground-truth
// motion between consecutive frames of the training store's shots.
InferSummary RunMeanOdometry(const MeanOdometryOptions& options);

}  // namespace idvo::model
