#include "model/options.h"

#include "common/error.h"

#include <cmath>

namespace idvo::model {

namespace {

void RequireFiniteNonNegative(double value, const char* flag) {
  if (!std::isfinite(value) || value < 0.0)
    throw InputError(std::string(flag) + " must be a finite number >= 0");
}

void RequireDevice(const std::string& device) {
  if (device != "auto" && device != "cpu" && device != "cuda")
    throw InputError("--device must be auto, cpu or cuda (got \"" + device + "\")");
}

template <typename T>
void Read(const nlohmann::json& j, const char* key, T* value, const std::string& source) {
  if (!j.contains(key)) return;  // older files keep the default
  try {
    *value = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(source + ": option \"" + key + "\" has the wrong type");
  }
}

}  // namespace

void NetworkOptions::Check() const {
  if (pose_net != "idvo" && pose_net != "sfmlearner")
    throw InputError("pose network must be idvo or sfmlearner (got \"" + pose_net + "\")");
  if (width_divisor < 1) throw InputError("--width-divisor must be >= 1");
  if (lstm_hidden < 1 || lstm_layers < 1)
    throw InputError("--lstm-hidden and --lstm-layers must be >= 1");
  if (pool_rows < 1 || pool_cols < 1) throw InputError("the LSTM input grid must be at least 1x1");
  if (!std::isfinite(init_forward) || std::abs(init_forward) > 1.0)
    throw InputError("--init-forward must be a finite number in [-1, 1]");
  if (!std::isfinite(direction_x) || std::abs(direction_x) > 1.0 || !std::isfinite(direction_y) ||
      std::abs(direction_y) > 1.0)
    throw InputError("the initial direction of travel (tx/tz, ty/tz) must be finite, in [-1, 1]");
  if (motion_model != "free" && motion_model != "vehicle")
    throw InputError("--motion-model must be free or vehicle (got \"" + motion_model + "\")");
  if (motion_model == "vehicle" && pose_net != "idvo")
    throw InputError("--motion-model vehicle needs the pairwise pose network (--preset idvo)");
  if (!std::isfinite(vehicle_lateral) || std::abs(vehicle_lateral) > 10.0)
    throw InputError("--vehicle-lateral must be a finite number in [-10, 10]");
  if (!(translation_scale > 0.0 && translation_scale <= 10.0) ||
      !(rotation_scale > 0.0 && rotation_scale <= 10.0))
    throw InputError("--pose-scale-translation and --pose-scale-rotation must be in (0, 10]");
}

void LossOptions::Check() const {
  RequireFiniteNonNegative(w_inertia, "--w-inertia");
  RequireFiniteNonNegative(w_rec, "--w-rec");
  RequireFiniteNonNegative(w_ssim, "--w-ssim");
  RequireFiniteNonNegative(w_3d, "--w-3d");
  RequireFiniteNonNegative(w_mask, "--w-mask");
  RequireFiniteNonNegative(w_smooth, "--w-smooth");
  RequireFiniteNonNegative(w_edge_smooth, "--w-edge-smooth");
  RequireFiniteNonNegative(w_edge_smooth_after, "--w-edge-smooth-after");
  RequireFiniteNonNegative(w_disparity_level, "--w-disparity-level");
  RequireFiniteNonNegative(chi, "--chi");
  if (depth_norm != "mean" && depth_norm != "disparity" && depth_norm != "none")
    throw InputError("--depth-norm must be disparity, mean or none (got \"" + depth_norm + "\")");
  if (!(inertia_step_m > 0.0) || !std::isfinite(inertia_step_m))
    throw InputError("--inertia-step must be a finite number > 0");
  RequireFiniteNonNegative(dhem_gain, "--dhem-gain");
  if (!(a_typ > 0.0) || !(j_typ > 0.0) || !std::isfinite(a_typ) || !std::isfinite(j_typ))
    throw InputError("--a-typ and --j-typ must be finite numbers > 0");
  if (!(dhem_max_fraction >= 0.0 && dhem_max_fraction <= 0.5))
    throw InputError("--dhem-max-fraction must be in [0, 0.5]");
  if (scales < 1 || scales > 4) throw InputError("--scales must be 1 to 4");
  if (icp_iterations < 0) throw InputError("--icp-iterations must be >= 0");
  if (icp_max_points < 6) throw InputError("--icp-points must be >= 6");
}

void TrainOptions::ApplyPresets() {
  if (preset == "idvo") {
    network.pose_net = "idvo";
    network.init_forward = NetworkOptions{}.init_forward;
    network.motion_model = NetworkOptions{}.motion_model;
    warmup_pose = "frozen";
    travel_direction = TrainOptions{}.travel_direction;
    loss = LossOptions{};
  } else if (preset == "sfmlearner") {
    // SfMLearner (Zhou et al. 2017): its snippet pose network, L1 + smoothness +
    // explainability (the weights of its KITTI training), no SSIM, 3D, inertia or DHEM.
    network.pose_net = "sfmlearner";
    network.motion_model = "free";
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
    loss.depth_norm = "none";
    network.init_forward = 0.0;
    warmup_pose = "trained";
    travel_direction = "straight";
  } else {
    throw InputError("--preset must be idvo or sfmlearner (got \"" + preset + "\")");
  }
  if (size == "full") {
    network.width_divisor = 1;
    network.lstm_hidden = 1000;
  } else if (size == "cpu") {
    network.width_divisor = 4;
    network.lstm_hidden = 256;
  } else if (size == "tiny") {
    network.width_divisor = 16;
    network.lstm_hidden = 32;
  } else {
    throw InputError("--size must be full, cpu or tiny (got \"" + size + "\")");
  }
}

void TrainOptions::Check() const {
  if (store.empty()) throw InputError("--store is required");
  if (run_dir.empty()) throw InputError("--run is required");
  if (resume && force) throw InputError("--resume and --force exclude each other");
  network.Check();
  loss.Check();
  if (network.pose_net == "sfmlearner" && loss.inertia && loss.w_inertia > 0.0)
    throw InputError("the inertia loss needs the pairwise pose network (--preset idvo)");
  if (iterations < 0) throw InputError("--iterations must be >= 0 (0: save the initial weights)");
  if (window != 0 && window < 2) throw InputError("--window must be >= 2 (or 0: the store's)");
  if (!(val_fraction >= 0.0 && val_fraction < 1.0))
    throw InputError("--val-fraction must be in [0, 1)");
  if (batch < 1) throw InputError("--batch must be >= 1");
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate))
    throw InputError("--lr must be a finite number > 0");
  if (!(learning_rate_after_warmup >= 0.0) || !std::isfinite(learning_rate_after_warmup))
    throw InputError("--lr-after-warmup must be a finite number >= 0");
  if (!(beta1 >= 0.0 && beta1 < 1.0) || !(beta2 >= 0.0 && beta2 < 1.0))
    throw InputError("--beta1 and --beta2 must be in [0, 1)");
  RequireDevice(device);
  if (threads < 0) throw InputError("--threads must be >= 0");
  if (warmup_iterations < 0) throw InputError("--warmup must be >= 0");
  if (warmup_pose != "frozen" && warmup_pose != "trained" && warmup_pose != "constant")
    throw InputError("--warmup-pose must be frozen, constant or trained (got \"" + warmup_pose +
                     "\")");
  if (warmup_pose == "constant" && network.pose_net != "idvo")
    throw InputError("--warmup-pose constant needs the pairwise pose network (--preset idvo)");
  if (travel_direction != "images" && travel_direction != "straight")
    throw InputError("--travel-direction must be images or straight (got \"" + travel_direction +
                     "\")");
  if (travel_direction_pairs < 1) throw InputError("--travel-direction-pairs must be >= 1");
  if (!(warmup_motion_lr > 0.0 && std::isfinite(warmup_motion_lr)))
    throw InputError("--warmup-motion-lr must be a finite number > 0");
  if (validate_every < 0 || checkpoint_every < 0)
    throw InputError("--validate-every and --checkpoint-every must be >= 0");
  if (validation_windows < 0) throw InputError("--val-windows must be >= 0 (0: all)");
  if (lanes != 0 && lanes < batch)
    throw InputError("--lanes must be 0 (8 x the batch) or at least --batch (" +
                     std::to_string(batch) + ")");
  if (!(cold_share >= 0.0 && cold_share <= 1.0)) throw InputError("--cold-share must be in [0, 1]");
  if (oracle_pose && oracle_depth)
    throw InputError("--oracle-pose and --oracle-depth exclude each other (nothing would learn)");
  if (oracle_depth && warmup_iterations > 0 && warmup_pose == "frozen")
    throw InputError(
        "--oracle-depth with --warmup-pose frozen leaves nothing to learn in the warm-up (the "
        "depth is the store's, the pose network frozen): use --warmup 0 or --warmup-pose "
        "constant or trained");
  if (mirror_readout && network.pose_net != "idvo")
    throw InputError("--mirror-readout needs the pairwise pose network (--preset idvo)");
  if (oracle_pose && network.pose_net != "idvo")
    throw InputError("--oracle-pose needs the pairwise pose network (--preset idvo)");
  if (log_every < 1) throw InputError("--log-every must be >= 1");
}

void InferDepthOptions::Check() const {
  if (checkpoint.empty() || data_root.empty() || files.empty() || output.empty())
    throw InputError("infer depth needs --checkpoint, --data, --files and --out");
  RequireDevice(device);
  if (threads < 0) throw InputError("--threads must be >= 0");
  if (batch < 1) throw InputError("--batch must be >= 1");
  if (!(constant_m >= 0.0) || !std::isfinite(constant_m))
    throw InputError("--constant must be >= 0");
}

void InferPoseOptions::Check() const {
  if (checkpoint.empty() || odometry_root.empty() || output_dir.empty())
    throw InputError("infer pose needs --checkpoint, --odometry and --out");
  if (sequences.empty()) throw InputError("--sequences must name at least one sequence");
  if (snippet_window < 2) throw InputError("--snippet-window must be >= 2");
  if (snippet_state != "carried" && snippet_state != "cold")
    throw InputError("--snippet-state must be carried or cold (got \"" + snippet_state + "\")");
  if (mirror != "auto" && mirror != "on" && mirror != "off")
    throw InputError("--mirror must be auto, on or off (got \"" + mirror + "\")");
  RequireDevice(device);
  if (threads < 0) throw InputError("--threads must be >= 0");
}

void MeanOdometryOptions::Check() const {
  if (store.empty() || odometry_root.empty() || output_dir.empty())
    throw InputError("infer mean-odometry needs --store, --odometry and --out");
  if (sequences.empty()) throw InputError("--sequences must name at least one sequence");
  if (snippet_window < 2) throw InputError("--snippet-window must be >= 2");
}

nlohmann::json ToJson(const NetworkOptions& o) {
  return {{"pose_net", o.pose_net},
          {"width_divisor", o.width_divisor},
          {"lstm_hidden", o.lstm_hidden},
          {"lstm_layers", o.lstm_layers},
          {"rcnn", o.rcnn},
          {"pool_rows", o.pool_rows},
          {"pool_cols", o.pool_cols},
          {"explainability", o.explainability},
          {"init_forward", o.init_forward},
          {"direction_x", o.direction_x},
          {"direction_y", o.direction_y},
          {"motion_model", o.motion_model},
          {"vehicle_lateral", o.vehicle_lateral},
          {"translation_scale", o.translation_scale},
          {"rotation_scale", o.rotation_scale}};
}

nlohmann::json ToJson(const LossOptions& o) {
  return {{"w_inertia", o.w_inertia},
          {"w_rec", o.w_rec},
          {"w_ssim", o.w_ssim},
          {"w_3d", o.w_3d},
          {"w_mask", o.w_mask},
          {"w_smooth", o.w_smooth},
          {"w_edge_smooth", o.w_edge_smooth},
          {"w_edge_smooth_after", o.w_edge_smooth_after},
          {"depth_norm", o.depth_norm},
          {"w_disparity_level", o.w_disparity_level},
          {"inertia_step_m", o.inertia_step_m},
          {"chi", o.chi},
          {"a_typ", o.a_typ},
          {"j_typ", o.j_typ},
          {"inertia", o.inertia},
          {"dhem", o.dhem},
          {"dhem_gain", o.dhem_gain},
          {"dhem_max_fraction", o.dhem_max_fraction},
          {"scales", o.scales},
          {"icp_iterations", o.icp_iterations},
          {"icp_max_points", o.icp_max_points}};
}

nlohmann::json ToJson(const TrainOptions& o) {
  return {{"store", o.store},
          {"val_store", o.val_store},
          {"run_dir", o.run_dir},
          {"preset", o.preset},
          {"size", o.size},
          {"network", ToJson(o.network)},
          {"loss", ToJson(o.loss)},
          {"window", o.window},
          {"val_fraction", o.val_fraction},
          {"iterations", o.iterations},
          {"batch", o.batch},
          {"learning_rate", o.learning_rate},
          {"beta1", o.beta1},
          {"beta2", o.beta2},
          {"seed", o.seed},
          {"device", o.device},
          {"threads", o.threads},
          {"warmup_iterations", o.warmup_iterations},
          {"learning_rate_after_warmup", o.learning_rate_after_warmup},
          {"init_depth", o.init_depth},
          {"warmup_pose", o.warmup_pose},
          {"warmup_motion_lr", o.warmup_motion_lr},
          {"travel_direction", o.travel_direction},
          {"travel_direction_pairs", o.travel_direction_pairs},
          {"validate_every", o.validate_every},
          {"validation_windows", o.validation_windows},
          {"checkpoint_every", o.checkpoint_every},
          {"log_every", o.log_every},
          {"lanes", o.lanes},
          {"carry_state", o.carry_state},
          {"cold_share", o.cold_share},
          {"mirror_readout", o.mirror_readout},
          {"oracle_pose", o.oracle_pose},
          {"oracle_depth", o.oracle_depth},
          {"augment", o.augment}};
}

NetworkOptions NetworkOptionsFromJson(const nlohmann::json& j, const std::string& source) {
  NetworkOptions o;
  Read(j, "pose_net", &o.pose_net, source);
  Read(j, "width_divisor", &o.width_divisor, source);
  Read(j, "lstm_hidden", &o.lstm_hidden, source);
  Read(j, "lstm_layers", &o.lstm_layers, source);
  Read(j, "rcnn", &o.rcnn, source);
  Read(j, "pool_rows", &o.pool_rows, source);
  Read(j, "pool_cols", &o.pool_cols, source);
  Read(j, "explainability", &o.explainability, source);
  // Checkpoints from before the initialisation existed were trained with the default one.
  if (!j.contains("init_forward")) o.init_forward = 0.0;
  Read(j, "init_forward", &o.init_forward, source);
  Read(j, "direction_x", &o.direction_x, source);  // older files: straight ahead
  Read(j, "direction_y", &o.direction_y, source);
  Read(j, "motion_model", &o.motion_model, source);  // older files: free
  Read(j, "vehicle_lateral", &o.vehicle_lateral, source);
  Read(j, "translation_scale", &o.translation_scale, source);  // older files: 0.01, the default
  Read(j, "rotation_scale", &o.rotation_scale, source);
  o.Check();
  return o;
}

LossOptions LossOptionsFromJson(const nlohmann::json& j, const std::string& source) {
  LossOptions o;
  Read(j, "w_inertia", &o.w_inertia, source);
  Read(j, "w_rec", &o.w_rec, source);
  Read(j, "w_ssim", &o.w_ssim, source);
  Read(j, "w_3d", &o.w_3d, source);
  Read(j, "w_mask", &o.w_mask, source);
  Read(j, "w_smooth", &o.w_smooth, source);
  Read(j, "w_edge_smooth", &o.w_edge_smooth, source);
  Read(j, "w_edge_smooth_after", &o.w_edge_smooth_after, source);
  // Records from before these options were trained without them.
  if (!j.contains("depth_norm")) o.depth_norm = "none";
  if (!j.contains("w_edge_smooth")) o.w_edge_smooth = 0.0;
  Read(j, "depth_norm", &o.depth_norm, source);
  Read(j, "w_disparity_level", &o.w_disparity_level, source);
  Read(j, "inertia_step_m", &o.inertia_step_m, source);
  Read(j, "chi", &o.chi, source);
  Read(j, "a_typ", &o.a_typ, source);
  Read(j, "j_typ", &o.j_typ, source);
  Read(j, "inertia", &o.inertia, source);
  Read(j, "dhem", &o.dhem, source);
  Read(j, "dhem_gain", &o.dhem_gain, source);
  Read(j, "dhem_max_fraction", &o.dhem_max_fraction, source);
  Read(j, "scales", &o.scales, source);
  Read(j, "icp_iterations", &o.icp_iterations, source);
  Read(j, "icp_max_points", &o.icp_max_points, source);
  o.Check();
  return o;
}

}  // namespace idvo::model
