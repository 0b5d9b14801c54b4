#pragma once

#include "common/file_io.h"
#include "evaluate/depth_ground_truth.h"
#include "evaluate/depth_metrics.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace idvo::evaluate {

// Everything `idvo evaluate depth` needs; the CLI binds flags to these fields.
IDVO_ENUM(DepthResize, (kDepth, "depth"), (kDisparity, "disparity"));

// The group in --help of the settings a depth preset fixes.
inline constexpr const char* kDepthSettingsGroup = "Settings";

struct DepthEvalOptions {
  std::string preset;     // the protocol preset the settings started from (empty: none)
  std::string leakage;    // "flagged: ..." when evaluated despite training-store overlap
  std::string data_root;  // KITTI raw root holding the test drives (scans, calibration, images)
  std::string files;      // Eigen-style list; default <data_root>/test_files_eigen.txt
  std::string
      predictions;  // .npy N x H x W, .h5 (dataset "depth" or "disparity"), or a folder of PNGs
  bool disparity = false;  // the predictions are disparities (depth = 1 / disparity)
  // What is resized to the ground truth's size: depth (the protocol) or disparity, then
  // inverted (monodepth2).
  DepthResize resize = DepthResize::kDepth;
  GroundTruthProjection projection;  // velo-x, the MATLAB offset, the nearest point
  std::string gt_cache;   // read the ground truth from this cache (.h5 written by --export-gt)
  std::string export_gt;  // write the ground truth to this cache (.h5 sparse, or .npy dense)
  DepthMetricOptions metrics;
  bool skip_missing = false;  // skip test images whose scan or calibration is missing (counted)

  // The settings a preset fixes are in the group kDepthSettingsGroup.
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = DepthEvalOptions;
    v(IDVO_FIELD(S, preset).NoFlag().NullWhenEmpty());  // --preset is bound by the CLI
    v(IDVO_FIELD(S, leakage).NoFlag().NullWhenEmpty());
    v(IDVO_FIELD(S, data_root)
          .Flag("--data")
          .Help("KITTI raw root holding the test drives (scans, calibration, images)"));
    v(IDVO_FIELD(S, files).Help("Eigen-style list (default: <data>/test_files_eigen.txt)"));
    v(IDVO_FIELD(S, predictions)
          .Flag("--pred")
          .Required()
          .Help(".npy N x H x W float32, .h5 (dataset depth or disparity), or a PNG folder"));
    v(IDVO_FIELD(S, disparity).Help("The predictions are disparities (depth = 1 / disparity)"));
    v(IDVO_FIELD(S, gt_cache).Help("Read the ground truth from a cache written by --export-gt"));
    v(IDVO_FIELD(S, export_gt)
          .NotRecorded()
          .Help("Write the ground truth to this cache (.h5; also .npy if sizes agree)"));
    v(IDVO_FIELD(S, skip_missing)
          .Help("Skip test images whose scan or calibration is missing (counted)"));
    const char* settings = kDepthSettingsGroup;
    v(IDVO_FIELD(S, resize)
          .Flag("--resize-disparity")
          .SwitchTo(DepthResize::kDisparity)
          .Group(settings)
          .Help("Resize the disparity, then invert (monodepth2) instead of resizing depth (the "
                "protocol)"));
    v(IDVO_FIELD(S, projection).Inline().Group(settings));
    v(IDVO_FIELD(S, metrics).Inline().Group(settings));
  }

  void Check() const;  // throws InputError
};

struct DepthImageResult {
  size_t index = 0;  // position in the file list
  std::string name;  // the list line
  DepthErrors errors;
};

struct DepthReport {
  DepthEvalOptions options;
  std::vector<DepthImageResult> images;
  size_t listed = 0;   // images in the list
  size_t skipped = 0;  // missing scans or calibration (with skip_missing)
  std::vector<std::string> skipped_names;
  size_t empty = 0;  // images without a valid ground-truth pixel in the crop (not averaged)
  DepthErrors mean;  // mean over scored images
  double scale_median = 0,
         scale_std_ratio = 0;  // median of the per-image scales, std of scale / median
  double seconds_ground_truth = 0, seconds_metrics = 0;
};

// The ground truth of every listed image, in parallel (TBB), or from a cache.
struct DepthGroundTruth {
  std::vector<SparseDepth> maps;   // empty for a skipped image
  std::vector<std::string> names;  // list lines
  std::vector<bool> missing;
  GroundTruthProjection projection;
};
// With `wanted` (one flag per listed image), only the flagged images are projected; the
// others keep an empty map (the report draws a few images of a long list).
DepthGroundTruth BuildDepthGroundTruth(const std::string& data_root, const std::string& files,
                                       const GroundTruthProjection& projection, bool skip_missing,
                                       const std::vector<bool>& wanted = {});
// The cache: .h5 stores the sparse maps (pixel indices and values, deflated) with the list
// and the variant; .npy stores them dense, N x H x W float32 (all images of one size), for
// other tools. Reading a .npy needs the file list (`names`) it was made from.
void WriteDepthGroundTruth(const DepthGroundTruth& gt, const std::string& path, Replace replace);
DepthGroundTruth ReadDepthGroundTruth(const std::string& path,
                                      const std::vector<std::string>& names = {});

// Reads the predictions as N depth maps (CV_32F, metres; disparities inverted unless
// `keep_disparity`). Throws InputError for a wrong dtype, a truncated file, NaN or negative
// values (naming the image), or a missing PNG.
// The checks and the conversion of ReadDepthPredictions for maps already in memory (`path`
// names them in messages).
std::vector<cv::Mat> CheckDepthPredictions(std::vector<cv::Mat> maps, const std::string& path,
                                           const std::vector<std::string>& names, bool disparity,
                                           bool keep_disparity);
std::vector<cv::Mat> ReadDepthPredictions(const std::string& path,
                                          const std::vector<std::string>& names, bool disparity,
                                          bool keep_disparity);

// The image list evaluated from the scans: `files`, or <data_root>/test_files_eigen.txt.
// Throws InputError when that default is missing.
std::string DepthFileList(const DepthEvalOptions& options);

// With `predictions` (H x W CV_32F maps, one per listed image, as the file would hold them:
// disparities when options.disparity), those are scored instead of reading
// options.predictions, which then only names them in messages and in the report.
DepthReport EvaluateDepth(const DepthEvalOptions& options, Replace export_replace = Replace::kNever,
                          const std::vector<cv::Mat>* predictions = nullptr);

// A prediction resized to the ground truth's size as the protocol does (bilinear on depth;
// with `resize_disparity`, `prediction` holds disparities: resized, then inverted).
cv::Mat PredictionAtSize(const cv::Mat& prediction, cv::Size size, bool resize_disparity);

std::string DepthReportMarkdown(const DepthReport& report);
// schemas/depth_metrics.schema.json, version 2: also the inputs as absolute paths and, when
// given, where the per-image CSV was written (the CLI records it relative to the JSON's
// folder), so `idvo report` can find both.
// Version 3 added the preset to the settings.
inline constexpr int kDepthMetricsSchemaVersion = 3;
std::string DepthReportJson(const DepthReport& report, const std::string& csv_path = "");
// The same document as a JSON value (what the Python module returns as a dict).
nlohmann::json DepthReportDocument(const DepthReport& report, const std::string& csv_path = "");
std::string DepthReportCsv(const DepthReport& report);  // one line per image
std::string DepthProtocol(const DepthEvalOptions& options);

// Where `idvo evaluate depth` writes besides the Markdown on stdout (empty: not written), with
// the rules of evaluate/outputs.h: refused before any work when they exist (unless `force`),
// each written whole, the JSON naming the CSV relative to itself.
struct DepthOutputPaths {
  std::string json;  // --json FILE (schemas/depth_metrics.schema.json)
  std::string csv;   // --csv FILE: one line per image
  bool force = false;
};
struct DepthFiles {
  std::string markdown, json, csv;
};
// Also checks options.export_gt, the ground-truth cache EvaluateDepth writes.
void CheckDepthOutputs(const DepthOutputPaths& paths, const DepthEvalOptions& options);
DepthFiles RenderDepthFiles(const DepthReport& report, const DepthOutputPaths& paths);
// The CSV and the JSON, added to `out` (moved into place with the command's other outputs).
void StageDepthFiles(const DepthFiles& files, const DepthOutputPaths& paths, OutputSet* out);
// StageDepthFiles on their own.
void WriteDepthFiles(const DepthFiles& files, const DepthOutputPaths& paths);

}  // namespace idvo::evaluate
