#pragma once

// Options of the model, its losses, the trainer and inference. This header is free of
// LibTorch so the CLI can bind flags to it without paying for <torch/torch.h>.

#include "common/enum_names.h"
#include "common/fields.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::model {

// "idvo": the pose RCNN over each adjacent pair, LSTM state carried along a shot;
// "sfmlearner": SfMLearner's pose network over the whole snippet, poses target -> sources.
IDVO_ENUM(PoseNetMode, (kIdvo, "idvo"), (kSfmLearner, "sfmlearner"));
// NetworkOptions::motion_model.
IDVO_ENUM(MotionModel, (kFree, "free"), (kVehicle, "vehicle"));
// NetworkOptions::pose_norm: what follows each convolution of the pose encoder.
IDVO_ENUM(PoseNorm, (kNone, "none"), (kGroup, "group"));
// LossOptions::depth_norm.
IDVO_ENUM(DepthNorm, (kMean, "mean"), (kDisparity, "disparity"), (kNone, "none"));
// LossOptions::loss_resolution.
IDVO_ENUM(LossResolution, (kScale, "scale"), (kInput, "input"));
// TrainOptions::preset: the paper's objective or the SfMLearner baseline.
IDVO_ENUM(TrainPreset, (kIdvo, "idvo"), (kSfmLearner, "sfmlearner"));
// TrainOptions::size: the network's width for the machine at hand.
IDVO_ENUM(ModelSize, (kFull, "full"), (kCpu, "cpu"), (kTiny, "tiny"));
// Where the networks run: "auto" is CUDA when this LibTorch has a device, else the CPU.
IDVO_ENUM(DeviceChoice, (kAuto, "auto"), (kCpu, "cpu"), (kCuda, "cuda"));
// TrainOptions::warmup_pose.
IDVO_ENUM(WarmupPose, (kFrozen, "frozen"), (kConstant, "constant"), (kTrained, "trained"));
// TrainOptions::lr_schedule: the joint phase's learning rate, constant or a half cosine to 0.
IDVO_ENUM(LrSchedule, (kConstant, "constant"), (kCosine, "cosine"));
// TrainOptions::travel_direction.
IDVO_ENUM(TravelDirectionSource, (kImages, "images"), (kStraight, "straight"));
// TrainOptions::vehicle_lateral_from.
IDVO_ENUM(VehicleLateralSource, (kFixed, "fixed"), (kPoses, "poses"));
// InferPoseOptions::snippet_state.
IDVO_ENUM(SnippetState, (kCarried, "carried"), (kCold, "cold"));
// InferPoseOptions::mirror.
IDVO_ENUM(MirrorMode, (kAuto, "auto"), (kOn, "on"), (kOff, "off"));
// TrainOptions::dist_backend: how workers of a data-parallel run talk (c10d): "auto" is NCCL
// on CUDA devices and Gloo on the CPU.
IDVO_ENUM(DistBackend, (kAuto, "auto"), (kGloo, "gloo"), (kNccl, "nccl"));

// The networks (protocols §5). Channel counts are the paper's divided by `width_divisor`.
struct NetworkOptions {
  PoseNetMode pose_net = PoseNetMode::kIdvo;
  int width_divisor = 1;   // 1 = the paper's channels (DispNet ~31.6 M parameters)
  // The pose network's own divisor (0: width_divisor). Its encoder costs a few percent of
  // DispNet's operations at any width, so a small depth network can keep a full pose encoder.
  int pose_width_divisor = 0;
  int lstm_hidden = 1000;  // units in each LSTM layer
  int lstm_layers = 2;
  bool rcnn = true;  // false (--no-rcnn): the LSTM replaced by kernel-1 convolutions
  // The fifth convolution's features are average-pooled to this grid before the LSTM (the
  // paper does not say how a feature map enters an LSTM; a coarse grid keeps left/right and
  // up/down apart while the input stays small).
  int pool_rows = 2;
  int pool_cols = 4;
  bool explainability = true;  // the mask decoder (multi-scale explainability masks)
  // "none": convolution and ReLU (SfMLearner's and the paper's encoder). "group": a group
  // normalisation (Wu & He 2018; 8 groups) between them, which keeps every layer's activations
  // at unit scale whatever the batch size (an option for probes of the pose's learning speed).
  PoseNorm pose_norm = PoseNorm::kNone;
  // "idvo": the pose head's bias starts at this forward translation per frame (z, in units
  // of the window's mean depth when depth is mean-normalised), so that translation and depth
  // start near the ratio of real driving (KITTI ~0.05: 1 m per frame, ~20 m mean depth)
  // instead of 1e-3; 0 keeps LibTorch's default initialisation.
  double init_forward = 0.045;
  // ... along (direction_x, direction_y, 1): the direction of travel in the camera as
  // tx/tz and ty/tz (0, 0: straight ahead; the trainer's travel_direction "images" sets it).
  double direction_x = 0.0;
  double direction_y = 0.0;
  // "free": the head's six outputs are the motion (the paper's). "vehicle" (the CPU demo's): a
  // road vehicle's motion model, the translation tied to the car: its lateral and vertical parts
  // follow from the forward one, tx = tz (direction_x + vehicle_lateral * yaw) and
  // ty = tz direction_y (a car drives along its heading on an arc, the camera pitched on it:
  // the non-holonomic constraint of Scaramuzza et al. 2009, "Real-time monocular visual
  // odometry for on-road vehicles with 1-point RANSAC"); the head's x and y outputs are unused.
  // On the true yaw and speed of KITTI 00-10 this model's snippet ATE is 0.010-0.023 (tx = 0:
  // 0.010-0.027) against mean odometry's 0.024-0.032 on 09 / 10: the two components it fixes
  // are the ones the photometric loss hardly constrains (README, "Does it learn?").
  MotionModel motion_model = MotionModel::kFree;
  // tx / (tz yaw) of the vehicle model: 0.5 with the camera over the axle the car turns about,
  // more when it sits ahead of it (fitted on the truth: KITTI 00-10 1.3-1.5, the generated rig
  // 2.2); 1.0 keeps most of the gain on both (bench/ate_decomposition.py).
  double vehicle_lateral = 1.0;
  // The pose head's outputs are multiplied by these (translation, rotation in rad), so that
  // the head works on values near 1: 0.01 both is SfMLearner's (Zhou et al. 2017). A larger
  // rotation factor lets a per-frame yaw of ~0.016 rad (KITTI's spread) be reached in a few
  // hundred Adam steps (the CPU demo, scripts/pipeline.sh: 0.1; README, "Does it learn?").
  double translation_scale = 0.01;
  double rotation_scale = 0.01;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = NetworkOptions;
    v(IDVO_FIELD(S, pose_net).NoFlag());  // set by --preset
    v(IDVO_FIELD(S, width_divisor).AtLeast(1).Help("Divide every network's channels by this"));
    v(IDVO_FIELD(S, pose_width_divisor)
          .AtLeast(0)
          .Legacy(0)
          .Help("Divide the pose network's channels by this instead (0: --width-divisor)"));
    v(IDVO_FIELD(S, lstm_hidden).AtLeast(1).Help("Units per LSTM layer"));
    v(IDVO_FIELD(S, lstm_layers).AtLeast(1).Help("LSTM layers"));
    v(IDVO_FIELD(S, rcnn)
          .Flag("--no-rcnn")
          .Negated()
          .Help("Ablation: the LSTM replaced by kernel-1 convolutions"));
    v(IDVO_FIELD(S, pool_rows).NoFlag().AtLeast(1));
    v(IDVO_FIELD(S, pool_cols).NoFlag().AtLeast(1));
    v(IDVO_FIELD(S, explainability)
          .Flag("--no-explainability")
          .Negated()
          .Help("No explainability mask decoder"));
    v(IDVO_FIELD(S, pose_norm)
          .Legacy(PoseNorm::kNone)
          .Help("none: the pose encoder's convolutions feed ReLUs (the paper's); group: a group "
                "normalisation between them"));
    // Checkpoints from before the initialisation existed were trained with the default one.
    v(IDVO_FIELD(S, init_forward)
          .Range(-1.0, 1.0)
          .Legacy(0.0)
          .Help("Initial forward translation per frame of the pose head (in mean depths; 0: "
                "LibTorch's "
                "initialisation)"));
    // Set by the trainer's travel_direction (older files: straight ahead).
    v(IDVO_FIELD(S, direction_x).NoFlag().Range(-1.0, 1.0));
    v(IDVO_FIELD(S, direction_y).NoFlag().Range(-1.0, 1.0));
    v(IDVO_FIELD(S, motion_model)
          .Help("free: the pose head's six outputs are the motion (the paper's); vehicle: the "
                "translation follows the car, tx = tz (direction_x + k yaw), ty = tz direction_y "
                "(the "
                "CPU demo's)"));
    v(IDVO_FIELD(S, vehicle_lateral)
          .Range(-10.0, 10.0)
          .Help("k of the vehicle model: tx / (tz yaw)"));
    v(IDVO_FIELD(S, translation_scale)
          .Flag("--pose-scale-translation")
          .Above(0.0)
          .AtMost(10.0)
          .Help("Factor of the pose head's translation outputs (0.01: SfMLearner's)"));
    v(IDVO_FIELD(S, rotation_scale)
          .Flag("--pose-scale-rotation")
          .Above(0.0)
          .AtMost(10.0)
          .Unit("rad")
          .Help("Factor of the pose head's rotation outputs (0.01: SfMLearner's; the CPU demo: "
                "0.1)"));
  }

  void Check() const;  // throws InputError
};

// Losses and their weights (protocols §5, the paper's Eq. 3-10).
struct LossOptions {
  double w_inertia = 1.0;  // w1
  double w_rec = 1.0;      // w2, masked L1
  double w_ssim = 0.2;     // w3
  double w_3d = 0.1;       // w4, Mahjourian et al.'s point-cloud alignment
  double w_mask = 0.15;    // w5, BCE of the explainability mask against 1
  double w_smooth = 0.0;   // second-order disparity smoothness (SfMLearner; not in iDVO)
  // Edge-aware first-order smoothness of the mean-normalised disparity (monodepth2), during
  // the warm-up and after it.
  double w_edge_smooth = 1e-3;
  double w_edge_smooth_after = 0.0;
  // "mean": every window's depth maps are divided by their mean before warping, so the
  // photometric terms cannot change with the global scale of depth (monocular scale is free;
  // translation is then in units of the window's mean depth). "none": metric depth as
  // SfMLearner (the 3D loss is divided by the mean depth either way). "disparity" (the CPU
  // demo's choice, scripts/pipeline.sh): divided by the harmonic mean instead (the disparity by its
  // mean, Wang et al. 2018), which near surfaces dominate and the sky and far pixels hardly move,
  // so translation is in units of a depth that follows the road rather than the share of sky in the
  // frame. Measured (bench/loss_landscape learn --target photometric --no-explainability, true
  // depth, 300 iterations): yaw correlation with the truth 0.73 against 0.1-0.3 with "mean",
  // whose forward translation came out anti-correlated with the true speed (-0.7).
  // It is not the default: its translation unit is the harmonic mean depth, which near surfaces
  // make small, so a fast window's true step can be several times init_forward (on the
  // one-window test store at 15 m/s: 0.175 against 0.045, and 100 oracle-depth iterations
  // there ended at snippet ATE 0.29 against 0.032 with "mean").
  DepthNorm depth_norm = DepthNorm::kMean;
  // With depth_norm "mean" or "disparity" (or --oracle-pose) nothing else fixes the disparity's
  // global level, which then drifts into the sigmoid's cap (measured: 36 % of the pixels above 9.9
  // after 200 iterations) and loses its structure there. This weight keeps each map's mean
  // disparity near 1 (log-squared), the level from which a 10x range either way stays off both
  // bounds; it acts on the level alone, which no other term sees. Logged with "smooth".
  double w_disparity_level = 0.01;
  // The inertia loss in the paper's per-frame units (Eq. 1-3: v_t = |t_t| per frame,
  // phi_t = |angles_t| per frame, a = dv + chi dphi, j = da), made scale-free: the batch's
  // translations are scaled so that their mean step is `inertia_step_m` (KITTI: ~10 m/s at
  // 10 Hz = 1 m per frame), whatever the network's scale.
  double chi = 100.0;  // angular weight of the inertia "acceleration" (m per rad)
  double a_typ = 2.0;  // typical "acceleration" per frame^2 (the paper's value)
  double j_typ = 0.5;  // typical "jerk" per frame^3
  double inertia_step_m = 1.0;
  bool inertia = true;              // false: --no-inertia
  bool dhem = true;                 // false: --no-dhem
  double dhem_gain = 1.0;           // band width = gain x outward displacement of the border
  double dhem_max_fraction = 0.25;  // band width cap, as a fraction of the image size
  int scales = 4;                   // 1/8, 1/4, 1/2, 1 (1-4)
  // Where each scale's photometric loss is taken: "scale", on images and depth at that scale
  // (SfMLearner, the paper); "input", on the input images with that scale's disparity upsampled
  // to them (monodepth2, Godard et al. 2019, section 3.3). With the true poses (--oracle-pose)
  // the coarse scales' own losses pulled the near road to the disparity floor (abs_rel 0.58 at
  // 100 iterations, 2.3 at 300; the finest scale alone did not), bench/learn.sh.
  LossResolution loss_resolution = LossResolution::kScale;
  // monodepth2's per-pixel choices (Godard et al. 2019, "Digging into self-supervised monocular
  // depth estimation", section 3.3), both off in the paper's and SfMLearner's objective:
  // min_reprojection takes, at every target pixel, the reconstruction with the lowest
  // photometric error (w_rec L1 + w_ssim (1 - SSIM) / 2) among those of that target instead of
  // their mean, so a pixel hidden in one neighbour (occluded, or outside its view) is scored on
  // the other; auto_mask leaves out the pixels whose error without any warp (the source as it
  // is) is not above the warped one: a static frame, an object moving with the camera, a
  // texture-less patch, which otherwise pull depth to infinity. Measured in the long form of
  // bench/learn.sh (README, "Per-pixel choices"): both together keep the depth from collapsing
  // in the joint phase (test abs_rel 0.29 against 0.40, translation / depth at the truth's 0.045
  // against 0.015) but cost pose (held-out ATE 0.76x / 0.79x mean odometry against 0.61x / 0.67x;
  // in two seeds of three the yaw's slope on the truth fell to 0.24-0.41 from 0.54-0.69): in a
  // turn whose yaw the network still under-predicts, the far pixels are explained no worse by the
  // unwarped source, so the mask hides the pixels that show the error. Leaving them out of the
  // depth's gradient only made it worse: the pose network alone then explained them with no
  // motion (translation / depth 0.001 by iteration 700).
  bool min_reprojection = false;
  bool auto_mask = false;
  int icp_iterations = 3;     // ICP steps of the 3D loss per pair and scale
  int icp_max_points = 1024;  // points of the 3D loss per pair and scale (subsampled)

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = LossOptions;
    v(IDVO_FIELD(S, w_inertia).AtLeast(0.0).Help("Weight w1 of the inertia loss"));
    v(IDVO_FIELD(S, w_rec).AtLeast(0.0).Help("Weight w2 of the masked L1 reconstruction"));
    v(IDVO_FIELD(S, w_ssim).AtLeast(0.0).Help("Weight w3 of SSIM"));
    v(IDVO_FIELD(S, w_3d).AtLeast(0.0).Help("Weight w4 of the 3D point-cloud alignment"));
    v(IDVO_FIELD(S, w_mask).AtLeast(0.0).Help("Weight w5 of the explainability mask BCE"));
    v(IDVO_FIELD(S, w_smooth).AtLeast(0.0).Help("Weight of the second-order disparity smoothness"));
    // Records from before these options were trained without them.
    v(IDVO_FIELD(S, w_edge_smooth)
          .AtLeast(0.0)
          .Legacy(0.0)
          .Help("Weight of the edge-aware smoothness of mean-normalised disparity in the warm-up"));
    v(IDVO_FIELD(S, w_edge_smooth_after).AtLeast(0.0).Help("Its weight after the warm-up"));
    v(IDVO_FIELD(S, depth_norm)
          .Legacy(DepthNorm::kNone)
          .Help(
              "mean: depth divided by each window's mean before warping (scale-free; idvo), "
              "disparity: by its harmonic mean (the disparity by its mean; the CPU demo's), none: "
              "metric (sfmlearner)"));
    v(IDVO_FIELD(S, w_disparity_level)
          .AtLeast(0.0)
          .Help("Weight keeping each disparity map's mean near 1 when nothing else fixes its level "
                "(mean-normalised depth, --oracle-pose)"));
    v(IDVO_FIELD(S, inertia_step_m)
          .Flag("--inertia-step")
          .Above(0.0)
          .Unit("m per frame")
          .Help("The mean step the batch's translations are scaled to in the inertia loss (1: "
                "KITTI's 10 m/s at 10 Hz)"));
    v(IDVO_FIELD(S, chi)
          .AtLeast(0.0)
          .Unit("m per rad")
          .Help("Angular weight of the inertia acceleration"));
    v(IDVO_FIELD(S, a_typ)
          .Above(0.0)
          .Unit("per frame^2")
          .Help("Typical acceleration (the paper's units)"));
    v(IDVO_FIELD(S, j_typ).Above(0.0).Unit("per frame^3").Help("Typical jerk"));
    v(IDVO_FIELD(S, inertia).Flag("--no-inertia").Negated().Help("Ablation: no inertia loss"));
    v(IDVO_FIELD(S, dhem).Flag("--no-dhem").Negated().Help("Ablation: no dynamic hard-edge mask"));
    v(IDVO_FIELD(S, dhem_gain).AtLeast(0.0).Help("DHEM band = gain x outward border displacement"));
    v(IDVO_FIELD(S, dhem_max_fraction).Range(0.0, 0.5).Help("DHEM band cap, share of the size"));
    v(IDVO_FIELD(S, scales).Range(1, 4).Help("Loss scales"));
    v(IDVO_FIELD(S, loss_resolution)
          .Legacy(LossResolution::kScale)
          .Help("scale: each scale's photometric loss on images at that scale (SfMLearner), "
                "input: on the input images, the disparity upsampled (monodepth2)"));
    v(IDVO_FIELD(S, min_reprojection)
          .Legacy(false)
          .Help("Per target pixel the reconstruction with the lowest photometric error, not the "
                "mean of them (monodepth2)"));
    v(IDVO_FIELD(S, auto_mask)
          .Legacy(false)
          .Help("Leave out the pixels whose photometric error without a warp is not above the "
                "warped one (monodepth2's auto-masking)"));
    v(IDVO_FIELD(S, icp_iterations).AtLeast(0).Help("ICP steps of the 3D loss"));
    v(IDVO_FIELD(S, icp_max_points)
          .Flag("--icp-points")
          .AtLeast(6)
          .Help("Points per pair and scale in the 3D loss"));
  }

  void Check() const;
};

struct TrainOptions {
  std::string store;      // the HDF5 training store (idvo prepare)
  std::string val_store;  // held-out shots for validation (optional)
  std::string run_dir;    // checkpoints, logs, options (must not exist unless --force/--resume)
  TrainPreset preset = TrainPreset::kIdvo;  // fixes network + losses; flags refine
  ModelSize size = ModelSize::kFull;        // network width for the machine at hand
  NetworkOptions network;
  LossOptions loss;
  int window = 0;             // frames per training window (0: the store's; sfmlearner: 3)
  double val_fraction = 0.1;  // without --val-store: this share of the shots held out
  int64_t iterations = 200000;
  int batch = 16;
  double learning_rate = 2e-4;
  // After the warm-up: this learning rate for the joint phase (0: --lr throughout).
  double learning_rate_after_warmup = 0.0;
  // The joint phase's rate over its iterations: "constant", or "cosine" (Loshchilov & Hutter
  // 2017, without restarts): a half cosine from that rate at the end of the warm-up to 0 at
  // --iterations, so that the last checkpoints average the batch noise out instead of
  // wandering with it (measured on the demo's data at 2400 iterations: README).
  LrSchedule lr_schedule = LrSchedule::kConstant;
  double beta1 = 0.9;
  double beta2 = 0.999;
  uint64_t seed = 1;
  DeviceChoice device = DeviceChoice::kAuto;
  int threads = 0;                // intra-op threads on CPU; 0 = all cores
  int64_t warmup_iterations = 0;  // depth pre-training: plain SfMLearner losses (no inertia,
                                  // no DHEM) for this many iterations first
  std::string init_depth;         // start the depth network from this checkpoint
  // The pose network during the warm-up: "frozen" keeps it at its initialisation (a constant
  // forward motion, NetworkOptions::init_forward) while depth finds its structure, as in the
  // paper, whose RCNN starts after the depth pre-training; "trained" trains it from the start.
  // "constant": frozen too, except the pose head's bias (the constant motion the frozen
  // network outputs), learnt at warmup_motion_lr with the depth (the CPU demo's). It does not
  // learn the direction of travel (started on the estimate, ty/tz went from -0.019 to 0 with
  // the free motion model): travel_direction and the vehicle motion model supply it.
  WarmupPose warmup_pose = WarmupPose::kFrozen;
  double warmup_motion_lr = 5e-3;  // Adam rate of the head bias with warmup_pose "constant"
  // The direction of travel in the camera (NetworkOptions::direction_x/y), where the pose
  // head's constant motion starts (free motion model) or what the translation follows
  // (vehicle): "images" estimates it from the training shots' images alone when a run starts
  // (flow/travel_direction.h: five-point algorithm, median over up to travel_direction_pairs
  // consecutive pairs); "straight" keeps the network's (0, 0 unless set). The photometric loss
  // hardly constrains it: the demo's trained networks ended at ty/tz ~ 0 against the truth's
  // -0.019, also when started on the estimate.
  TravelDirectionSource travel_direction = TravelDirectionSource::kImages;
  int travel_direction_pairs = 600;
  // With the vehicle motion model, k of tx = tz (direction_x + k yaw) (NetworkOptions::
  // vehicle_lateral, recorded there): "fixed" takes --vehicle-lateral; "poses" fits it to the
  // training shots' ground-truth poses when a run starts (model/odometry.h FitVehicleLateral; a
  // property of the rig, like a calibration: 2.49 on the demo's training drives, 1.95 over
  // KITTI 00-10's, from 0.67 on the highway to 2.7 in town, k ~ 0.5 + L / step). From the images
  // alone it cannot be had: the five-point motion of a pair at 208x64 confounds the lateral step
  // with the yaw (its tx/tz did not follow the yaw; k 0.07 against the truth's 2.6 over the same 63
  // turning pairs). On the demo's held-out sequences the trained networks' own yaw and speed with k
  // = 2.2 instead of 1 scored 0.0160-0.0179 / 0.0177-0.0194 against 0.0190-0.0208 / 0.0204-0.0221
  // (three seeds).
  VehicleLateralSource vehicle_lateral_from = VehicleLateralSource::kFixed;
  int64_t validate_every = 1000;    // iterations between validations (0: never)
  int validation_windows = 64;      // windows whose loss validation computes (0: all); the
                                    // pose and depth metrics use every held-out window
  int64_t checkpoint_every = 1000;  // iterations between checkpoints
  int64_t log_every = 10;           // iterations between progress lines / CSV rows
  // Lanes walking the training shots (dataset::SamplerOptions::lanes); 0: 8 x the batch. Each
  // batch draws `batch` of them at random; each keeps its own LSTM state.
  int lanes = 0;
  bool carry_state = true;   // carry the LSTM state across consecutive windows
  double cold_share = 0.25;  // with carry_state: this share of continuing windows still
                             // starts from a zero state (so that a cold start works)
  // Validation, best.pt and `idvo infer pose` (by default) read the pose network out as the
  // mean of the sequence and its mirror image (model/readout.h): what the network outputs for
  // every window alike towards one side cancels. The CPU demo's network turned left on straight
  // roads (+0.005 rad per frame on the held-out sequences) and the mirror reading removed it.
  bool mirror_readout = false;
  // Validation, best.pt and best_depth.pt read an exponential moving average of the weights
  // with this decay (0: the weights themselves); model/objective.h UpdateAverage. last.pt holds
  // both, so a resume continues the average.
  double ema = 0.0;
  // Oracles (upper bounds that tell a pose problem from a depth problem): the store's
  // ground-truth relative poses replace the pose network's output in every loss, or its
  // ground-truth depth maps replace the depth network's.
  bool oracle_pose = false;
  bool oracle_depth = false;
  bool augment = true;
  // With augment: the share of shot walks seen in a mirror, frames flipped left-right with the
  // intrinsics and true poses mirrored (dataset::AugmentOptions::mirror).
  double augment_mirror = 0.0;
  bool resume = false;             // continue the run in run_dir where it stopped
  bool force = false;              // replace an existing run_dir
  int64_t fail_at_iteration = -1;  // tests only: the loss of this iteration is made NaN
  // Data-parallel training (model/distributed.h). A worker learns its place from torchrun's
  // variables (RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT); --nproc-per-node N
  // starts N local workers with them. `batch` is per worker: the global batch is batch x world.
  int nproc_per_node = 0;
  DistBackend dist_backend = DistBackend::kAuto;
  double dist_timeout_s = 300.0;  // every collective and the rendezvous
  // Gradient all-reduces in buckets of this size overlapped with the backward (DDP's default
  // 25 MB); 0: one fused all-reduce of every gradient after it.
  double dist_bucket_mb = 25.0;
  // The sampler's shards (dataset::SamplerOptions::shards; 0: one per worker). Each worker
  // draws the windows of shards/world of them, so a run resumes exactly, window for window, on
  // any number of workers that divides it (a run of 1 worker has 1 shard).
  int sampler_shards = 0;
  int64_t stall_at_iteration = -1;  // tests only: this worker hangs before this iteration

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = TrainOptions;
    v(IDVO_FIELD(S, store).Required().Help("Training store (.h5)"));
    v(IDVO_FIELD(S, run_dir)
          .Flag("--run")
          .Required()
          .PerInvocation()
          .Help("Run folder: checkpoints, log.csv, validation.csv"));
    v(IDVO_FIELD(S, val_store).Help("Store of held-out shots for validation"));
    v(IDVO_FIELD(S, val_fraction)
          .AtLeast(0.0)
          .Below(1.0)
          .Help("Without --val-store: share of the store's shots held out for validation"));
    v(IDVO_FIELD(S, preset).Help("idvo (the paper) or sfmlearner (the baseline)"));
    v(IDVO_FIELD(S, size).Help(
        "Network width: full (the paper), cpu (1/4 channels, LSTM 256), tiny (tests)"));
    v(IDVO_FIELD(S, network));
    v(IDVO_FIELD(S, loss));
    v(IDVO_FIELD(S, iterations)
          .AtLeast(0)
          .PerInvocation()
          .Help("Training iterations (0: save the initial weights)"));
    v(IDVO_FIELD(S, batch).AtLeast(1).Help("Windows per iteration"));
    v(IDVO_FIELD(S, window).AtLeast(0).Help("Frames per window (0: the store's; sfmlearner: 3)"));
    v(IDVO_FIELD(S, learning_rate).Flag("--lr").Above(0.0).Help("Adam learning rate"));
    v(IDVO_FIELD(S, learning_rate_after_warmup)
          .Flag("--lr-after-warmup")
          .AtLeast(0.0)
          .Legacy(0.0)
          .Help("Learning rate of the joint phase after the warm-up (0: --lr throughout)"));
    v(IDVO_FIELD(S, lr_schedule)
          .Legacy(LrSchedule::kConstant)
          .Help("The joint phase's learning rate: constant, or cosine (a half cosine from it at "
                "the end of the warm-up to 0 at --iterations)"));
    v(IDVO_FIELD(S, beta1).AtLeast(0.0).Below(1.0).Help("Adam beta1"));
    v(IDVO_FIELD(S, beta2).AtLeast(0.0).Below(1.0).Help("Adam beta2"));
    v(IDVO_FIELD(S, seed).Help("Seed of the weights, sampler and augmentation"));
    v(IDVO_FIELD(S, device).PerInvocation().Help("Where the networks run"));
    v(IDVO_FIELD(S, threads)
          .AtLeast(0)
          .PerInvocation()
          .Help("Intra-op threads on CPU (0: every core)"));
    v(IDVO_FIELD(S, warmup_iterations)
          .Flag("--warmup")
          .AtLeast(0)
          .Help("Depth pre-training: iterations without inertia loss and DHEM first"));
    v(IDVO_FIELD(S, init_depth)
          .PerInvocation()
          .Help("Start the depth network from this checkpoint"));
    // Runs from before the warm-up modes trained the pose network in it.
    v(IDVO_FIELD(S, warmup_pose)
          .Legacy(WarmupPose::kTrained)
          .Help("The pose network in the warm-up: frozen at its initialisation (idvo), constant "
                "(frozen but for the head's bias: a learnt constant motion) or trained "
                "(sfmlearner)"));
    v(IDVO_FIELD(S, warmup_motion_lr)
          .Above(0.0)
          .Help("Adam rate of the pose head's bias in a --warmup-pose constant warm-up"));
    // Runs from before the estimate started straight ahead (recorded in their network options).
    v(IDVO_FIELD(S, travel_direction)
          .Legacy(TravelDirectionSource::kStraight)
          .Help(
              "Where the pose network's constant motion starts: images (the direction of travel in "
              "the camera estimated from the training images by the five-point algorithm; idvo) or "
              "straight (straight ahead; sfmlearner)"));
    v(IDVO_FIELD(S, vehicle_lateral_from)
          .Legacy(VehicleLateralSource::kFixed)
          .Help("k of the vehicle motion model: fixed (--vehicle-lateral) or poses (fitted to the "
                "training shots' ground-truth poses when a run starts)"));
    v(IDVO_FIELD(S, travel_direction_pairs)
          .AtLeast(1)
          .Help("Consecutive image pairs the direction of travel is estimated from"));
    v(IDVO_FIELD(S, validate_every).AtLeast(0).Help("Iterations between validations (0: never)"));
    v(IDVO_FIELD(S, validation_windows)
          .Flag("--val-windows")
          .AtLeast(0)
          .Help("Validation windows whose loss is computed (0: all; the pose and depth metrics use "
                "every held-out window)"));
    v(IDVO_FIELD(S, checkpoint_every)
          .AtLeast(0)
          .PerInvocation()
          .Help("Iterations between checkpoints"));
    v(IDVO_FIELD(S, log_every)
          .AtLeast(1)
          .PerInvocation()
          .Help("Iterations between progress lines"));
    v(IDVO_FIELD(S, lanes).AtLeast(0).Help(
        "Lanes walking the training shots, each with its LSTM state; every batch takes --batch "
        "of them at random (0: 8 x the batch; --batch: consecutive batches continue the same "
        "windows)"));
    v(IDVO_FIELD(S, carry_state)
          .Flag("--no-carry-state")
          .Negated()
          .Help("Start the LSTM from zeros in every window"));
    v(IDVO_FIELD(S, cold_share)
          .Range(0.0, 1.0)
          .Legacy(0.0)
          .Help("Share of continuing windows that still start from a zero LSTM state"));
    v(IDVO_FIELD(S, mirror_readout)
          .Help("Validation, best.pt and infer pose read the pose network out as the mean of the "
                "sequence and its mirror image (a bias towards turning one way cancels)"));
    v(IDVO_FIELD(S, ema)
          .Range(0.0, 0.9999)
          .Legacy(0.0)
          .Help("Decay of the moving average of the weights that validation, best.pt and "
                "best_depth.pt use (0: the weights themselves)"));
    v(IDVO_FIELD(S, oracle_pose)
          .Help("Upper bound: the store's true relative poses replace the pose network's in every "
                "loss "
                "(depth learns alone)"));
    v(IDVO_FIELD(S, oracle_depth)
          .Help(
              "Upper bound: the store's true depth maps replace the depth network's in every loss "
              "(pose learns alone; needs a store with depth)"));
    v(IDVO_FIELD(S, augment)
          .Flag("--no-augment")
          .Negated()
          .Help("No scale/crop/brightness augmentation"));
    v(IDVO_FIELD(S, augment_mirror)
          .Range(0.0, 1.0)
          .Legacy(0.0)
          .Help("Share of shot walks seen in a mirror (frames flipped left-right, the principal "
                "point and true poses mirrored; a lane keeps it for its whole walk of a shot)"));
    v(IDVO_FIELD(S, resume).NotRecorded().PerInvocation().Help(
        "Continue the run folder from checkpoints/last.pt"));
    v(IDVO_FIELD(S, force).NotRecorded().PerInvocation().Help("Replace an existing run folder"));
    v(IDVO_FIELD(S, fail_at_iteration).NotRecorded().PerInvocation().Hidden());
    v(IDVO_FIELD(S, nproc_per_node)
          .NotRecorded()
          .PerInvocation()
          .AtLeast(0)
          .Help("Start this many local workers of one data-parallel run (0: this process is the "
                "one worker, or torchrun's RANK/WORLD_SIZE say which)"));
    v(IDVO_FIELD(S, dist_backend)
          .NotRecorded()
          .PerInvocation()
          .Help("Communication of a data-parallel run: gloo (CPU), nccl (CUDA) or auto"));
    v(IDVO_FIELD(S, dist_timeout_s)
          .Flag("--dist-timeout")
          .NotRecorded()
          .PerInvocation()
          .Above(0.0)
          .Unit("s")
          .Help("A data-parallel run stops when the rendezvous or any exchange between workers "
                "takes longer"));
    v(IDVO_FIELD(S, dist_bucket_mb)
          .NotRecorded()
          .PerInvocation()
          .AtLeast(0.0)
          .Unit("MB")
          .Help("Gradients all-reduced in buckets of this size while the backward runs (0: one "
                "all-reduce of all of them after it)"));
    v(IDVO_FIELD(S, sampler_shards)
          .AtLeast(0)
          .Legacy(1)
          .Help("Shards of the window sampler (0: one per worker); a run resumes window for "
                "window on any number of workers dividing it"));
    v(IDVO_FIELD(S, stall_at_iteration).NotRecorded().PerInvocation().Hidden());
  }

  // Applies `preset` and `size` to network/loss (call before flags refine them).
  void ApplyPresets();
  void Check() const;
  // Adam's rate for the iteration that follows `done` iterations: --lr in the warm-up, then
  // --lr-after-warmup (or --lr) under --lr-schedule.
  double LearningRate(int64_t done) const;
};

struct InferDepthOptions {
  std::string checkpoint;
  std::string data_root;    // KITTI raw root the list refers to
  std::string files;        // Eigen-style list (test_files_eigen.txt lines)
  std::string output;       // .npy, N x H x W float32 depth at the network's size
  double constant_m = 0.0;  // > 0: the constant-depth baseline (every pixel at this depth)
  DeviceChoice device = DeviceChoice::kAuto;
  int threads = 0;
  int batch = 8;
  bool force = false;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = InferDepthOptions;
    v(IDVO_FIELD(S, checkpoint).Required().Help("A checkpoint of idvo train"));
    v(IDVO_FIELD(S, data_root).Flag("--data").Required().Help("KITTI raw root the list refers to"));
    v(IDVO_FIELD(S, files).Required().Help("Image list (test_files_eigen.txt format)"));
    v(IDVO_FIELD(S, output).Flag("--out").Required().Help(
        "The .npy to write (N x H x W float32 depth)"));
    v(IDVO_FIELD(S, constant_m)
          .Flag("--constant")
          .AtLeast(0.0)
          .Unit("m")
          .Help("Baseline: every pixel at this depth instead of the network's prediction (0: the "
                "network)"));
    v(IDVO_FIELD(S, device).Help("Where the network runs"));
    v(IDVO_FIELD(S, threads).AtLeast(0).Help("Intra-op threads (0: every core)"));
    v(IDVO_FIELD(S, batch).AtLeast(1).Help("Images per forward pass"));
    v(IDVO_FIELD(S, force).Help("Replace an existing output"));
  }
  void Check() const;
};

// Where `infer pose` and `infer mean-odometry` write: for each sequence of a KITTI odometry
// root, <out>/NN.txt (the full trajectory) and <out>/snippets/NN/ (SfMLearner snippet files).
struct SequenceOutputs {
  std::string odometry_root;  // <root>/sequences/NN/image_2 and times.txt
  std::vector<std::string> sequences = {"09", "10"};
  std::string output_dir;
  int snippet_window = 5;  // frames per snippet file
  bool force = false;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = SequenceOutputs;
    v(IDVO_FIELD(S, odometry_root)
          .Flag("--odometry")
          .Required()
          .Help("KITTI odometry root (sequences/NN/image_2, times.txt)"));
    v(IDVO_FIELD(S, sequences).Help("Sequences"));
    v(IDVO_FIELD(S, output_dir)
          .Flag("--out")
          .Required()
          .Help("Output folder: NN.txt and snippets/NN/"));
    v(IDVO_FIELD(S, snippet_window).AtLeast(2).Help("Frames per snippet file"));
    v(IDVO_FIELD(S, force).Help("Replace an existing output folder"));
  }
  void Check() const;
};

struct InferPoseOptions {
  std::string checkpoint;
  SequenceOutputs out;
  // How the RCNN's snippets are read out: "carried" cuts them from the full-trajectory pass,
  // whose LSTM state runs on from the sequence's first frame (as in training); "cold" runs
  // each snippet from a zero state.
  SnippetState snippet_state = SnippetState::kCarried;
  // "auto": mirror-averaged when the checkpoint was trained with mirror_readout (validation
  // read it so); "on" / "off" override it.
  MirrorMode mirror = MirrorMode::kAuto;
  DeviceChoice device = DeviceChoice::kAuto;
  int threads = 0;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = InferPoseOptions;
    v(IDVO_FIELD(S, checkpoint).Required().Help("A checkpoint of idvo train"));
    v(IDVO_FIELD(S, out));
    v(IDVO_FIELD(S, snippet_state)
          .Help("carried: snippets cut from the full pass, LSTM state carried from the first "
                "frame (as trained); cold: each snippet from a zero state"));
    v(IDVO_FIELD(S, mirror).Help(
        "Mean of the sequence and its mirror image: auto (as the checkpoint was validated, "
        "train --mirror-readout), on, off"));
    v(IDVO_FIELD(S, device).Help("Where the network runs"));
    v(IDVO_FIELD(S, threads).AtLeast(0).Help("Intra-op threads (0: every core)"));
  }
  void Check() const;
};

struct MeanOdometryOptions {
  std::string store;  // training store with ground-truth poses
  SequenceOutputs out;

  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(MeanOdometryOptions, store)
          .Required()
          .Help("Training store with ground-truth poses"));
    v(IDVO_FIELD(MeanOdometryOptions, out));
  }
  void Check() const;
};

// The recorded options (common/fields.h), as options.json and the checkpoints hold them.
inline nlohmann::json ToJson(const NetworkOptions& o) { return FieldsToJson(o); }
inline nlohmann::json ToJson(const LossOptions& o) { return FieldsToJson(o); }
inline nlohmann::json ToJson(const TrainOptions& o) { return FieldsToJson(o); }
// Reads what ToJson wrote (a checkpoint's options; fields a record lacks take the value runs
// from before them were trained with) and checks it; throws InputError naming `source`.
NetworkOptions NetworkOptionsFromJson(const nlohmann::json& j, const std::string& source);
LossOptions LossOptionsFromJson(const nlohmann::json& j, const std::string& source);
// The recorded options of a run (its options.json or a checkpoint's) with the per-invocation
// settings (iterations, device, threads, logging, run folder) of `now`.
TrainOptions TrainOptionsFromRecord(const nlohmann::json& saved, const TrainOptions& now,
                                    const std::string& source);

}  // namespace idvo::model
