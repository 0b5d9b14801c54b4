#pragma once

// `idvo train`: the training loop (torch-free interface for the CLI).
//
// A run folder holds:
//   options.json            the resolved options (presets applied, flags over config file)
//   log.csv                 one row per iteration: every loss term, it/s
//   validation.csv          one row per validation: loss, 5-frame snippet ATE on every window
//                           of the held-out shots (carried and cold LSTM state) next to the
//                           mean-odometry baseline, depth abs_rel next to a constant depth
//                           when the store has ground-truth depth
//   disparity.csv           per validation and scale: the share of saturated disparities and
//                           a histogram of disparity / its mean
//   checkpoints/last.pt     written every --checkpoint-every iterations, at the end and on
//                           SIGINT/SIGTERM (atomically; --resume continues from it)
//   checkpoints/best.pt     the checkpoint of the best carried snippet ATE (or loss), chosen
//                           only after the warm-up
//   checkpoints/best_depth.pt  the checkpoint of the best validation depth abs_rel, chosen
//                           only after the warm-up, when the store has ground-truth depth
//                           (not with --oracle-depth, whose depth network does not learn,
//                           nor with --oracle-pose, whose best.pt is chosen on the depth)

#include "model/options.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::model {

struct ValidationRecord {
  int64_t iteration = 0;
  double loss = 0.0;  // the objective (no augmentation, DHEM and inertia on) on loss_windows
  size_t loss_windows = 0;
  // Mean 5-frame (window) snippet ATE over every window of the validation shots, NaN without
  // ground truth: `ate` is the carried reading (model/readout.h, the headline and what
  // best.pt is chosen on), `ate_cold` each window from a zero LSTM state.
  double ate = 0.0;
  double ate_std = 0.0;
  double ate_cold = 0.0;
  double ate_cold_std = 0.0;
  double baseline_ate = 0.0;  // the mean-odometry prediction on the same windows
  size_t windows = 0;
  // Depth of the validation frames against the store's ground truth (median scaling, depth in
  // (1e-3, 80) m), and the constant-depth baseline; NaN when the store has no depth.
  double abs_rel = 0.0;
  double abs_rel_constant = 0.0;
  size_t depth_images = 0;
  double translation_over_depth = 0.0;  // mean |t| / mean depth in the loss windows
};

struct TrainSummary {
  int64_t first_iteration = 0;  // > 0 when resumed
  int64_t iterations = 0;       // completed, counting from the run's start
  bool interrupted = false;     // stopped by SIGINT/SIGTERM (checkpoint written)
  double seconds = 0.0;
  double iterations_per_s = 0.0;
  double last_loss = 0.0;
  std::vector<ValidationRecord> validations;
  std::string last_checkpoint;
  std::string best_checkpoint;        // empty when no validation ran
  std::string best_depth_checkpoint;  // empty without a depth validation
  int rank = 0;                       // this worker's (only worker 0 writes the run folder)
  int world = 1;
  int global_batch = 0;                 // windows per iteration over all workers
  double exchange_s_per_step = 0.0;     // mean time in the gradient and loss all-reduces
  double reduced_bytes_per_step = 0.0;  // size of what is all-reduced per step
};

// Trains as `options` says. Throws InputError for bad input (store, run folder, checkpoint)
// and when the loss becomes NaN or infinite (the message names the iteration and the last
// good checkpoint, which is kept).
//
// Data-parallel: a worker learns its place from torchrun's variables (RANK, WORLD_SIZE,
// LOCAL_RANK, MASTER_ADDR, MASTER_PORT; model/distributed.h). Every worker trains on its share
// of each global batch; gradients are averaged, worker 0 writes the logs, validation (computed
// by all, shared out) and checkpoints. A worker that dies or hangs past --dist-timeout ends the
// others with a WorkerLost error naming it and the last checkpoint.
TrainSummary RunTrain(const TrainOptions& options);
struct WorkerPlace;
TrainSummary RunTrain(const TrainOptions& options, const WorkerPlace& place);

}  // namespace idvo::model
