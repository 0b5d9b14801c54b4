#pragma once

#include "common/geometry.h"
#include "ingest/kitti_calibration.h"

namespace idvo::synth {

// The synthetic recording rig in KITTI's geometry: rectified intrinsics fx = fy = 721.5377,
// (cx, cy) = (609.5593, 172.854) at 1242x375 (scaled for other sizes, as SfMLearner scales),
// colour cameras 02 and 03 0.54 m apart, the Velodyne 1.73 m and the cameras 1.65 m above
// the road, the OXTS unit 0.81 m behind and 0.80 m below the Velodyne. The small mounting
// rotations are idvo's own nominal values (not a copy of any recording day's calibration).
ingest::RawCalibration KittiLikeCalibration(int width, int height);

// The odometry benchmark's calib.txt for the same rig (P0..P3, Tr = rect_from_velo).
ingest::OdometryCalibration OdometryCalibrationOf(const ingest::RawCalibration& raw);

// world_from_cam for rectified camera `cam` (0-3) given the vehicle's world_from_imu.
Pose WorldFromCamera(const ingest::RawCalibration& calib, const Pose& world_from_imu, int cam);
// world_from_velo given world_from_imu.
Pose WorldFromVelodyne(const ingest::RawCalibration& calib, const Pose& world_from_imu);

}  // namespace idvo::synth
