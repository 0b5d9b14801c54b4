#pragma once

// Turning pose-network outputs into trajectories, and the "Mean Odom." baseline. Torch-free.

#include "common/geometry.h"
#include "dataset/store.h"
#include "model/options.h"

#include <array>
#include <string>
#include <vector>

namespace idvo::model {

using PoseVector = std::array<double, 6>;  // tx, ty, tz, rx, ry, rz (R = Rx Ry Rz)

// The transform of a 6-DoF vector (the convention of model/warp.h PoseVectorToMatrix).
Pose PoseFromVector(const PoseVector& v);
// Its inverse map: translation and the Rx Ry Rz Euler angles of a rotation.
PoseVector VectorFromPose(const Pose& pose);

// The poses of a window's frames in its first frame (first_from_cam, frame 0 = identity) from
// the network's outputs: "idvo" gives prev_from_curr of each adjacent pair (chained);
// "sfmlearner" gives source_from_target for every frame but the middle one (inverted and
// re-expressed in frame 0).
std::vector<Pose> WindowTrajectory(PoseNetMode pose_net, const std::vector<PoseVector>& outputs);

// The mean motion between consecutive frames of the given shots' ground truth
// (cam_k_from_cam_k+1): mean translation and the rotation of the mean rotation vector. The
// "Mean Odom." row of SfMLearner's table predicts every step as this motion. Throws
// InputError when the store holds no ground-truth poses.
Pose MeanRelativeMotion(const dataset::SnippetStore& store, const std::vector<uint32_t>& shots);

// k of the vehicle motion model, tx/tz = direction_x + k yaw (NetworkOptions::vehicle_lateral):
// a car drives along its heading on an arc, and a camera ahead of the axle it turns about also
// swings sideways, so k is a property of the rig. Fitted (TrainOptions::vehicle_lateral_from
// "poses") to the consecutive pairs of the given shots' ground truth (prev_from_curr, the
// yaw its Ry Euler angle as the network outputs it) that move forward (tz above a tenth of the
// median): least squares through the origin of tx/tz - direction_x on the yaw, twice refitted
// without the pairs whose residual exceeds 3 robust standard deviations. `turning` counts the
// kept pairs of |yaw| >= 0.005 rad; with fewer than 10 there is no fit (valid false). Throws
// InputError when a shot has no poses.
struct LateralFit {
  bool valid = false;
  double k = 0.0;
  size_t pairs = 0, turning = 0;
};
LateralFit FitVehicleLateral(const dataset::SnippetStore& store, const std::vector<uint32_t>& shots,
                             double direction_x);
// The same fit on consecutive motions (prev_from_curr).
LateralFit FitVehicleLateral(const std::vector<Pose>& steps, double direction_x);
// The fit itself, on (tx/tz - direction_x, yaw) samples.
LateralFit FitVehicleLateral(const std::vector<double>& lateral, const std::vector<double>& yaw);

}  // namespace idvo::model
