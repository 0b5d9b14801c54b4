#pragma once

#include "common/enum_names.h"
#include "common/fields.h"
#include "evaluate/trajectory.h"

#include <cstdint>
#include <string>
#include <vector>

// Importing the estimates of learned-VO methods, which seldom write what the KITTI devkit
// reads: relative poses in several rotation forms, stamps in ms/us/ns, poses of another sensor
// (LiDAR, IMU body) than the ground truth's camera, stamps that differ from the ground truth's.
namespace idvo::evaluate {

// ---- Relative-pose files ----------------------------------------------------------------

// How the rotation of one relative-pose line is written.
IDVO_ENUM(
    RotationForm,
    (kMatrix,
     "matrix"),  // 12 numbers: row-major 3x4 [R|t]; R orthonormal to kMaxOrthonormalityError
    (kEuler,
     "euler"),  // tx ty tz a b c: Euler angles in RelativeFormat::euler_order (SciPy from_euler)
    (kAxisAngle,
     "axis-angle"),  // tx ty tz rx ry rz: rotation vector, axis * angle (angle = its norm, radians)
    (kQuaternion,
     "quaternion")  // tx ty tz qx qy qz qw (or tx ty tz qw qx qy qz); unit norm to 1e-2
);

// Which motion a line holds.
IDVO_ENUM(RelativeDirection, (kCurrentFromNext, "i-from-next"),  // line i is cam_i_from_cam_{i+1}:
                                                                 // frame i+1's pose in frame i
          (kNextFromCurrent, "next-from-i")  // line i is cam_{i+1}_from_cam_i, the inverse
);

// The order of a quaternion's four numbers.
IDVO_ENUM(QuaternionOrder, (kXyzw, "xyzw"),  // qx qy qz qw (TUM, SciPy, Eigen's coeffs())
          (kWxyz, "wxyz"));                  // qw qx qy qz

struct RelativeFormat {
  RotationForm rotation = RotationForm::kMatrix;  // how each line writes its rotation
  // kEuler only: 3 letters of x, y, z as SciPy's Rotation.from_euler takes them: lowercase
  // for extrinsic rotations about the fixed axes ("xyz": R = R_z(c) R_y(b) R_x(a)), uppercase
  // for intrinsic rotations about the rotating axes ("ZYX": R = R_Z(a) R_Y(b) R_X(c)).
  std::string euler_order = "xyz";
  bool degrees = false;  // kEuler only: angles in degrees instead of radians
  QuaternionOrder quaternion_order = QuaternionOrder::kXyzw;          // kQuaternion only
  RelativeDirection direction = RelativeDirection::kCurrentFromNext;  // see above

  // The flags of the form besides the rotation (PredictionImport sets that with --relative);
  // not recorded one by one: the settings record RelativeFormatText's sentence.
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = RelativeFormat;
    v(IDVO_FIELD(S, rotation).NoFlag().NotRecorded());
    v(IDVO_FIELD(S, euler_order)
          .NotRecorded()
          .Help("Euler order as SciPy's from_euler: lowercase extrinsic (xyz), uppercase "
                "intrinsic (ZYX)"));
    v(IDVO_FIELD(S, degrees).NotRecorded().Help("Euler angles in degrees"));
    v(IDVO_FIELD(S, quaternion_order).NotRecorded().Help("xyzw (TUM, SciPy) or wxyz"));
    v(IDVO_FIELD(S, direction)
          .Flag("--relative-direction")
          .NotRecorded()
          .Help("i-from-next: line i is frame i+1's pose in frame i (cam_i_from_cam_i+1); "
                "next-from-i: its inverse"));
  }

  // Throws InputError when euler_order is not one of the 12 valid orders (kEuler only).
  void Check() const;
};

// One line stating the convention, for reports and --help, e.g. "relative poses
// cam_i_from_cam_i+1 (line i: motion from frame i to i+1), 6-DoF tx ty tz + Euler xyz
// (extrinsic, SciPy) in rad, chained from the identity: world_from_cam_0 = I,
// world_from_cam_i+1 = world_from_cam_i * rel_i".
std::string RelativeFormatText(const RelativeFormat& format);

// "matrix", "euler", "axis-angle", "quaternion" and back; unknown names throw InputError

RotationForm ParseRotationFormName(const std::string& name);

// The rotation of SciPy's `Rotation.from_euler(order, angles_rad).as_matrix()`: `order` is
// one of the 12 orders of 3 axes with no axis twice in a row (xyz, xzy, yxz, yzx, zxy, zyx,
// xyx, xzx, yxy, yzy, zxz, zyz), all lowercase (extrinsic) or all uppercase (intrinsic);
// angles_rad(k) turns about the k-th letter. Throws InputError for any other order string.
Eigen::Matrix3d RotationFromEuler(const std::string& order, const Eigen::Vector3d& angles_rad);

// Reads a file of relative poses, one per data line (blank and `#` lines skipped; fields
// separated by spaces, tabs or commas), and chains them: world_from_cam_0 = I,
// world_from_cam_{i+1} = world_from_cam_i * cam_i_from_cam_{i+1}. N lines give N+1 poses
// with frame ids 0..N, format kKitti, `path` set, no timestamps. Each relative rotation is
// checked (orthonormal matrix, unit quaternion) and then projected onto SO(3), so that the
// chain of thousands of products stays a rotation. Throws InputError `path:line: ...` for a
// wrong field count or a bad number or rotation, and for a file without data lines.
Trajectory ReadRelativeTrajectory(const std::string& path, const RelativeFormat& format);

// ---- Timestamp units --------------------------------------------------------------------

IDVO_ENUM(TimeUnit, (kAuto, "auto"), (kSeconds, "s"), (kMilliseconds, "ms"), (kMicroseconds, "us"),
          (kNanoseconds, "ns"));

TimeUnit ParseTimeUnitName(const std::string& name);

// 1, 1e-3, 1e-6, 1e-9. `unit` must not be kAuto (resolve it with DetectTimeUnit first).
double SecondsPerUnit(TimeUnit unit);

struct TimeUnitChoice {
  TimeUnit unit = TimeUnit::kSeconds;  // never kAuto
  std::string reason;                  // one sentence for the report
};

// Guesses the unit of an estimate's raw stamps from the ground truth's stamps (seconds).
// Each of s, ms, us, ns is scored on how well the converted stamps agree with the ground
// truth, summed in decades: the fraction of the estimate's time range inside the ground
// truth's, the fraction of the ground truth's range the estimate covers, and the ratio of
// the median stamp steps. The first two separate epoch stamps (only one unit overlaps); the
// steps separate stamps that start at 0, where every unit smaller than the right one fits
// inside the ground truth. A wrong unit loses about 3 decades; a unit is taken on its overlap
// only when it loses less than 2.5. When no unit overlaps (or none that well: a constant
// offset, say), the closest median step decides and the reason says the ranges do not
// overlap (or do not agree). Ties go to the larger unit (s first). Empty input gives s.
TimeUnitChoice DetectTimeUnit(const std::vector<double>& est_stamps_raw,
                              const std::vector<double>& ref_stamps_s);

// Multiplies t->timestamps_s by SecondsPerUnit(unit); `unit` must not be kAuto.
void ConvertStamps(Trajectory* t, TimeUnit unit);

// ---- Diagnosis --------------------------------------------------------------------------

// One sentence saying why no estimate stamp (plus `offset_s`) associates with a ground-truth
// stamp within `max_diff_s`, checked in this order: the estimate's stamps look like another
// unit ("... look like ns (1e9 times ...): pass --time-unit ns"); the ranges do not overlap
// ("no overlap in time: ground truth a-b s, estimate c-d s (a constant offset of x s? pass
// --time-offset y)"); the ranges overlap but the stamps are farther apart than max_diff_s
// ("... (median nearest difference z s): raise --max-time-diff ...").
std::string DiagnoseNoMatch(const std::vector<double>& ref_s, const std::vector<double>& est_s,
                            double max_diff_s, double offset_s);

// One sentence for a KITTI-12 estimate whose pose count differs from the ground truth's:
// names both counts and the likely cause (relative poses chain to N+1 poses; a partial
// estimate needs frame ids: a 13-column KITTI file or a TUM file).
std::string DiagnoseCountMismatch(size_t ref_poses, size_t est_poses);

// ---- Interpolation ----------------------------------------------------------------------

// The estimate's poses at the ground truth's stamps: for each ref_stamps_s[k] inside
// [first, last] estimate stamp (inclusive), translation interpolated linearly and rotation by
// SLERP between the two bracketing estimate poses; a stamp equal to an estimate stamp gives
// that pose exactly. Stamps outside are left out (no extrapolation). The result has
// timestamps_s = the kept reference stamps, frame_ids = their ref_frame_ids (the reference
// index k when ref_frame_ids is empty, otherwise it must be as long as ref_stamps_s),
// format kTum and path = est.path. Throws InputError naming est.path when the estimate has
// no stamps or they do not increase strictly.
Trajectory InterpolateAt(const Trajectory& est, const std::vector<double>& ref_stamps_s,
                         const std::vector<int64_t>& ref_frame_ids);

// ---- A fixed extrinsic ------------------------------------------------------------------

// How a fixed transform E changes every estimate pose P.
IDVO_ENUM(ExtrinsicSide,
          // P' = E P E^-1: the same change of frame at both ends, for poses of another sensor
          // rigidly mounted on the vehicle. KITTI odometry: the devkit's ground truth holds
          // camera-0 poses, a LiDAR odometry gives velodyne poses P_v (world = velodyne at frame
          // 0), and the camera poses are Tr * P_v * inv(Tr) with Tr = cam0_from_velo, the `Tr:`
          // line of the sequence's calib.txt.
          (kConjugate, "conjugate"),
          // P' = P E with E = body_from_cam: world_from_cam = world_from_body * body_from_cam,
          // keeping the estimate's world frame.
          (kRight, "right"),
          // P' = E P with E = new_world_from_world: re-expresses the poses in another world frame.
          (kLeft, "left"));

ExtrinsicSide ParseExtrinsicSideName(const std::string& name);

// Parses an extrinsic given on the command line: 12 numbers separated by commas or spaces
// (row-major 3x4 [R|t]), or "FILE:KEY" reading the line "KEY: 12 numbers" of a KITTI calib
// file (odometry calib.txt has P0..P3 and Tr; use Tr). The rotation part must be orthonormal
// to kMaxOrthonormalityError with determinant > 0 (so a projection matrix P0 is refused).
// Errors throw InputError naming the file and line, or, for a missing key, the keys the
// file has.
Pose ParseExtrinsic(const std::string& spec);

// Applies `e` to every pose of `t` on `side` (see ExtrinsicSide); e^-1 is the rigid inverse.
void ApplyExtrinsic(Trajectory* t, const Pose& e, ExtrinsicSide side);

}  // namespace idvo::evaluate
