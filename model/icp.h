#pragma once

// The ICP of the 3D point-cloud alignment loss (Mahjourian et al. 2018), on the CPU with
// Eigen and without gradients: the loss sends the gradient through the residuals instead.
// Correspondences are projective (a point is matched to the target point on the pixel it
// projects to, as in KinectFusion) rather than nearest neighbours in a k-d tree: the target
// cloud comes from a depth map, so this finds the same neighbours for small motions in
// O(N), and the point-to-plane objective converges in a few steps.

#include "common/geometry.h"

#include <Eigen/Core>

#include <vector>

namespace idvo::model {

// A depth map back-projected in its own camera; pixels without depth have z <= 0.
struct PointGrid {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();
  std::vector<Eigen::Vector3d> points;  // row-major, width x height
};

struct IcpResult {
  Pose correction = Pose::Identity();  // applied to the source points, it aligns them
  std::vector<int> matches;            // per source point: grid index of its partner, or -1
  int matched = 0;
  int iterations = 0;  // steps taken (fewer when too few matches remain)
};

// Aligns `source` (points already expressed in the target's camera by the estimated motion)
// to `target` by point-to-plane ICP: `iterations` Gauss-Newton steps, matches farther than
// `max_distance_m` rejected. The matches returned are those of the final correction.
IcpResult ProjectiveIcp(const std::vector<Eigen::Vector3d>& source, const PointGrid& target,
                        int iterations, double max_distance_m);

}  // namespace idvo::model
