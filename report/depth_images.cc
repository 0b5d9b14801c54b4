#include "report/depth_images.h"

#include "common/error.h"
#include "evaluate/depth_evaluation.h"
#include "image/image_io.h"
#include "ingest/kitti_raw.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace idvo::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kDisplayWidth = 620;  // px of each panel on the page

// Inverse depth mapped to [0, 255] (near is bright), as depth maps are usually shown.
uchar InverseDepthLevel(float depth, double min_m, double max_m) {
  const double d = std::clamp(static_cast<double>(depth), min_m, max_m);
  const double v = (1.0 / d - 1.0 / max_m) / (1.0 / min_m - 1.0 / max_m);
  return static_cast<uchar>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
}

// The 256 colours of an OpenCV colour map.
std::vector<cv::Vec3b> ColorTable(cv::ColormapTypes map) {
  cv::Mat ramp(1, 256, CV_8UC1), colored;
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::applyColorMap(ramp, colored, map);
  std::vector<cv::Vec3b> table(256);
  for (int i = 0; i < 256; ++i) table[static_cast<size_t>(i)] = colored.at<cv::Vec3b>(0, i);
  return table;
}

DepthPanel MakePanel(const std::string& title, const cv::Mat& image) { return {title, image}; }

}  // namespace

std::vector<std::pair<size_t, std::string>> ChooseDepthSamples(
    const std::vector<double>& abs_rel, const std::vector<double>& list_index, int count) {
  std::vector<std::pair<size_t, std::string>> chosen;
  // Images without a finite abs_rel (no ground-truth pixel) are not ranked.
  std::vector<size_t> order;
  for (size_t i = 0; i < std::min(abs_rel.size(), list_index.size()); ++i) {
    if (std::isfinite(abs_rel[i]) && std::isfinite(list_index[i]) && list_index[i] >= 0) {
      order.push_back(i);
    }
  }
  const size_t n = order.size();
  if (n == 0 || count <= 0) return chosen;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return abs_rel[a] < abs_rel[b]; });
  std::vector<std::pair<size_t, std::string>> ranks = {
      {0, "lowest abs_rel"}, {n / 2, "median abs_rel"}, {n - 1, "highest abs_rel"}};
  for (int k = 1; k < count; ++k) {
    const size_t r = static_cast<size_t>(std::lround(static_cast<double>(k) * (n - 1) / count));
    ranks.emplace_back(r, "");
  }
  for (size_t r = 0; r < n; ++r) ranks.emplace_back(r, "");  // fills up when ranks repeat
  std::vector<bool> used(n, false);
  for (const auto& [rank, why] : ranks) {
    if (static_cast<int>(chosen.size()) >= count) break;
    if (used[rank]) continue;
    used[rank] = true;
    chosen.emplace_back(
        static_cast<size_t>(list_index[order[rank]]),
        why.empty() ? "abs_rel rank " + std::to_string(rank + 1) + " of " + std::to_string(n)
                    : why);
  }
  return chosen;
}

std::vector<std::pair<size_t, std::string>> ChooseDepthSamples(
    const std::vector<DepthInput>& inputs, int count) {
  for (const DepthInput& in : inputs) {
    if (!in.images) continue;
    auto chosen =
        ChooseDepthSamples(in.images->Numbers("abs_rel"), in.images->Numbers("index"), count);
    if (inputs.size() > 1) {
      for (auto& c : chosen) c.second += " of " + in.name;
    }
    return chosen;
  }
  std::vector<std::pair<size_t, std::string>> chosen;
  if (inputs.empty() || count <= 0) return chosen;
  const size_t listed = inputs[0].doc["images"]["listed"].get<size_t>();
  for (int k = 0; k < count && static_cast<size_t>(k) < listed; ++k) {
    chosen.emplace_back(static_cast<size_t>(k) * listed / static_cast<size_t>(count),
                        "evenly spaced in the list");
  }
  return chosen;
}

namespace {

// What the samples are drawn from: the list, the ground truth of the chosen images, the
// predictions and the settings the evaluation recorded.
struct SampleSources {
  std::string data_root;
  std::vector<std::string> names;
  evaluate::DepthGroundTruth gt;
  std::vector<cv::Mat> maps;
  evaluate::DepthEvalOptions settings;  // as recorded (DepthEvalOptions::Fields)
};

SampleSources ReadSampleSources(const DepthInput& input,
                                const std::vector<std::pair<size_t, std::string>>& chosen) {
  SampleSources sources;
  const json& in = input.doc["inputs"];
  sources.data_root = in["data_root"].get<std::string>();
  const std::string files = in["files"].get<std::string>();
  const std::string predictions = in["predictions"].get<std::string>();
  const std::string gt_cache = in["gt_cache"].get<std::string>();
  std::error_code ec;
  for (const std::string* path : {&files, &predictions}) {
    if (!fs::exists(*path, ec)) {
      throw InputError(input.source, 0,
                       "records " + *path +
                           " but it is not there (the report draws test images "
                           "from it; give --depth-images 0 to leave them out)");
    }
  }
  for (const auto& ref : ingest::ReadImageList(files)) {
    sources.names.push_back(ingest::FormatImageRef(ref));
  }
  for (const auto& c : chosen) {
    if (c.first >= sources.names.size()) {
      throw InputError(input.source, 0,
                       "has a per-image row for image " + std::to_string(c.first) +
                           " but the list " + files + " has " +
                           std::to_string(sources.names.size()));
    }
  }
  ReadFields(input.doc["settings"], &sources.settings, input.source);
  if (!gt_cache.empty()) {
    sources.gt = evaluate::ReadDepthGroundTruth(gt_cache, sources.names);
  } else {
    std::vector<bool> wanted(sources.names.size(), false);
    for (const auto& c : chosen) wanted[c.first] = true;
    sources.gt = evaluate::BuildDepthGroundTruth(sources.data_root, files,
                                                 sources.settings.projection, true, wanted);
  }
  sources.maps =
      evaluate::ReadDepthPredictions(predictions, sources.names, sources.settings.disparity,
                                     sources.settings.resize == evaluate::DepthResize::kDisparity);
  return sources;
}

// One test image's three panels: the image with the ground-truth points, the predicted depth
// as scored, and the relative error at the points.
DepthSample DrawSample(const DepthInput& input, const SampleSources& sources, size_t index,
                       const std::string& why) {
  const evaluate::DepthMetricOptions& metrics = sources.settings.metrics;
  const bool resize_disparity = sources.settings.resize == evaluate::DepthResize::kDisparity;
  static const std::vector<cv::Vec3b> magma = ColorTable(cv::COLORMAP_MAGMA);
  static const std::vector<cv::Vec3b> turbo = ColorTable(cv::COLORMAP_TURBO);
  const evaluate::SparseDepth& truth = sources.gt.maps[index];
  const cv::Size size(truth.width, truth.height);
  const cv::Mat pred = evaluate::PredictionAtSize(sources.maps[index], size, resize_disparity);
  const evaluate::DepthErrors errors = evaluate::ScoreDepth(pred, truth, metrics);

  DepthSample sample;
  sample.method = input.name;
  sample.image = sources.names[index];
  sample.index = index;
  sample.why = why;
  sample.abs_rel = errors.abs_rel;
  sample.scale = errors.scale;
  sample.points = errors.pixels;

  const double f = std::min(1.0, static_cast<double>(kDisplayWidth) / truth.width);
  const cv::Size shown(static_cast<int>(std::lround(truth.width * f)),
                       static_cast<int>(std::lround(truth.height * f)));
  // The camera image, or grey when the data root holds none (a ground-truth cache).
  cv::Mat rgb;
  const fs::path camera = fs::path(sources.data_root) / sources.names[index];
  std::error_code ec;
  if (fs::is_regular_file(camera, ec)) rgb = image::ReadPngColor(camera.string());
  if (rgb.empty()) rgb = cv::Mat(size, CV_8UC3, cv::Scalar(96, 96, 96));
  cv::resize(rgb, rgb, shown, 0, 0, cv::INTER_AREA);
  cv::Mat dim;
  cv::addWeighted(rgb, 0.45, cv::Mat(rgb.size(), rgb.type(), cv::Scalar(0, 0, 0)), 0.55, 0, dim);

  // The prediction as the evaluation scored it: scaled, clamped to the caps.
  cv::Mat scaled = pred * errors.scale;
  // Colours span inverse depth up to the 95th percentile of the ground truth's (as monodepth2
  // normalises its disparity images), the same scale for prediction and points.
  std::vector<double> inverse;
  inverse.reserve(truth.size());
  for (float d : truth.values) {
    if (d > metrics.min_depth_m && d < metrics.max_depth_m) inverse.push_back(1.0 / d);
  }
  std::sort(inverse.begin(), inverse.end());
  const double near_m =
      inverse.empty() ? std::max(metrics.min_depth_m, 1.0)
                      : std::max(metrics.min_depth_m, 1.0 / inverse[inverse.size() * 95 / 100]);
  cv::Mat levels(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      levels.at<uchar>(r, c) =
          InverseDepthLevel(scaled.at<float>(r, c), near_m, metrics.max_depth_m);
    }
  }
  cv::Mat depth_image;
  cv::applyColorMap(levels, depth_image, cv::COLORMAP_MAGMA);
  cv::resize(depth_image, depth_image, shown, 0, 0, cv::INTER_AREA);

  cv::Mat points_image = rgb.clone(), error_image = dim.clone();
  const cv::Rect crop = evaluate::CropRect(metrics.crop, size);
  for (size_t k = 0; k < truth.size(); ++k) {
    const float d = truth.values[k];
    if (!(d > metrics.min_depth_m && d < metrics.max_depth_m)) continue;
    const int r = truth.pixels[k] / truth.width, c = truth.pixels[k] % truth.width;
    const cv::Point at(static_cast<int>(c * f), static_cast<int>(r * f));
    cv::circle(points_image, at, 1, magma[InverseDepthLevel(d, near_m, metrics.max_depth_m)],
               cv::FILLED);
    if (!crop.contains(cv::Point(c, r))) continue;  // the metrics see only the crop
    const double p = std::clamp(static_cast<double>(scaled.at<float>(r, c)), metrics.min_depth_m,
                                metrics.max_depth_m);
    const double rel = std::abs(p - d) / d;
    const uchar level = static_cast<uchar>(std::lround(255.0 * std::min(rel / 0.3, 1.0)));
    cv::circle(error_image, at, 1, turbo[level], cv::FILLED);
  }
  // The evaluation crop, outlined on the error panel.
  cv::rectangle(error_image,
                cv::Rect(static_cast<int>(crop.x * f), static_cast<int>(crop.y * f),
                         static_cast<int>(crop.width * f), static_cast<int>(crop.height * f)),
                cv::Scalar(255, 255, 255), 1);
  sample.panels.push_back(MakePanel("image and ground-truth points", points_image));
  sample.panels.push_back(MakePanel("predicted depth", depth_image));
  sample.panels.push_back(MakePanel("relative error at the points", error_image));
  return sample;
}

}  // namespace

std::vector<DepthSample> DrawDepthSamples(
    const DepthInput& input, const std::vector<std::pair<size_t, std::string>>& chosen) {
  std::vector<DepthSample> samples;
  if (chosen.empty()) return samples;
  const SampleSources sources = ReadSampleSources(input, chosen);
  for (const auto& [index, why] : chosen) {
    if (sources.gt.missing[index] || sources.gt.maps[index].width == 0) continue;
    samples.push_back(DrawSample(input, sources, index, why));
  }
  return samples;
}

}  // namespace idvo::report
