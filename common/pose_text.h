#pragma once

// Poses and rotations read from text files: one reader for every module (evaluate's
// trajectories, imports and extrinsics, ingest's odometry poses and calibration), with the
// strictest checks any of them had.

#include "common/geometry.h"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace idvo {

// The largest max |R^T R - I| a rotation read from a file may have (files print ~7 digits).
inline constexpr double kMaxOrthonormalityError = 1e-3;

// Throws InputError(path, line, "<what>: not a rotation ...") unless `rotation` is orthonormal
// to kMaxOrthonormalityError with determinant +1 (a reflection is refused). `what` names the
// rotation in the message ("the 3x3 part" when empty).
void CheckRotation(const Eigen::Matrix3d& rotation, const std::string& path, int line,
                   const std::string& what = "");

// fields[offset, offset + 12) as a row-major 3x4 [R|t] (a KITTI pose line), its rotation
// checked. A field that is not a finite number is an InputError naming its column (1-based,
// counting from the line's first field), or "<what> number N" when `what` names the pose (a
// calibration key).
Pose ParseKittiPose(const std::vector<std::string_view>& fields, size_t offset,
                    const std::string& path, int line, const std::string& what = "");

}  // namespace idvo
