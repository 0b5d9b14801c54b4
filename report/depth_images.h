#pragma once

// Test images of a depth evaluation drawn for the report: the camera image with the
// ground-truth points, the predicted depth (scaled as the evaluation scaled it) and the error
// at the ground-truth points.

#include "report/inputs.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace idvo::report {

struct DepthPanel {
  std::string title;  // "image and ground-truth points", "predicted depth", ...
  cv::Mat image;      // BGR at the page's size; the report encodes it (JPEG, PNG for --png-dir)
};

struct DepthSample {
  std::string method;
  std::string image;  // the list line
  size_t index = 0;   // position in the list
  std::string why;    // "lowest abs_rel", "median abs_rel", ...
  double abs_rel = 0, scale = 1;
  size_t points = 0;  // ground-truth points in the evaluation mask
  std::vector<DepthPanel> panels;
};

// The images to draw, the same for every input so that methods are seen side by side: ranked
// by the first input that wrote its per-image CSV (lowest, median, highest abs_rel, then
// evenly spaced ranks), else evenly spaced in the list. Each with the reason.
std::vector<std::pair<size_t, std::string>> ChooseDepthSamples(
    const std::vector<DepthInput>& inputs, int count);

// Draws the chosen images (list index, reason) of one input. Reads the predictions, the
// ground truth (scans or the cache) and the camera images recorded in the JSON; throws
// InputError naming what is missing.
std::vector<DepthSample> DrawDepthSamples(
    const DepthInput& input, const std::vector<std::pair<size_t, std::string>>& chosen);

// The indices to draw for `count` images of the per-image `abs_rel` values (with their list
// indices): lowest, median and highest first, then evenly spaced ranks; each with the reason.
// Images whose abs_rel is not finite are left out.
std::vector<std::pair<size_t, std::string>> ChooseDepthSamples(
    const std::vector<double>& abs_rel, const std::vector<double>& list_index, int count);

}  // namespace idvo::report
