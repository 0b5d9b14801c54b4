#include "cli/commands.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "model/infer.h"
#include "model/options.h"
#include "model/trainer.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <ostream>

namespace idvo::cli {

namespace {

// Flags that refine a preset: applied after it, only when given.
struct Refinements {
  std::optional<int> width_divisor, lstm_hidden, lstm_layers, scales, icp_iterations, icp_points;
  std::optional<double> w_inertia, w_rec, w_ssim, w_3d, w_mask, w_smooth, w_edge_smooth,
      w_edge_smooth_after, w_disparity_level, chi, a_typ, j_typ, inertia_step, dhem_gain,
      dhem_max_fraction, init_forward, translation_scale, rotation_scale, vehicle_lateral;
  std::optional<std::string> depth_norm, warmup_pose, travel_direction, motion_model;
  bool no_dhem = false, no_inertia = false, no_rcnn = false, no_explainability = false;

  void ApplyTo(model::TrainOptions* o) const {
    auto set = [](auto& field, const auto& value) {
      if (value) field = *value;
    };
    set(o->network.width_divisor, width_divisor);
    set(o->network.lstm_hidden, lstm_hidden);
    set(o->network.lstm_layers, lstm_layers);
    set(o->loss.scales, scales);
    set(o->loss.icp_iterations, icp_iterations);
    set(o->loss.icp_max_points, icp_points);
    set(o->loss.w_inertia, w_inertia);
    set(o->loss.w_rec, w_rec);
    set(o->loss.w_ssim, w_ssim);
    set(o->loss.w_3d, w_3d);
    set(o->loss.w_mask, w_mask);
    set(o->loss.w_smooth, w_smooth);
    set(o->loss.w_edge_smooth, w_edge_smooth);
    set(o->loss.w_edge_smooth_after, w_edge_smooth_after);
    set(o->loss.w_disparity_level, w_disparity_level);
    set(o->loss.depth_norm, depth_norm);
    set(o->loss.inertia_step_m, inertia_step);
    set(o->network.init_forward, init_forward);
    set(o->network.translation_scale, translation_scale);
    set(o->network.rotation_scale, rotation_scale);
    set(o->network.motion_model, motion_model);
    set(o->network.vehicle_lateral, vehicle_lateral);
    set(o->warmup_pose, warmup_pose);
    set(o->travel_direction, travel_direction);
    set(o->loss.chi, chi);
    set(o->loss.a_typ, a_typ);
    set(o->loss.j_typ, j_typ);
    set(o->loss.dhem_gain, dhem_gain);
    set(o->loss.dhem_max_fraction, dhem_max_fraction);
    if (no_dhem) o->loss.dhem = false;
    if (no_inertia) o->loss.inertia = false;
    if (no_rcnn) o->network.rcnn = false;
    if (no_explainability) o->network.explainability = false;
  }
};

void PrintValidations(const model::TrainSummary& s, std::ostream& out) {
  if (s.validations.empty()) return;
  out << "| iteration | val loss | snippet ATE carried | ± std | cold | mean odometry ATE | "
         "windows | depth abs_rel | constant depth |\n"
      << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& v : s.validations) {
    out << "| " << v.iteration << " | " << FormatNumber(v.loss, 4) << " | "
        << FormatNumber(v.ate, 4) << " | " << FormatNumber(v.ate_std, 4) << " | "
        << FormatNumber(v.ate_cold, 4) << " | " << FormatNumber(v.baseline_ate, 4) << " | "
        << v.windows << " | " << FormatNumber(v.abs_rel, 4) << " | "
        << FormatNumber(v.abs_rel_constant, 4) << " |\n";
  }
}

}  // namespace

void AddTrainCommand(CLI::App* app, const CommandRunnerSlot& select) {
  struct Flags {
    model::TrainOptions options;
    Refinements refine;
  };
  auto flags = std::make_shared<Flags>();
  model::TrainOptions& o = flags->options;
  Refinements& r = flags->refine;
  CLI::App* cmd = app->add_subcommand(
      "train", "Train iDVO (or the sfmlearner baseline) on an HDF5 store from idvo prepare");
  cmd->add_option("--store", o.store, "Training store (.h5)")->required();
  cmd->add_option("--run", o.run_dir, "Run folder: checkpoints, log.csv, validation.csv")
      ->required();
  cmd->add_option("--val-store", o.val_store, "Store of held-out shots for validation");
  cmd->add_option("--val-fraction", o.val_fraction,
                  "Without --val-store: share of the store's shots held out for validation")
      ->capture_default_str();
  cmd->add_option("--preset", o.preset, "idvo (the paper) or sfmlearner (the baseline)")
      ->check(CLI::IsMember({"idvo", "sfmlearner"}))
      ->capture_default_str();
  cmd->add_option("--size", o.size,
                  "Network width: full (the paper), cpu (1/4 channels, LSTM 256), tiny (tests)")
      ->check(CLI::IsMember({"full", "cpu", "tiny"}))
      ->capture_default_str();
  cmd->add_option("--iterations", o.iterations, "Training iterations")->capture_default_str();
  cmd->add_option("--batch", o.batch, "Windows per iteration")->capture_default_str();
  cmd->add_option("--window", o.window, "Frames per window (0: the store's; sfmlearner: 3)");
  cmd->add_option("--lr", o.learning_rate, "Adam learning rate")->capture_default_str();
  cmd->add_option("--beta1", o.beta1, "Adam beta1")->capture_default_str();
  cmd->add_option("--beta2", o.beta2, "Adam beta2")->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the weights, sampler and augmentation")
      ->capture_default_str();
  cmd->add_option("--device", o.device, "auto, cpu or cuda")->capture_default_str();
  cmd->add_option("--threads", o.threads, "Intra-op threads on CPU (0: every core)")
      ->capture_default_str();
  cmd->add_option("--warmup", o.warmup_iterations,
                  "Depth pre-training: iterations without inertia loss and DHEM first")
      ->capture_default_str();
  cmd->add_option("--init-depth", o.init_depth, "Start the depth network from this checkpoint");
  cmd->add_option("--warmup-pose", r.warmup_pose,
                  "The pose network in the warm-up: frozen at its initialisation (idvo), "
                  "constant (frozen but for the head's bias: a learnt constant motion) or "
                  "trained (sfmlearner)")
      ->check(CLI::IsMember({"frozen", "constant", "trained"}));
  cmd->add_option("--travel-direction", r.travel_direction,
                  "Where the pose network's constant motion starts: images (the direction of "
                  "travel in the camera estimated from the training images by the five-point "
                  "algorithm; idvo) or straight (straight ahead; sfmlearner)")
      ->check(CLI::IsMember({"images", "straight"}));
  cmd->add_option("--travel-direction-pairs", o.travel_direction_pairs,
                  "Consecutive image pairs the direction of travel is estimated from")
      ->capture_default_str();
  cmd->add_option("--warmup-motion-lr", o.warmup_motion_lr,
                  "Adam rate of the pose head's bias in a --warmup-pose constant warm-up")
      ->capture_default_str();
  cmd->add_option("--validate-every", o.validate_every, "Iterations between validations (0: never)")
      ->capture_default_str();
  cmd->add_option("--val-windows", o.validation_windows,
                  "Validation windows whose loss is computed (0: all; the pose and depth metrics "
                  "use every held-out window)")
      ->capture_default_str();
  cmd->add_option("--lr-after-warmup", o.learning_rate_after_warmup,
                  "Learning rate of the joint phase after the warm-up (0: --lr throughout)")
      ->capture_default_str();
  cmd->add_option("--lanes", o.lanes,
                  "Lanes walking the training shots, each with its LSTM state; every batch takes "
                  "--batch of them at random (0: 8 x the batch; --batch: consecutive batches "
                  "continue the same windows)")
      ->capture_default_str();
  cmd->add_flag("--mirror-readout", o.mirror_readout,
                "Validation, best.pt and infer pose read the pose network out as the mean of the "
                "sequence and its mirror image (a bias towards turning one way cancels)");
  cmd->add_option("--cold-share", o.cold_share,
                  "Share of continuing windows that still start from a zero LSTM state")
      ->capture_default_str();
  cmd->add_flag("--oracle-pose", o.oracle_pose,
                "Upper bound: the store's true relative poses replace the pose network's in "
                "every loss (depth learns alone)");
  cmd->add_flag("--oracle-depth", o.oracle_depth,
                "Upper bound: the store's true depth maps replace the depth network's in every "
                "loss (pose learns alone; needs a store with depth)");
  cmd->add_option("--checkpoint-every", o.checkpoint_every, "Iterations between checkpoints")
      ->capture_default_str();
  cmd->add_option("--log-every", o.log_every, "Iterations between progress lines")
      ->capture_default_str();
  cmd->add_flag(
      "--no-carry-state", [&o](int64_t) { o.carry_state = false; },
      "Start the LSTM from zeros in every window");
  cmd->add_flag(
      "--no-augment", [&o](int64_t) { o.augment = false; },
      "No scale/crop/brightness augmentation");
  cmd->add_flag("--resume", o.resume, "Continue the run folder from checkpoints/last.pt");
  cmd->add_flag("--force", o.force, "Replace an existing run folder");
  // Refinements of the preset.
  cmd->add_flag("--no-dhem", r.no_dhem, "Ablation: no dynamic hard-edge mask");
  cmd->add_flag("--no-inertia", r.no_inertia, "Ablation: no inertia loss");
  cmd->add_flag("--no-rcnn", r.no_rcnn, "Ablation: the LSTM replaced by kernel-1 convolutions");
  cmd->add_flag("--no-explainability", r.no_explainability, "No explainability mask decoder");
  cmd->add_option("--width-divisor", r.width_divisor, "Divide every network's channels by this");
  cmd->add_option("--lstm-hidden", r.lstm_hidden, "Units per LSTM layer");
  cmd->add_option("--lstm-layers", r.lstm_layers, "LSTM layers");
  cmd->add_option("--w-inertia", r.w_inertia, "Weight w1 of the inertia loss");
  cmd->add_option("--w-rec", r.w_rec, "Weight w2 of the masked L1 reconstruction");
  cmd->add_option("--w-ssim", r.w_ssim, "Weight w3 of SSIM");
  cmd->add_option("--w-3d", r.w_3d, "Weight w4 of the 3D point-cloud alignment");
  cmd->add_option("--w-mask", r.w_mask, "Weight w5 of the explainability mask BCE");
  cmd->add_option("--w-smooth", r.w_smooth, "Weight of the second-order disparity smoothness");
  cmd->add_option("--w-edge-smooth", r.w_edge_smooth,
                  "Weight of the edge-aware smoothness of mean-normalised disparity in the "
                  "warm-up (default 0.001)");
  cmd->add_option("--w-edge-smooth-after", r.w_edge_smooth_after,
                  "Its weight after the warm-up (default 0)");
  cmd->add_option("--w-disparity-level", r.w_disparity_level,
                  "Weight keeping each disparity map's mean near 1 when nothing else fixes its "
                  "level (mean-normalised depth, --oracle-pose; default 0.01)");
  cmd->add_option("--depth-norm", r.depth_norm,
                  "mean: depth divided by each window's mean before warping (scale-free; default "
                  "of idvo), disparity: by its harmonic mean (the disparity by its mean; the CPU "
                  "demo's), none: metric (sfmlearner)")
      ->check(CLI::IsMember({"mean", "disparity", "none"}));
  cmd->add_option("--init-forward", r.init_forward,
                  "Initial forward translation per frame of the pose head (in mean depths; "
                  "default 0.045, 0: LibTorch's initialisation)");
  cmd->add_option("--pose-scale-translation", r.translation_scale,
                  "Factor of the pose head's translation outputs (default 0.01, SfMLearner's)");
  cmd->add_option("--pose-scale-rotation", r.rotation_scale,
                  "Factor of the pose head's rotation outputs in rad (default 0.01, SfMLearner's; "
                  "the CPU demo: 0.1)");
  cmd->add_option("--motion-model", r.motion_model,
                  "free: the pose head's six outputs are the motion (the paper's); vehicle: the "
                  "translation follows the car, tx = tz (direction_x + k yaw), ty = tz "
                  "direction_y (the CPU demo's)")
      ->check(CLI::IsMember({"free", "vehicle"}));
  cmd->add_option("--vehicle-lateral", r.vehicle_lateral,
                  "k of the vehicle model: tx / (tz yaw) (default 1.0)");
  cmd->add_option("--chi", r.chi, "Angular weight of the inertia acceleration (m per rad)");
  cmd->add_option("--a-typ", r.a_typ,
                  "Typical acceleration, per frame^2 (the paper's units; default 2.0)");
  cmd->add_option("--j-typ", r.j_typ, "Typical jerk, per frame^3 (default 0.5)");
  cmd->add_option("--inertia-step", r.inertia_step,
                  "The mean step (m per frame) the batch's translations are scaled to in the "
                  "inertia loss (default 1.0: KITTI's 10 m/s at 10 Hz)");
  cmd->add_option("--dhem-gain", r.dhem_gain, "DHEM band = gain x outward border displacement");
  cmd->add_option("--dhem-max-fraction", r.dhem_max_fraction, "DHEM band cap, share of the size");
  cmd->add_option("--scales", r.scales, "Loss scales (1-4)");
  cmd->add_option("--icp-iterations", r.icp_iterations, "ICP steps of the 3D loss");
  cmd->add_option("--icp-points", r.icp_points, "Points per pair and scale in the 3D loss");
  cmd->add_option("--fail-at-iteration", o.fail_at_iteration)->group("");  // tests only
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      model::TrainOptions options = flags->options;
      options.ApplyPresets();
      // An explicit --window wins over the preset's.
      if (flags->options.window != 0) options.window = flags->options.window;
      flags->refine.ApplyTo(&options);
      const model::TrainSummary s = model::RunTrain(options);
      out << "trained " << s.iterations << " iterations"
          << (s.first_iteration > 0 ? " (resumed at " + std::to_string(s.first_iteration) + ")"
                                    : "")
          << " in " << FormatNumber(s.seconds, 4) << " s, " << FormatNumber(s.iterations_per_s, 3)
          << " it/s; last loss " << FormatNumber(s.last_loss, 4) << "\n";
      PrintValidations(s, out);
      out << "last checkpoint: " << s.last_checkpoint << "\n";
      if (!s.best_checkpoint.empty()) out << "best checkpoint: " << s.best_checkpoint << "\n";
      return s.interrupted ? 130 : 0;
    });
  });
}

void AddInferCommand(CLI::App* app, const CommandRunnerSlot& select) {
  CLI::App* infer =
      app->add_subcommand("infer", "Predictions of a trained model, ready for idvo evaluate");
  infer->require_subcommand(1);

  auto depth = std::make_shared<model::InferDepthOptions>();
  CLI::App* d = infer->add_subcommand("depth", "Depth for an Eigen-style image list, to .npy");
  d->add_option("--checkpoint", depth->checkpoint, "A checkpoint of idvo train")->required();
  d->add_option("--data", depth->data_root, "KITTI raw root the list refers to")->required();
  d->add_option("--files", depth->files, "Image list (test_files_eigen.txt format)")->required();
  d->add_option("--out", depth->output, "The .npy to write (N x H x W float32 depth)")->required();
  d->add_option("--constant", depth->constant_m,
                "Baseline: every pixel at this depth (m) instead of the network's prediction");
  d->add_option("--device", depth->device, "auto, cpu or cuda")->capture_default_str();
  d->add_option("--threads", depth->threads, "Intra-op threads (0: every core)");
  d->add_option("--batch", depth->batch, "Images per forward pass")->capture_default_str();
  d->add_flag("--force", depth->force, "Replace an existing output");
  d->callback([depth, select] {
    select([depth](std::ostream& out) {
      const model::InferSummary s = model::RunInferDepth(*depth);
      out << "wrote " << depth->output << ": " << s.items << " depth maps in "
          << FormatNumber(s.seconds, 3) << " s\n";
      return 0;
    });
  });

  auto pose = std::make_shared<model::InferPoseOptions>();
  CLI::App* p = infer->add_subcommand(
      "pose", "Full KITTI trajectories and 5-frame snippet files for odometry sequences");
  p->add_option("--checkpoint", pose->checkpoint, "A checkpoint of idvo train")->required();
  p->add_option("--odometry", pose->odometry_root, "KITTI odometry root (sequences/NN/image_2)")
      ->required();
  p->add_option("--sequences", pose->sequences, "Sequences")->delimiter(',')->capture_default_str();
  p->add_option("--out", pose->output_dir, "Output folder: NN.txt and snippets/NN/")->required();
  p->add_option("--snippet-window", pose->snippet_window, "Frames per snippet file")
      ->capture_default_str();
  p->add_option("--snippet-state", pose->snippet_state,
                "carried: snippets cut from the full pass, LSTM state carried from the first "
                "frame (as trained); cold: each snippet from a zero state")
      ->check(CLI::IsMember({"carried", "cold"}))
      ->capture_default_str();
  p->add_option("--mirror", pose->mirror,
                "Mean of the sequence and its mirror image: auto (as the checkpoint was "
                "validated, train --mirror-readout), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  p->add_option("--device", pose->device, "auto, cpu or cuda")->capture_default_str();
  p->add_option("--threads", pose->threads, "Intra-op threads (0: every core)");
  p->add_flag("--force", pose->force, "Replace an existing output folder");
  p->callback([pose, select] {
    select([pose](std::ostream& out) {
      const model::InferSummary s = model::RunInferPose(*pose);
      out << "wrote " << pose->output_dir << ": " << s.outputs.size() << " sequences, " << s.items
          << " frames in " << FormatNumber(s.seconds, 3) << " s\n";
      return 0;
    });
  });

  auto mean = std::make_shared<model::MeanOdometryOptions>();
  CLI::App* m = infer->add_subcommand(
      "mean-odometry", "The \"Mean Odom.\" baseline: every step the training store's mean motion");
  m->add_option("--store", mean->store, "Training store with ground-truth poses")->required();
  m->add_option("--odometry", mean->odometry_root, "KITTI odometry root of the sequences")
      ->required();
  m->add_option("--sequences", mean->sequences, "Sequences")->delimiter(',')->capture_default_str();
  m->add_option("--out", mean->output_dir, "Output folder: NN.txt and snippets/NN/")->required();
  m->add_option("--snippet-window", mean->snippet_window, "Frames per snippet file")
      ->capture_default_str();
  m->add_flag("--force", mean->force, "Replace an existing output folder");
  m->callback([mean, select] {
    select([mean](std::ostream& out) {
      const model::InferSummary s = model::RunMeanOdometry(*mean);
      out << "wrote " << mean->output_dir << ": " << s.outputs.size() << " sequences, " << s.items
          << " frames\n";
      return 0;
    });
  });
}

}  // namespace idvo::cli
