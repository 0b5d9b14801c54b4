#pragma once

// Options of the model, its losses, the trainer and inference. This header is free of
// LibTorch so the CLI can bind flags to it without paying for <torch/torch.h>.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::model {

// The networks (protocols §5). Channel counts are the paper's divided by `width_divisor`.
struct NetworkOptions {
  // "idvo": the pose RCNN over each adjacent pair, LSTM state carried along a shot;
  // "sfmlearner": SfMLearner's pose network over the whole snippet, poses target -> sources.
  std::string pose_net = "idvo";
  int width_divisor = 1;   // 1 = the paper's channels (DispNet ~31.6 M parameters)
  int lstm_hidden = 1000;  // units in each LSTM layer
  int lstm_layers = 2;
  bool rcnn = true;  // false (--no-rcnn): the LSTM replaced by kernel-1 convolutions
  // The fifth convolution's features are average-pooled to this grid before the LSTM (the
  // paper does not say how a feature map enters an LSTM; a coarse grid keeps left/right and
  // up/down apart while the input stays small).
  int pool_rows = 2;
  int pool_cols = 4;
  bool explainability = true;  // the mask decoder (multi-scale explainability masks)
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
  std::string motion_model = "free";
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
  std::string depth_norm = "mean";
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
  int icp_iterations = 3;           // ICP steps of the 3D loss per pair and scale
  int icp_max_points = 1024;        // points of the 3D loss per pair and scale (subsampled)

  void Check() const;
};

struct TrainOptions {
  std::string store;      // the HDF5 training store (idvo prepare)
  std::string val_store;  // held-out shots for validation (optional)
  std::string run_dir;    // checkpoints, logs, options (must not exist unless --force/--resume)
  std::string preset = "idvo";  // idvo | sfmlearner (fixes network + losses; flags refine)
  std::string size = "full";    // full | cpu | tiny: network width for the machine at hand
  NetworkOptions network;
  LossOptions loss;
  int window = 0;             // frames per training window (0: the store's; sfmlearner: 3)
  double val_fraction = 0.1;  // without --val-store: this share of the shots held out
  int64_t iterations = 200000;
  int batch = 16;
  double learning_rate = 2e-4;
  // After the warm-up: this learning rate for the joint phase (0: --lr throughout).
  double learning_rate_after_warmup = 0.0;
  double beta1 = 0.9;
  double beta2 = 0.999;
  uint64_t seed = 1;
  std::string device = "auto";    // auto | cpu | cuda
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
  std::string warmup_pose = "frozen";
  double warmup_motion_lr = 5e-3;  // Adam rate of the head bias with warmup_pose "constant"
  // The direction of travel in the camera (NetworkOptions::direction_x/y), where the pose
  // head's constant motion starts (free motion model) or what the translation follows
  // (vehicle): "images" estimates it from the training shots' images alone when a run starts
  // (flow/travel_direction.h: five-point algorithm, median over up to travel_direction_pairs
  // consecutive pairs); "straight" keeps the network's (0, 0 unless set). The photometric loss
  // hardly constrains it: the demo's trained networks ended at ty/tz ~ 0 against the truth's
  // -0.019, also when started on the estimate.
  std::string travel_direction = "images";
  int travel_direction_pairs = 600;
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
  // Oracles (upper bounds that tell a pose problem from a depth problem): the store's
  // ground-truth relative poses replace the pose network's output in every loss, or its
  // ground-truth depth maps replace the depth network's.
  bool oracle_pose = false;
  bool oracle_depth = false;
  bool augment = true;
  bool resume = false;             // continue the run in run_dir where it stopped
  bool force = false;              // replace an existing run_dir
  int64_t fail_at_iteration = -1;  // tests only: the loss of this iteration is made NaN

  // Applies `preset` and `size` to network/loss (call before flags refine them).
  void ApplyPresets();
  void Check() const;
};

struct InferDepthOptions {
  std::string checkpoint;
  std::string data_root;    // KITTI raw root the list refers to
  std::string files;        // Eigen-style list (test_files_eigen.txt lines)
  std::string output;       // .npy, N x H x W float32 depth at the network's size
  double constant_m = 0.0;  // > 0: the constant-depth baseline (every pixel at this depth)
  std::string device = "auto";
  int threads = 0;
  int batch = 8;
  bool force = false;
  void Check() const;
};

struct InferPoseOptions {
  std::string checkpoint;
  std::string odometry_root;  // <root>/sequences/NN/image_2
  std::vector<std::string> sequences = {"09", "10"};
  std::string output_dir;  // <out>/NN.txt (full KITTI trajectory) and <out>/snippets/NN/
  int snippet_window = 5;  // frames per SfMLearner snippet file
  // How the RCNN's snippets are read out: "carried" cuts them from the full-trajectory pass,
  // whose LSTM state runs on from the sequence's first frame (as in training); "cold" runs
  // each snippet from a zero state.
  std::string snippet_state = "carried";
  // "auto": mirror-averaged when the checkpoint was trained with mirror_readout (validation
  // read it so); "on" / "off" override it.
  std::string mirror = "auto";
  std::string device = "auto";
  int threads = 0;
  bool force = false;
  void Check() const;
};

struct MeanOdometryOptions {
  std::string store;          // training store with ground-truth poses
  std::string odometry_root;  // sequences to predict (for frame counts and times)
  std::vector<std::string> sequences = {"09", "10"};
  std::string output_dir;
  int snippet_window = 5;
  bool force = false;
  void Check() const;
};

nlohmann::json ToJson(const NetworkOptions& o);
nlohmann::json ToJson(const LossOptions& o);
nlohmann::json ToJson(const TrainOptions& o);
// Reads what ToJson wrote (a checkpoint's options); throws InputError naming `source`.
NetworkOptions NetworkOptionsFromJson(const nlohmann::json& j, const std::string& source);
LossOptions LossOptionsFromJson(const nlohmann::json& j, const std::string& source);

}  // namespace idvo::model
