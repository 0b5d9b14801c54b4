#pragma once

// The dynamic hard-edge mask (DHEM, the paper's §2.2): a hard 0/1 band at each border of the
// frame being reconstructed, covering the pixels the estimated motion carries out of the
// source's view. Torch-free so it can be tested on its own.

#include "common/geometry.h"

#include <Eigen/Core>

namespace idvo::model {

struct DhemWidths {
  double left_px = 0.0;
  double right_px = 0.0;
  double top_px = 0.0;
  double bottom_px = 0.0;
};

// Projects the target's border (three points on each side: the corners and the middle) at
// the robust depth `depth_m` (the median predicted depth) into the source with
// `source_from_target`, and takes how far each side lands outside the source's image. The
// band of a side is that outward displacement times `gain`, capped at `max_fraction` of the
// image width (left/right) or height (top/bottom). Forward motion widens the bands of the
// frame reconstructed from the later frame; yaw shifts width from one side to the other;
// no motion gives no band. Preconditions: depth_m > 0, width and height > 1.
DhemWidths ComputeDhemWidths(const Eigen::Matrix3d& intrinsics, const Pose& source_from_target,
                             double depth_m, int width, int height, double gain,
                             double max_fraction);

}  // namespace idvo::model
