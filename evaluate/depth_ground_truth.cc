#include "evaluate/depth_ground_truth.h"

#include "common/error.h"
#include "common/file_io.h"

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

namespace idvo::evaluate {

DepthValue ParseDepthValueName(const std::string& name) {
  return ParseEnumName<DepthValue>(name, "ground-truth depth value");
}

DuplicatePoints ParseDuplicatePointsName(const std::string& name) {
  return ParseEnumName<DuplicatePoints>(name, "duplicate-point rule");
}

namespace {

using Hit = std::pair<int32_t, float>;  // pixel index row * width + col, value

// The protocol: sorted by pixel then value, the first of each pixel is its smallest.
void KeepNearest(std::vector<Hit> hits, SparseDepth* map) {
  std::sort(hits.begin(), hits.end());
  for (size_t i = 0; i < hits.size(); ++i) {
    if (i > 0 && hits[i].first == hits[i - 1].first) continue;
    map->pixels.push_back(hits[i].first);
    map->values.push_back(hits[i].second);
  }
}

// SfMLearner's generate_depth_map, step by step, on the hits in scan order:
//   depth[y, x] = value                   -> each pixel keeps its last point
//   inds = y * (W - 1) + x - 1            -> (r, W-1) and (r+1, 0) share an index
//   for each index hit more than once: depth at its first point = min over its points
void KeepAsSfmLearner(const std::vector<Hit>& hits, int width, SparseDepth* map) {
  std::vector<size_t> order(hits.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return hits[a].first < hits[b].first; });
  std::vector<Hit> last;  // per pixel, in pixel order
  for (size_t k = 0; k < order.size(); ++k) {
    const Hit& hit = hits[order[k]];
    if (!last.empty() && last.back().first == hit.first) {
      last.back().second = hit.second;  // stable: a later point overwrites
    } else {
      last.push_back(hit);
    }
  }
  auto index = [&](int32_t pixel) {
    const int64_t row = pixel / width, col = pixel % width;
    return row * (width - 1) + col - 1;
  };
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;  // scan order again, then by index
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return index(hits[a].first) < index(hits[b].first); });
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin + 1;
    float smallest = hits[order[begin]].second;
    while (end < order.size() && index(hits[order[end]].first) == index(hits[order[begin]].first))
      smallest = std::min(smallest, hits[order[end++]].second);
    if (end - begin > 1) {
      const int32_t first = hits[order[begin]].first;  // stable: the first point in scan order
      const auto at =
          std::lower_bound(last.begin(), last.end(), Hit(first, -1e30f),
                           [](const Hit& a, const Hit& b) { return a.first < b.first; });
      at->second = smallest;
    }
    begin = end;
  }
  for (const Hit& hit : last) {
    map->pixels.push_back(hit.first);
    map->values.push_back(hit.second);
  }
}

}  // namespace

SparseDepth ProjectScan(const std::vector<ingest::VelodynePoint>& points,
                        const ingest::RawCalibration& calibration, int camera, int width,
                        int height, const GroundTruthProjection& projection) {
  const DepthValue value = projection.value;
  const int pixel_offset = projection.pixel_offset;
  // P_velo2im = P_rect_0c (3x4) * R_rect_00 (4x4) * velo_to_cam (4x4).
  const Eigen::Matrix<double, 3, 4> p = calibration.p_rect[static_cast<size_t>(camera)] *
                                        calibration.RectFromCam0() * calibration.cam0_from_velo;
  std::vector<Hit> hits;
  hits.reserve(points.size() / 4);
  for (const ingest::VelodynePoint& point : points) {
    if (!(point.x >= 0.0f)) continue;
    const Eigen::Vector4d x(point.x, point.y, point.z, 1.0);
    const Eigen::Vector3d uvw = p * x;
    const double u = uvw.x() / uvw.z(), v = uvw.y() / uvw.z();
    // std::nearbyint rounds half to even in the default rounding mode, as numpy.round.
    const double col = std::nearbyint(u) - pixel_offset, row = std::nearbyint(v) - pixel_offset;
    if (!(col >= 0 && row >= 0 && col < width && row < height)) continue;
    const float d = value == DepthValue::kVelodyneX ? point.x : static_cast<float>(uvw.z());
    hits.emplace_back(static_cast<int32_t>(row) * width + static_cast<int32_t>(col), d);
  }
  SparseDepth all;
  if (projection.duplicates == DuplicatePoints::kNearest) {
    KeepNearest(std::move(hits), &all);
  } else {
    KeepAsSfmLearner(hits, width, &all);
  }
  // Then depth <= 0 -> no ground truth (0 is "none" in the dense map anyway).
  SparseDepth map;
  map.width = width;
  map.height = height;
  map.pixels.reserve(all.pixels.size());
  map.values.reserve(all.pixels.size());
  for (size_t i = 0; i < all.pixels.size(); ++i) {
    if (all.values[i] > 0.0f) {
      map.pixels.push_back(all.pixels[i]);
      map.values.push_back(all.values[i]);
    }
  }
  return map;
}

cv::Mat SparseDepthMap(const std::vector<ingest::VelodynePoint>& points,
                       const ingest::RawCalibration& calibration, int camera, int width, int height,
                       const GroundTruthProjection& projection) {
  return ProjectScan(points, calibration, camera, width, height, projection).ToDense();
}

std::vector<DepthTestImage> ResolveTestImages(const std::string& root,
                                              const std::vector<ingest::ImageRef>& refs) {
  std::vector<DepthTestImage> images;
  images.reserve(refs.size());
  char frame[32];
  for (const ingest::ImageRef& ref : refs) {
    DepthTestImage image;
    image.ref = ref;
    std::snprintf(frame, sizeof(frame), "%010lld", static_cast<long long>(ref.frame));
    const std::string drive = root + "/" + ref.date + "/" + ref.drive;
    image.image_path = root + "/" + ingest::FormatImageRef(ref);
    image.scan_path = drive + "/velodyne_points/data/" + frame + ".bin";
    image.calibration_dir = root + "/" + ref.date;
    images.push_back(image);
  }
  return images;
}

cv::Size PngSize(const std::string& path) {
  CheckRegularFile(path);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr)
    throw InputError(path, 0, "cannot open (the test image gives the ground truth's size)");
  NoteInput(path);
  unsigned char header[24];
  const size_t n = std::fread(header, 1, sizeof(header), file);
  std::fclose(file);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n < 24 || std::memcmp(header, kSignature, 8) != 0 ||
      std::memcmp(header + 12, "IHDR", 4) != 0) {
    throw InputError(path, 0, "is not a PNG image");
  }
  auto be32 = [&](int at) {
    return (static_cast<uint32_t>(header[at]) << 24) |
           (static_cast<uint32_t>(header[at + 1]) << 16) |
           (static_cast<uint32_t>(header[at + 2]) << 8) | header[at + 3];
  };
  const uint32_t width = be32(16), height = be32(20);
  // PNG allows 1 .. 2^31 - 1; the maps built from this size are cv::Mat, so 2^16 is the bound.
  if (width == 0 || height == 0 || width > (1u << 16) || height > (1u << 16)) {
    throw InputError(path, 0,
                     "has an implausible image size " + std::to_string(width) + "x" +
                         std::to_string(height) + " in its header");
  }
  return cv::Size(static_cast<int>(width), static_cast<int>(height));
}

}  // namespace idvo::evaluate
