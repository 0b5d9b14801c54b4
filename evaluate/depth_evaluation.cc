#include "evaluate/depth_evaluation.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/depth_presets.h"
#include "evaluate/npy.h"
#include "h5/h5.h"
#include "image/image_io.h"
#include "ingest/kitti_calibration.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

namespace fs = std::filesystem;

namespace idvo::evaluate {

void DepthEvalOptions::Check() const {
  CheckFields(*this);  // --pred given, the ranges
  if (gt_cache.empty() && data_root.empty())
    throw InputError("give --data (the KITTI raw root) or --gt-cache");
  if (!gt_cache.empty() && !export_gt.empty())
    throw InputError(
        "--export-gt writes the ground truth built from --data; --gt-cache already is one");
  if (!(metrics.max_depth_m > metrics.min_depth_m)) {
    throw InputError("--min-depth must be below --max-depth");
  }
  if (metrics.scaling == DepthScaling::kFixed && !(metrics.fixed_scale > 0))
    throw InputError("--scaling fixed needs a positive factor");
  if (resize == DepthResize::kDisparity && !disparity) {
    throw InputError(preset.empty() ? "--resize-disparity needs --disparity predictions"
                                    : "--preset " + preset +
                                          " resizes disparities, then inverts them: give "
                                          "--disparity with the method's disparity file");
  }
}

std::string DepthProtocol(const DepthEvalOptions& o) {
  std::string scaling = o.metrics.scaling == DepthScaling::kMedian ? "per-image median scaling"
                        : o.metrics.scaling == DepthScaling::kFixed
                            ? "fixed scale " + FormatNumber(o.metrics.fixed_scale)
                            : "no scaling";
  return "eigen-split (SfMLearner eval_depth): ground truth from the Velodyne scan (" +
         EnumName(o.projection.value) + ", round-half-even" +
         (o.projection.pixel_offset == 1 ? std::string(" - 1 (MATLAB)")
                                         : std::string(", no offset")) +
         " pixels, " +
         (o.projection.duplicates == DuplicatePoints::kNearest
              ? std::string("nearest point wins")
              : std::string("duplicates as SfMLearner's sub2ind code")) +
         "), " + EnumName(o.resize) + " resized bilinearly to the ground truth, " +
         EnumName(o.metrics.crop) + " crop, " + FormatNumber(o.metrics.min_depth_m) + " < gt < " +
         FormatNumber(o.metrics.max_depth_m) + " m, " + scaling +
         ", prediction clamped to the caps; mean over images";
}

namespace {

void ResizePrediction(const cv::Mat& prediction, cv::Size size, bool resize_disparity,
                      cv::Mat* resized) {
  cv::resize(prediction, *resized, size, 0, 0, cv::INTER_LINEAR);
  if (resize_disparity) cv::divide(1.0, *resized, *resized);
}

}  // namespace

DepthGroundTruth BuildDepthGroundTruth(const std::string& data_root, const std::string& files,
                                       const GroundTruthProjection& projection, bool skip_missing,
                                       const std::vector<bool>& wanted) {
  const std::vector<ingest::ImageRef> refs = ingest::ReadImageList(files);
  if (refs.empty()) throw InputError(files, 0, "lists no test image");
  const std::vector<DepthTestImage> images = ResolveTestImages(data_root, refs);
  DepthGroundTruth gt;
  gt.projection = projection;
  gt.maps.resize(images.size());
  gt.missing.assign(images.size(), false);
  for (const auto& image : images) gt.names.push_back(ingest::FormatImageRef(image.ref));
  // One calibration per recording day, read before the parallel part.
  std::map<std::string, ingest::RawCalibration> calibrations;
  std::map<std::string, std::string> calibration_errors;
  if (!wanted.empty() && wanted.size() != images.size()) {
    throw std::invalid_argument("BuildDepthGroundTruth: one wanted flag per listed image");
  }
  auto is_wanted = [&](size_t i) { return wanted.empty() || wanted[i]; };
  for (size_t i = 0; i < images.size(); ++i) {
    const DepthTestImage& image = images[i];
    if (!is_wanted(i)) continue;
    if (calibrations.count(image.calibration_dir) ||
        calibration_errors.count(image.calibration_dir))
      continue;
    try {
      calibrations.emplace(image.calibration_dir,
                           ingest::ReadRawCalibration(image.calibration_dir));
    } catch (const InputError& e) {
      if (!skip_missing) throw;
      calibration_errors.emplace(image.calibration_dir, e.what());
    }
  }
  std::vector<std::string> errors(images.size());
  tbb::parallel_for(size_t{0}, images.size(), [&](size_t i) {
    const DepthTestImage& image = images[i];
    if (!is_wanted(i)) return;
    try {
      const auto calib = calibrations.find(image.calibration_dir);
      if (calib == calibrations.end()) {
        errors[i] = calibration_errors.at(image.calibration_dir);
        return;
      }
      std::error_code ec;
      if (!fs::is_regular_file(image.scan_path, ec)) {
        throw InputError(image.scan_path, 0,
                         "is missing (the ground truth of " + gt.names[i] + ")");
      }
      const std::vector<ingest::VelodynePoint> points = ingest::ReadVelodyneScan(image.scan_path);
      // The image gives the size; without it, the calibration's S_rect.
      cv::Size size;
      if (fs::is_regular_file(image.image_path, ec)) {
        size = PngSize(image.image_path);
      } else {
        const Eigen::Vector2d s = calib->second.s_rect[static_cast<size_t>(image.ref.camera)];
        size = cv::Size(static_cast<int>(s.x()), static_cast<int>(s.y()));
      }
      gt.maps[i] =
          ProjectScan(points, calib->second, image.ref.camera, size.width, size.height, projection);
    } catch (const InputError& e) {
      errors[i] = e.what();
    }
  });
  for (size_t i = 0; i < images.size(); ++i) {
    if (errors[i].empty()) continue;
    if (!skip_missing) throw InputError(errors[i]);
    gt.missing[i] = true;
  }
  return gt;
}

void WriteDepthGroundTruth(const DepthGroundTruth& gt, const std::string& path, Replace replace) {
  if (fs::path(path).extension() == ".npy") {
    // Dense N x H x W, written map by map (no N x H x W buffer in memory).
    for (size_t i = 0; i < gt.maps.size(); ++i) {
      if (gt.missing[i])
        throw InputError(path, 0, "a dense .npy cannot hold the skipped image " + gt.names[i]);
      if (gt.maps[i].width != gt.maps[0].width || gt.maps[i].height != gt.maps[0].height) {
        throw InputError(
            path, 0, "a dense .npy needs one image size; " + gt.names[i] + " differs (use .h5)");
      }
    }
    const size_t h = gt.maps.empty() ? 0 : static_cast<size_t>(gt.maps[0].height);
    const size_t w = gt.maps.empty() ? 0 : static_cast<size_t>(gt.maps[0].width);
    WriteNpyFloatItems(
        path, {gt.maps.size(), h, w},
        [&](size_t i, float* dense) {
          const SparseDepth& map = gt.maps[i];
          for (size_t k = 0; k < map.size(); ++k)
            dense[static_cast<size_t>(map.pixels[k])] = map.values[k];
        },
        replace);
    return;
  }
  StagedFile staged(path, replace);
  {
    const std::string& temporary = staged.temporary();
    h5::Handle file = h5::CreateFile(temporary);
    std::vector<int64_t> sizes, offsets = {0};
    std::vector<int32_t> pixels;
    std::vector<float> values;
    for (const SparseDepth& m : gt.maps) {
      sizes.push_back(m.height);
      sizes.push_back(m.width);
      pixels.insert(pixels.end(), m.pixels.begin(), m.pixels.end());
      values.insert(values.end(), m.values.begin(), m.values.end());
      offsets.push_back(static_cast<int64_t>(pixels.size()));
    }
    const hsize_t n = gt.maps.size();
    h5::WriteInts(file.get(), "sizes", {n, 2}, sizes, temporary);
    h5::WriteInts(file.get(), "offsets", {n + 1}, offsets, temporary);
    // Uncompressed: inflating 14 M values costs more than reading 100 MB (measured).
    h5::WriteInt32s(file.get(), "pixels", pixels, 0, temporary);
    h5::WriteFloats(file.get(), "values", {values.size()}, values, {}, 0, temporary);
    h5::WriteString(file.get(), "format", "idvo.depth_ground_truth", temporary);
    h5::WriteInt(file.get(), "format_version", 1, temporary);
    h5::WriteString(file.get(), "tool_version", kVersion, temporary);
    h5::WriteString(file.get(), "value", EnumName(gt.projection.value), temporary);
    h5::WriteInt(file.get(), "pixel_offset", gt.projection.pixel_offset, temporary);
    h5::WriteString(file.get(), "duplicates", EnumName(gt.projection.duplicates), temporary);
    h5::WriteString(file.get(), "files", DumpJson(nlohmann::json(gt.names)), temporary);
    h5::WriteString(file.get(), "missing", DumpJson(nlohmann::json(gt.missing)), temporary);
  }
  staged.Commit();
}

namespace {

// An array of depth maps must hold some and fit an image: no zero or absurd dimension (the
// maps are cv::Mat, sized in int).
void CheckMapShape(const std::vector<size_t>& shape, const std::string& path) {
  std::string text;
  for (size_t d : shape) text += (text.empty() ? "" : ", ") + std::to_string(d);
  if (shape.size() < 2) {
    throw InputError(path, 0, "has shape (" + text + "), expected N x H x W depth maps");
  }
  for (size_t d : shape) {
    if (d == 0 || d > (1u << 20)) {
      throw InputError(path, 0,
                       "has shape (" + text + "): every dimension must be between 1 and 1048576");
    }
  }
  if (shape[shape.size() - 1] * shape[shape.size() - 2] > (1u << 26)) {
    throw InputError(path, 0, "has shape (" + text + "): maps larger than 67 megapixels");
  }
}

}  // namespace

DepthGroundTruth ReadDepthGroundTruth(const std::string& path,
                                      const std::vector<std::string>& names) {
  DepthGroundTruth gt;
  if (fs::path(path).extension() == ".npy") {
    const NpyFloatArray array = ReadNpyFloat(path);
    if (array.shape.size() != 3)
      throw InputError(path, 0, "expected ground truth as an N x H x W array");
    CheckMapShape(array.shape, path);
    if (array.shape[0] != names.size()) {
      throw InputError(path, 0,
                       "holds " + std::to_string(array.shape[0]) + " maps but the file list has " +
                           std::to_string(names.size()) + " images");
    }
    const int h = static_cast<int>(array.shape[1]), w = static_cast<int>(array.shape[2]);
    gt.names = names;
    gt.missing.assign(names.size(), false);
    for (size_t i = 0; i < names.size(); ++i) {
      const cv::Mat dense(h, w, CV_32F,
                          const_cast<float*>(array.values.data()) + i * static_cast<size_t>(h * w));
      gt.maps.push_back(SparseDepth::FromDense(dense));
    }
    return gt;
  }
  h5::Handle file = h5::OpenFile(path);
  if (!h5::HasAttribute(file.get(), "format") ||
      h5::ReadString(file.get(), "format", path) != "idvo.depth_ground_truth") {
    throw InputError(
        path, 0, "is not an idvo ground-truth cache (written by idvo evaluate depth --export-gt)");
  }
  gt.projection.value = ParseDepthValueName(h5::ReadString(file.get(), "value", path));
  gt.projection.pixel_offset = static_cast<int>(h5::ReadInt(file.get(), "pixel_offset", path));
  if (h5::HasAttribute(file.get(), "duplicates")) {
    gt.projection.duplicates =
        ParseDuplicatePointsName(h5::ReadString(file.get(), "duplicates", path));
  }
  const nlohmann::json listed =
      ParseJson(h5::ReadString(file.get(), "files", path), path + ":files");
  const nlohmann::json missing =
      ParseJson(h5::ReadString(file.get(), "missing", path), path + ":missing");
  try {
    gt.names = listed.get<std::vector<std::string>>();
    gt.missing = missing.get<std::vector<bool>>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, 0,
                     "its attributes \"files\" and \"missing\" must be a list of names and a "
                     "list of true/false");
  }
  const std::vector<int64_t> sizes = h5::ReadInts(file.get(), "sizes", path);
  const std::vector<int64_t> offsets = h5::ReadInts(file.get(), "offsets", path);
  const std::vector<int32_t> pixels = h5::ReadInt32s(file.get(), "pixels", path);
  const std::vector<float> values = h5::ReadFloats(file.get(), "values", path);
  if (sizes.size() != 2 * gt.names.size() || offsets.size() != gt.names.size() + 1 ||
      gt.missing.size() != gt.names.size() || offsets.front() != 0 ||
      static_cast<size_t>(offsets.back()) != pixels.size() || pixels.size() != values.size()) {
    throw InputError(path, 0,
                     "is an inconsistent ground-truth cache (files, missing, sizes, offsets and "
                     "values disagree)");
  }
  gt.maps.resize(gt.names.size());
  for (size_t i = 0; i < gt.names.size(); ++i) {
    const std::string map = "map " + std::to_string(i) + " (" + gt.names[i] + ")";
    // Every index below is checked before it is used: a cache is a file like any other.
    if (offsets[i + 1] > static_cast<int64_t>(pixels.size()))
      throw InputError(path, 0,
                       map + ": its offset " + std::to_string(offsets[i + 1]) +
                           " lies beyond the " + std::to_string(pixels.size()) + " points");
    if (offsets[i + 1] < offsets[i])
      throw InputError(path, 0,
                       map + ": its offsets decrease (" + std::to_string(offsets[i]) + " then " +
                           std::to_string(offsets[i + 1]) + ")");
    if (gt.missing[i]) {  // a skipped image: no map
      if (offsets[i + 1] != offsets[i])
        throw InputError(path, 0, map + ": is listed as missing but holds points");
      continue;
    }
    CheckMapShape({static_cast<size_t>(std::max<int64_t>(0, sizes[2 * i])),
                   static_cast<size_t>(std::max<int64_t>(0, sizes[2 * i + 1]))},
                  path + " (" + map + ")");
    SparseDepth& m = gt.maps[i];
    m.height = static_cast<int>(sizes[2 * i]);
    m.width = static_cast<int>(sizes[2 * i + 1]);
    m.pixels.assign(pixels.begin() + offsets[i], pixels.begin() + offsets[i + 1]);
    m.values.assign(values.begin() + offsets[i], values.begin() + offsets[i + 1]);
    const int64_t area = static_cast<int64_t>(m.height) * m.width;
    for (size_t k = 0; k < m.size(); ++k) {
      if (m.pixels[k] < 0 || m.pixels[k] >= area || (k > 0 && m.pixels[k] <= m.pixels[k - 1]))
        throw InputError(path, 0, map + ": its pixel indices leave the map or are not increasing");
      if (!std::isfinite(m.values[k]) || m.values[k] <= 0.0f)
        throw InputError(path, 0, map + ": holds a depth that is not finite and positive");
    }
  }
  return gt;
}

std::vector<cv::Mat> CheckDepthPredictions(std::vector<cv::Mat> maps, const std::string& path,
                                           const std::vector<std::string>& names, bool disparity,
                                           bool keep_disparity) {
  const std::string what = disparity ? "disparity" : "depth";
  auto check_values = [&](const cv::Mat& m, size_t i) {
    for (int r = 0; r < m.rows; ++r) {
      const float* p = m.ptr<float>(r);
      for (int c = 0; c < m.cols; ++c) {
        if (!std::isfinite(p[c]) || p[c] < 0.0f || (disparity && p[c] == 0.0f)) {
          throw InputError(path, 0,
                           "prediction " + std::to_string(i) + " (" + names[i] + ") holds " +
                               (!std::isfinite(p[c]) ? "a NaN or infinite "
                                : p[c] < 0.0f        ? "a negative "
                                                     : "a zero ") +
                               what + " at row " + std::to_string(r) + ", column " +
                               std::to_string(c));
        }
      }
    }
  };
  if (maps.size() != names.size()) {
    throw InputError(path, 0,
                     "holds " + std::to_string(maps.size()) +
                         " predictions but the file list has " + std::to_string(names.size()) +
                         " images (expected one per line, in list order)");
  }
  for (size_t i = 0; i < maps.size(); ++i) {
    if (maps[i].type() != CV_32F || maps[i].dims != 2 || maps[i].empty())
      throw InputError(path, 0, "prediction " + std::to_string(i) + " is not an H x W float32 map");
    check_values(maps[i], i);
    if (disparity && !keep_disparity) {
      cv::Mat depth;
      cv::divide(1.0, maps[i], depth);  // 1 / 0 = +inf, clamped to the cap later
      maps[i] = depth;
    }
  }
  return maps;
}

std::vector<cv::Mat> ReadDepthPredictions(const std::string& path,
                                          const std::vector<std::string>& names, bool disparity,
                                          bool keep_disparity) {
  std::vector<cv::Mat> maps;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    // A folder of KITTI depth PNGs (uint16, metres x 256): <folder>/<list line> or
    // <folder>/%06d.png.
    for (size_t i = 0; i < names.size(); ++i) {
      char flat[32];
      std::snprintf(flat, sizeof(flat), "%06zu.png", i);
      std::string file = (fs::path(path) / names[i]).string();
      if (!fs::is_regular_file(file, ec)) file = (fs::path(path) / flat).string();
      cv::Mat png;
      try {
        png = image::ReadPngUnchanged(file);
      } catch (const InputError&) {
      }
      if (png.empty() || png.type() != CV_16U) {
        throw InputError(
            file, 0,
            "is missing or not a 16-bit depth PNG (expected " + names[i] + " or " + flat + ")");
      }
      cv::Mat depth;
      png.convertTo(depth, CV_32F, 1.0 / 256.0);
      maps.push_back(depth);
    }
  } else {
    // One buffer for all maps (each image a view into it), filled straight from the file.
    std::vector<size_t> shape;
    cv::Mat all;
    if (fs::path(path).extension() == ".npy") {
      const NpyHeader header = ReadNpyHeader(path);
      shape = header.shape;
      CheckMapShape(shape, path);
      const size_t rows = header.count() / shape.back();
      if (rows > static_cast<size_t>(std::numeric_limits<int>::max())) {
        throw InputError(path, 0, "holds more depth-map rows than one buffer can (2^31)");
      }
      all.create(static_cast<int>(rows), static_cast<int>(shape.back()), CV_32F);
      ReadNpyData(path, header, all.ptr<float>(0));
    } else {
      h5::Handle file = h5::OpenFile(path);
      const std::string dataset = h5::Exists(file.get(), "depth")       ? "depth"
                                  : h5::Exists(file.get(), "disparity") ? "disparity"
                                                                        : "";
      if (dataset.empty())
        throw InputError(path, 0, "has no dataset \"depth\" or \"disparity\" (N x H x W float32)");
      std::vector<hsize_t> dims = h5::Shape(file.get(), dataset, path);
      shape.assign(dims.begin(), dims.end());
      CheckMapShape(shape, path);  // before reading: the shape sizes the buffer
      std::vector<float> values = h5::ReadFloats(file.get(), dataset, path, &dims);
      all.create(
          static_cast<int>(values.size() / std::max<size_t>(1, shape.empty() ? 1 : shape.back())),
          static_cast<int>(shape.empty() ? 0 : shape.back()), CV_32F);
      std::copy(values.begin(), values.end(), all.ptr<float>(0));
    }
    // N x H x W; also N x 1 x H x W and N x H x W x 1 as some scripts save.
    if (shape.size() == 4 && shape[1] == 1) shape.erase(shape.begin() + 1);
    if (shape.size() == 4 && shape[3] == 1) {
      shape.pop_back();
      all = all.reshape(1, static_cast<int>(shape[0] * shape[1]));
    }
    if (shape.size() != 3)
      throw InputError(
          path, 0,
          "expected an N x H x W array of predictions, found rank " + std::to_string(shape.size()));
    const size_t h = shape[1];
    for (size_t i = 0; i < shape[0]; ++i) {
      maps.push_back(all.rowRange(static_cast<int>(i * h), static_cast<int>((i + 1) * h)));
    }
  }
  return CheckDepthPredictions(std::move(maps), path, names, disparity, keep_disparity);
}

std::string DepthFileList(const DepthEvalOptions& options) {
  if (!options.files.empty()) return options.files;
  const std::string files = (fs::path(options.data_root) / "test_files_eigen.txt").string();
  std::error_code ec;
  if (!fs::is_regular_file(files, ec)) {
    throw InputError(files, 0,
                     "is missing: give --files (the Eigen list, e.g. "
                     "shared/data/kitti/splits/test_files_eigen.txt)");
  }
  return files;
}

DepthReport EvaluateDepth(const DepthEvalOptions& options, Replace export_replace,
                          const std::vector<cv::Mat>* given) {
  options.Check();
  DepthReport report;
  report.options = options;
  const auto t0 = std::chrono::steady_clock::now();
  DepthGroundTruth gt;
  if (!options.gt_cache.empty()) {
    std::vector<std::string> names;
    if (fs::path(options.gt_cache).extension() == ".npy") {
      if (options.files.empty())
        throw InputError(options.gt_cache, 0, "a .npy ground truth needs --files (its image list)");
      for (const auto& ref : ingest::ReadImageList(options.files))
        names.push_back(ingest::FormatImageRef(ref));
    }
    gt = ReadDepthGroundTruth(options.gt_cache, names);
  } else {
    const std::string files = DepthFileList(options);
    report.options.files = files;
    gt = BuildDepthGroundTruth(options.data_root, files, options.projection, options.skip_missing);
    if (!options.export_gt.empty()) WriteDepthGroundTruth(gt, options.export_gt, export_replace);
  }
  report.options.projection = gt.projection;
  const auto t1 = std::chrono::steady_clock::now();
  const bool keep_disparity = options.resize == DepthResize::kDisparity;
  std::vector<cv::Mat> predictions =
      given != nullptr
          ? CheckDepthPredictions(*given, options.predictions, gt.names, options.disparity,
                                  keep_disparity)
          : ReadDepthPredictions(options.predictions, gt.names, options.disparity, keep_disparity);
  report.listed = gt.names.size();
  std::vector<DepthImageResult> results(gt.names.size());
  tbb::parallel_for(size_t{0}, gt.names.size(), [&](size_t i) {
    if (gt.missing[i]) return;
    // One buffer per thread: a fresh 1242 x 375 image per test image would be mapped and
    // faulted in anew each time (that, not the arithmetic, dominated the run).
    thread_local cv::Mat resized;
    ResizePrediction(predictions[i], cv::Size(gt.maps[i].width, gt.maps[i].height),
                     options.resize == DepthResize::kDisparity, &resized);
    results[i].index = i;
    results[i].name = gt.names[i];
    results[i].errors = ScoreDepth(resized, gt.maps[i], options.metrics);
  });
  std::vector<double> scales;
  for (size_t i = 0; i < results.size(); ++i) {
    if (gt.missing[i]) {
      ++report.skipped;
      report.skipped_names.push_back(gt.names[i]);
      continue;
    }
    if (results[i].errors.pixels == 0) {
      ++report.empty;
      continue;
    }
    report.images.push_back(results[i]);
    scales.push_back(results[i].errors.scale);
  }
  if (report.images.empty())
    throw InputError(options.predictions, 0, "no test image has ground truth inside the crop");
  DepthErrors& m = report.mean;
  for (const auto& r : report.images) {
    m.abs_rel += r.errors.abs_rel;
    m.sq_rel += r.errors.sq_rel;
    m.rmse += r.errors.rmse;
    m.rmse_log += r.errors.rmse_log;
    m.a1 += r.errors.a1;
    m.a2 += r.errors.a2;
    m.a3 += r.errors.a3;
    m.pixels += r.errors.pixels;
  }
  const double n = static_cast<double>(report.images.size());
  m.abs_rel /= n;
  m.sq_rel /= n;
  m.rmse /= n;
  m.rmse_log /= n;
  m.a1 /= n;
  m.a2 /= n;
  m.a3 /= n;
  // monodepth2's summary of the scales: median, and std of scale / median.
  report.scale_median = MedianOf(scales);
  double sum = 0, sum2 = 0;
  for (double s : scales) {
    sum += s / report.scale_median;
    sum2 += (s / report.scale_median) * (s / report.scale_median);
  }
  report.scale_std_ratio = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  const auto t2 = std::chrono::steady_clock::now();
  report.seconds_ground_truth = std::chrono::duration<double>(t1 - t0).count();
  report.seconds_metrics = std::chrono::duration<double>(t2 - t1).count();
  return report;
}

std::string DepthReportMarkdown(const DepthReport& r) {
  const DepthErrors& m = r.mean;
  auto f = [](double v) { return FormatNumber(v, 4); };
  std::string md = "# Depth evaluation (idvo " + std::string(kVersion) + ")\n\n";
  md += "Settings: `" + DepthSettingsLine(r.options) + "`\n\n";
  if (!r.options.leakage.empty()) md += "**Leakage " + r.options.leakage + "**\n\n";
  md += "Protocol: " + DepthProtocol(r.options) + ".\n\n";
  md +=
      "| images | abs_rel | sq_rel | rmse | rmse_log | a1 | a2 | a3 "
      "|\n|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  md += "| " + std::to_string(r.images.size()) + " | " + f(m.abs_rel) + " | " + f(m.sq_rel) +
        " | " + f(m.rmse) + " | " + f(m.rmse_log) + " | " + f(m.a1) + " | " + f(m.a2) + " | " +
        f(m.a3) + " |\n\n";
  md += "Scaling ratios: median " + f(r.scale_median) + ", std of ratio / median " +
        f(r.scale_std_ratio) + ".\n";
  md += std::to_string(r.listed) + " images listed, " + std::to_string(r.images.size()) + " scored";
  if (r.skipped > 0)
    md += ", " + std::to_string(r.skipped) + " skipped (missing scan or calibration)";
  if (r.empty > 0) md += ", " + std::to_string(r.empty) + " without ground truth in the crop";
  return md + ".\n";
}

cv::Mat PredictionAtSize(const cv::Mat& prediction, cv::Size size, bool resize_disparity) {
  cv::Mat resized;
  ResizePrediction(prediction, size, resize_disparity, &resized);
  return resized;
}

std::string DepthReportJson(const DepthReport& r, const std::string& csv_path) {
  return DumpJson(DepthReportDocument(r, csv_path), 2) + "\n";
}

nlohmann::json DepthReportDocument(const DepthReport& r, const std::string& csv_path) {
  const DepthEvalOptions& o = r.options;
  auto errors = [](const DepthErrors& e) {
    return nlohmann::json{
        {"abs_rel", e.abs_rel}, {"sq_rel", e.sq_rel}, {"rmse", e.rmse}, {"rmse_log", e.rmse_log},
        {"a1", e.a1},           {"a2", e.a2},         {"a3", e.a3},     {"pixels", e.pixels}};
  };
  nlohmann::json doc = {{"schema", "idvo.depth_metrics"},
                        {"schema_version", kDepthMetricsSchemaVersion},
                        {"tool", {{"name", "idvo"}, {"version", kVersion}}},
                        {"settings", FieldsToJson(o)},
                        {"protocol", DepthProtocol(o)},
                        {"images",
                         {{"listed", r.listed},
                          {"scored", r.images.size()},
                          {"skipped", r.skipped},
                          {"empty", r.empty},
                          {"skipped_names", r.skipped_names}}},
                        {"metrics", errors(r.mean)},
                        {"scale", {{"median", r.scale_median}, {"std_ratio", r.scale_std_ratio}}}};
  // "<...>" names predictions given in memory, not a file.
  auto absolute = [](const std::string& path) {
    return path.empty() || path.front() == '<' ? path
                                               : fs::absolute(path).lexically_normal().string();
  };
  doc["inputs"] = {{"data_root", absolute(o.data_root)},
                   {"files", absolute(o.files)},
                   {"predictions", absolute(o.predictions)},
                   {"gt_cache", absolute(o.gt_cache)}};
  if (!csv_path.empty()) doc["csv"] = csv_path;
  return doc;
}

std::string DepthReportCsv(const DepthReport& r) {
  std::string csv = "# " + DepthSettingsLine(r.options) +
                    "\nindex,image,pixels,scale,abs_rel,sq_rel,rmse,rmse_log,a1,a2,a3\n";
  for (const auto& image : r.images) {
    const DepthErrors& e = image.errors;
    AppendCsv(&csv, image.index, ',');
    csv += image.name + ",";
    AppendCsv(&csv, e.pixels, ',');
    for (double v : {e.scale, e.abs_rel, e.sq_rel, e.rmse, e.rmse_log, e.a1, e.a2})
      AppendCsv(&csv, v, ',');
    AppendCsv(&csv, e.a3, '\n');
  }
  return csv;
}

void CheckDepthOutputs(const DepthOutputPaths& paths, const DepthEvalOptions& options) {
  for (const std::string* path : {&paths.json, &paths.csv, &options.export_gt}) {
    if (!path->empty()) CheckFileOutputPath(*path, paths.force);
  }
}

DepthFiles RenderDepthFiles(const DepthReport& report, const DepthOutputPaths& paths) {
  return {DepthReportMarkdown(report),
          DepthReportJson(report, PathRelativeToFile(paths.csv, paths.json)),
          DepthReportCsv(report)};
}

void StageDepthFiles(const DepthFiles& files, const DepthOutputPaths& paths, OutputSet* out) {
  out->AddFile(paths.csv, files.csv);
  out->AddFile(paths.json, files.json);
}

void WriteDepthFiles(const DepthFiles& files, const DepthOutputPaths& paths) {
  OutputSet out(paths.force);
  StageDepthFiles(files, paths, &out);
  out.Commit();
}

}  // namespace idvo::evaluate
