#pragma once

#include "common/enum_names.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace idvo {

// A coordinate axis (of the world or of a camera).
IDVO_ENUM(Axis, (kX, "x"), (kY, "y"), (kZ, "z"));

// Pose convention (used everywhere in idvo).
//
// A pose is named by the frames it connects: `a_from_b` maps coordinates in frame b to
// coordinates in frame a, `x_in_a = a_from_b * x_in_b`, and composes as
// `a_from_c = a_from_b * b_from_c`. Trajectories hold `world_from_cam` poses: KITTI's
// `poses/NN.txt` line i maps camera-i coordinates into camera 0 at frame 0, and a TUM line
// gives the same transform as translation + quaternion. Cameras follow KITTI: x right,
// y down, z forward. Relative motion from frame i to j is `cam_i_from_cam_j =
// inv(world_from_cam_i) * world_from_cam_j`.
//
// Poses are stored as homogeneous 4x4 matrices exactly as read (files print rotations with
// ~7 digits, orthonormal to ~1e-7); functions that need a true rotation say so.
using Pose = Eigen::Matrix4d;

// The inverse of a rigid transform via the transpose of its rotation (what evo and
// SfMLearner compute). The KITTI devkit uses a general matrix inverse instead
// (`Pose::inverse()`); the two differ at the ~1e-7 level for 7-digit rotations.
Pose InverseRigid(const Pose& pose);

// Builds a pose from a rotation and a translation.
Pose MakePose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

// max |(R^T R - I)_ij|: how far a matrix is from orthonormal.
double OrthonormalityError(const Eigen::Matrix3d& rotation);

// The nearest rotation matrix (SVD, determinant +1).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& matrix);

// The SO(3) log map of a (nearly) orthonormal matrix as a rotation vector (axis * angle,
// radians), computed through the unit quaternion of the matrix: the same result as SciPy's
// `Rotation.from_matrix(R).as_rotvec()`, which evo uses, and well conditioned at small angles
// where `acos((trace - 1) / 2)` is not.
Eigen::Vector3d RotationLog(const Eigen::Matrix3d& rotation);

// |RotationLog(R)| in radians, in [0, pi].
double RotationAngle(const Eigen::Matrix3d& rotation);

// Rotation from a quaternion given as (qx, qy, qz, qw), normalised first.
Eigen::Matrix3d RotationFromQuaternion(double qx, double qy, double qz, double qw);

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kDegToRad = kPi / 180.0;

}  // namespace idvo
