#include "model/dhem.h"

#include <algorithm>
#include <cassert>

namespace idvo::model {

DhemWidths ComputeDhemWidths(const Eigen::Matrix3d& intrinsics, const Pose& source_from_target,
                             double depth_m, int width, int height, double gain,
                             double max_fraction) {
  assert(depth_m > 0.0 && width > 1 && height > 1);
  const Eigen::Matrix3d inverse = intrinsics.inverse();
  const double u_max = width - 1.0;
  const double v_max = height - 1.0;
  // Where a target pixel lands in the source; behind the source camera is out of view on
  // every side.
  bool behind = false;
  auto project = [&](double u, double v) {
    const Eigen::Vector3d point = depth_m * (inverse * Eigen::Vector3d(u, v, 1.0));
    const Eigen::Vector3d moved = source_from_target.topLeftCorner<3, 3>() * point +
                                  source_from_target.topRightCorner<3, 1>();
    const Eigen::Vector3d pixel = intrinsics * moved;
    if (pixel.z() <= 1e-6) {
      behind = true;
      return Eigen::Vector2d(0.0, 0.0);
    }
    return Eigen::Vector2d(pixel.x() / pixel.z(), pixel.y() / pixel.z());
  };
  DhemWidths w;
  for (double t : {0.0, 0.5, 1.0}) {
    w.left_px = std::max(w.left_px, -project(0.0, t * v_max).x());
    w.right_px = std::max(w.right_px, project(u_max, t * v_max).x() - u_max);
    w.top_px = std::max(w.top_px, -project(t * u_max, 0.0).y());
    w.bottom_px = std::max(w.bottom_px, project(t * u_max, v_max).y() - v_max);
  }
  const double cap_x = max_fraction * width;
  const double cap_y = max_fraction * height;
  if (behind) return DhemWidths{cap_x, cap_x, cap_y, cap_y};
  // Round-off of an identity motion is not motion (1e-6 px).
  for (double* side : {&w.left_px, &w.right_px, &w.top_px, &w.bottom_px})
    if (*side < 1e-6) *side = 0.0;
  w.left_px = std::min(gain * w.left_px, cap_x);
  w.right_px = std::min(gain * w.right_px, cap_x);
  w.top_px = std::min(gain * w.top_px, cap_y);
  w.bottom_px = std::min(gain * w.bottom_px, cap_y);
  return w;
}

}  // namespace idvo::model
