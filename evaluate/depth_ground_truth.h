#pragma once

#include "common/enum_names.h"
#include "common/fields.h"
#include "evaluate/depth_metrics.h"
#include "ingest/kitti_calibration.h"
#include "ingest/kitti_raw.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace idvo::evaluate {

// Which number a ground-truth pixel holds (protocols §3).
IDVO_ENUM(DepthValue,
          (kVelodyneX,
           "velo-x"),  // the point's forward distance in the Velodyne frame: the published tables'
                       // variant (SfMLearner, Zhou et al.; "vel_depth=True")
          (kCameraZ, "cam-z")  // the projective depth w of P_rect_02 (z in camera 02's rectified
                               // frame), as monodepth2's generate_depth_map
);
IDVO_ENUM_ALIASES(DepthValue, (kVelodyneX, "velodyne-x"), (kCameraZ, "camera-z"));

DepthValue ParseDepthValueName(const std::string& name);

// What happens where several scan points land on one pixel.
IDVO_ENUM(DuplicatePoints, (kNearest, "nearest"),  // the protocol: the smallest value wins
          (kSfmLearner,
           "sfmlearner")  // SfMLearner's (and monodepth's, monodepth2's) code as written: its
                          // sub2ind is row * (W - 1) + col - 1, so pixel (r, W-1) shares an index
                          // with (r+1, 0); every pixel keeps its last point in scan order, then
                          // each index hit more than once gets the smallest value of its points at
                          // the pixel of its first point. Differs from kNearest only in columns 0
                          // and W-1, outside both crops: for a bit-exact gt_depths.npz.
);

DuplicatePoints ParseDuplicatePointsName(const std::string& name);

// How a scan becomes a ground-truth map.
struct GroundTruthProjection {
  DepthValue value = DepthValue::kVelodyneX;
  int pixel_offset = 1;  // the protocol's "round(u) - 1" (MATLAB); 0 for a 0-based pixel grid
  DuplicatePoints duplicates = DuplicatePoints::kNearest;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = GroundTruthProjection;
    v(IDVO_FIELD(S, value)
          .Key("gt_value")
          .Flag("--gt-value")
          .Help("Ground-truth value: velo-x (the published tables, SfMLearner and monodepth2) or "
                "cam-z (depth along the camera axis)"));
    v(IDVO_FIELD(S, pixel_offset)
          .Flag("--no-matlab-offset")
          .SwitchTo(0)
          .Range(0, 1)
          .Help("Project the scans without the protocol's round(u) - 1 pixel offset"));
    v(IDVO_FIELD(S, duplicates)
          .Key("gt_duplicates")
          .Flag("--gt-duplicates")
          .Help("Several points on one pixel: nearest (the protocol) or sfmlearner (its sub2ind "
                "code, bit-exact gt_depths.npz; differs in columns 0 and W-1 only)"));
  }
};

// The sparse depth map of one scan, exactly as the protocol: P = P_rect_0c * R_rect_00 *
// [R|T]_velo_to_cam; points with velodyne x >= 0; [u v w] = P X; pixel = (round(u/w) - 1,
// round(v/w) - 1) with NumPy's round-half-to-even (the MATLAB offset of the original code);
// pixels inside width x height; where several points land the smallest value wins; no
// interpolation; 0 = no ground truth. CV_32F. `projection` picks the variants.
cv::Mat SparseDepthMap(const std::vector<ingest::VelodynePoint>& points,
                       const ingest::RawCalibration& calibration, int camera, int width, int height,
                       const GroundTruthProjection& projection = {});
// The same map in sparse form (no dense image is allocated).
SparseDepth ProjectScan(const std::vector<ingest::VelodynePoint>& points,
                        const ingest::RawCalibration& calibration, int camera, int width,
                        int height, const GroundTruthProjection& projection = {});

// One test image of an Eigen-style list, with the files its ground truth needs.
struct DepthTestImage {
  ingest::ImageRef ref;         // date, drive, camera, frame
  std::string image_path;       // <root>/<date>/<drive>/image_0c/data/<frame>.png
  std::string scan_path;        // <root>/<date>/<drive>/velodyne_points/data/<frame>.bin
  std::string calibration_dir;  // <root>/<date>
};
std::vector<DepthTestImage> ResolveTestImages(const std::string& root,
                                              const std::vector<ingest::ImageRef>& refs);

// The width and height of a PNG from its header (no decoding). Throws InputError when the file
// is missing or not a PNG.
cv::Size PngSize(const std::string& path);

}  // namespace idvo::evaluate
