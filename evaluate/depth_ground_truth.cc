#include "evaluate/depth_ground_truth.h"

#include "common/error.h"

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace idvo::evaluate {

std::string DepthValueName(DepthValue value) {
  return value == DepthValue::kVelodyneX ? "velo-x" : "cam-z";
}

DepthValue ParseDepthValueName(const std::string& name) {
  if (name == "velo-x" || name == "velodyne-x") return DepthValue::kVelodyneX;
  if (name == "cam-z" || name == "camera-z") return DepthValue::kCameraZ;
  throw InputError("unknown ground-truth depth value \"" + name + "\" (expected velo-x or cam-z)");
}

SparseDepth ProjectScan(const std::vector<ingest::VelodynePoint>& points,
                        const ingest::RawCalibration& calibration, int camera, int width,
                        int height, DepthValue value, int pixel_offset) {
  // P_velo2im = P_rect_0c (3x4) * R_rect_00 (4x4) * velo_to_cam (4x4).
  const Eigen::Matrix<double, 3, 4> p = calibration.p_rect[static_cast<size_t>(camera)] *
                                        calibration.RectFromCam0() * calibration.cam0_from_velo;
  std::vector<std::pair<int32_t, float>> hits;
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
  // Where several points land on one pixel the smallest value wins; then depth < 0 -> none.
  std::sort(hits.begin(), hits.end());
  SparseDepth map;
  map.width = width;
  map.height = height;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (i > 0 && hits[i].first == hits[i - 1].first) continue;  // sorted: the first is the smallest
    if (hits[i].second > 0.0f) {
      map.pixels.push_back(hits[i].first);
      map.values.push_back(hits[i].second);
    }
  }
  return map;
}

cv::Mat SparseDepthMap(const std::vector<ingest::VelodynePoint>& points,
                       const ingest::RawCalibration& calibration, int camera, int width, int height,
                       DepthValue value, int pixel_offset) {
  return ProjectScan(points, calibration, camera, width, height, value, pixel_offset).ToDense();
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
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr)
    throw InputError(path, 0, "cannot open (the test image gives the ground truth's size)");
  unsigned char header[24];
  const size_t n = std::fread(header, 1, sizeof(header), file);
  std::fclose(file);
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n < 24 || std::memcmp(header, kSignature, 8) != 0 ||
      std::memcmp(header + 12, "IHDR", 4) != 0) {
    throw InputError(path, 0, "is not a PNG image");
  }
  auto be32 = [&](int at) {
    return static_cast<int>((header[at] << 24) | (header[at + 1] << 16) | (header[at + 2] << 8) |
                            header[at + 3]);
  };
  return cv::Size(be32(16), be32(20));
}

}  // namespace idvo::evaluate
