#pragma once

// The direction of travel in the camera frame, from images alone (no poses): the translation
// direction of consecutive frame pairs by the five-point algorithm (Nister 2004) on tracked
// corners, and its median over many pairs. Road-vehicle cameras are mounted a little pitched
// (KITTI 00-10 and the generated rig: ty/tz ~ -0.019, the camera looks ~1 degree below the
// direction of travel), which the photometric loss hardly constrains (it trades ty for pitch
// and the road's depth); the trainer starts the pose network's constant motion along this
// estimate instead of "straight ahead" (model::TrainOptions::travel_direction).

#include <opencv2/core.hpp>

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace idvo::flow {

struct TravelDirectionOptions {
  int corners = 400;     // Shi-Tomasi corners tracked per pair (pyramidal Lucas-Kanade)
  int min_tracked = 30;  // fewer tracked corners: no estimate for the pair
  // Median corner displacement below this (pixels of a 416-pixel-wide image, scaled to the
  // actual width): the camera hardly moved and the direction is noise; no estimate.
  double min_flow_px = 1.0;
  // RANSAC inlier distance of the essential matrix, pixels of a 416-wide image (scaled). A
  // tight one matters: on the demo's store (208x64) the median of 100 pairs is off the
  // truth's by 0.010 rms at 1 px (0.5 px at 208), 0.003 at 0.2 px (with the 11-pixel window).
  double ransac_threshold_px = 0.2;
  int window_px = 11;  // Lucas-Kanade window (21 tracks worse at 208x64: 0.005 rms)
};

// The unit translation direction of the second camera's centre in the first camera's frame
// (prev_from_curr's translation, z forward) of one pair of 8-bit grey images of the same size
// with intrinsics `k` (pixels), sign chosen forward (z > 0); nullopt when the pair gives none.
std::optional<std::array<double, 3>> PairTravelDirection(const cv::Mat& previous_gray,
                                                         const cv::Mat& next_gray,
                                                         const cv::Matx33d& k,
                                                         const TravelDirectionOptions& options);

struct TravelDirection {
  double x_over_z = 0.0;  // median tx / tz over the pairs
  double y_over_z = 0.0;  // median ty / tz
  size_t pairs = 0;       // pairs that gave a direction (0: both ratios 0)
};

// The per-component median of tx/tz and ty/tz over `directions` (robust to the pairs whose
// corners sit on moving cars or whose motion is a turn).
TravelDirection MedianTravelDirection(const std::vector<std::array<double, 3>>& directions);

}  // namespace idvo::flow
