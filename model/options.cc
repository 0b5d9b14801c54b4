#include "model/options.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>

namespace idvo::model {

void NetworkOptions::Check() const {
  CheckFields(*this);
  if (motion_model == MotionModel::kVehicle && pose_net != PoseNetMode::kIdvo)
    throw InputError("--motion-model vehicle needs the pairwise pose network (--preset idvo)");
}

void LossOptions::Check() const { CheckFields(*this); }

void TrainOptions::ApplyPresets() {
  switch (preset) {
    case TrainPreset::kIdvo:
      network.pose_net = PoseNetMode::kIdvo;
      network.init_forward = NetworkOptions{}.init_forward;
      network.motion_model = NetworkOptions{}.motion_model;
      warmup_pose = WarmupPose::kFrozen;
      travel_direction = TrainOptions{}.travel_direction;
      loss = LossOptions{};
      break;
    case TrainPreset::kSfmLearner:
      // SfMLearner (Zhou et al. 2017): its snippet pose network, L1 + smoothness +
      // explainability (the weights of its KITTI training), no SSIM, 3D, inertia or DHEM.
      network.pose_net = PoseNetMode::kSfmLearner;
      network.motion_model = MotionModel::kFree;
      window = 3;
      loss = LossOptions{};
      loss.w_inertia = 0.0;
      loss.inertia = false;
      loss.dhem = false;
      loss.w_ssim = 0.0;
      loss.w_3d = 0.0;
      loss.w_mask = 0.2;
      loss.w_smooth = 0.5;
      loss.w_edge_smooth = 0.0;
      loss.depth_norm = DepthNorm::kNone;
      network.init_forward = 0.0;
      warmup_pose = WarmupPose::kTrained;
      travel_direction = TravelDirectionSource::kStraight;
      break;
  }
  switch (size) {
    case ModelSize::kFull:
      network.width_divisor = 1;
      network.lstm_hidden = 1000;
      break;
    case ModelSize::kCpu:
      network.width_divisor = 4;
      network.lstm_hidden = 256;
      break;
    case ModelSize::kTiny:
      network.width_divisor = 16;
      network.lstm_hidden = 32;
      break;
  }
}

void TrainOptions::Check() const {
  CheckFields(*this);  // network and loss through their Check()
  if (resume && force) throw InputError("--resume and --force exclude each other");
  const bool pairwise = network.pose_net == PoseNetMode::kIdvo;
  if (!pairwise && loss.inertia && loss.w_inertia > 0.0)
    throw InputError("the inertia loss needs the pairwise pose network (--preset idvo)");
  if (window == 1) throw InputError("--window must be >= 2 (or 0: the store's)");
  if (warmup_pose == WarmupPose::kConstant && !pairwise)
    throw InputError("--warmup-pose constant needs the pairwise pose network (--preset idvo)");
  if (lanes != 0 && lanes < batch)
    throw InputError("--lanes must be 0 (8 x the batch) or at least --batch (" +
                     std::to_string(batch) + ")");
  if (oracle_pose && oracle_depth)
    throw InputError("--oracle-pose and --oracle-depth exclude each other (nothing would learn)");
  if (oracle_depth && warmup_iterations > 0 && warmup_pose == WarmupPose::kFrozen)
    throw InputError(
        "--oracle-depth with --warmup-pose frozen leaves nothing to learn in the warm-up (the "
        "depth is the store's, the pose network frozen): use --warmup 0 or --warmup-pose "
        "constant or trained");
  if (mirror_readout && !pairwise)
    throw InputError("--mirror-readout needs the pairwise pose network (--preset idvo)");
  if (oracle_pose && !pairwise)
    throw InputError("--oracle-pose needs the pairwise pose network (--preset idvo)");
}

double TrainOptions::LearningRate(int64_t done) const {
  if (done < warmup_iterations) return learning_rate;
  const double rate = learning_rate_after_warmup > 0.0 ? learning_rate_after_warmup : learning_rate;
  if (lr_schedule == LrSchedule::kConstant) return rate;
  // A half cosine over the joint phase: 1 at its first iteration, near 0 at its last.
  const double span = static_cast<double>(iterations - warmup_iterations);
  if (span <= 0.0) return rate;
  const double progress = std::min(1.0, static_cast<double>(done - warmup_iterations) / span);
  return rate * 0.5 * (1.0 + std::cos(M_PI * progress));
}

void InferDepthOptions::Check() const { CheckFields(*this); }

void SequenceOutputs::Check() const {
  CheckFields(*this);
  if (sequences.empty()) throw InputError("--sequences must name at least one sequence");
}

void InferPoseOptions::Check() const { CheckFields(*this); }  // `out` through its Check()

void MeanOdometryOptions::Check() const { CheckFields(*this); }
NetworkOptions NetworkOptionsFromJson(const nlohmann::json& j, const std::string& source) {
  NetworkOptions o;
  ReadFields(j, &o, source);
  o.Check();
  return o;
}

LossOptions LossOptionsFromJson(const nlohmann::json& j, const std::string& source) {
  LossOptions o;
  ReadFields(j, &o, source);
  o.Check();
  return o;
}

TrainOptions TrainOptionsFromRecord(const nlohmann::json& saved, const TrainOptions& now,
                                    const std::string& source) {
  if (!saved.contains("network") || !saved.contains("loss"))
    throw InputError(source, 0, "the recorded training options lack the network or the losses");
  TrainOptions o;  // the defaults, under what the record holds (and legacy values)
  ReadFields(saved, &o, source);
  if (!saved.contains("lanes")) o.lanes = o.batch;  // runs from before lanes: one per slot
  o.network.Check();
  o.loss.Check();
  CopyPerInvocationFields(now, &o);
  return o;
}

}  // namespace idvo::model
