#pragma once

// `idvo train`: the training loop (torch-free interface for the CLI).
//
// A run folder holds:
//   options.json            the resolved options (presets applied, flags over config file)
//   log.csv                 one row per iteration: every loss term, it/s
//   validation.csv          one row per validation: loss and 5-frame snippet ATE on held-out
//                           shots next to the mean-odometry baseline
//   checkpoints/last.pt     written every --checkpoint-every iterations, at the end and on
//                           SIGINT/SIGTERM (atomically; --resume continues from it)
//   checkpoints/best.pt     the checkpoint of the best validation snippet ATE (or loss)

#include "model/options.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::model {

struct ValidationRecord {
  int64_t iteration = 0;
  double loss = 0.0;  // the objective without augmentation, no DHEM/inertia change
  double ate = 0.0;   // mean 5-frame (window) snippet ATE; NaN without ground truth
  double ate_std = 0.0;
  double baseline_ate = 0.0;  // the mean-odometry prediction on the same windows
  size_t windows = 0;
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
  std::string best_checkpoint;  // empty when no validation ran
};

// Trains as `options` says. Throws InputError for bad input (store, run folder, checkpoint)
// and when the loss becomes NaN or infinite (the message names the iteration and the last
// good checkpoint, which is kept).
TrainSummary RunTrain(const TrainOptions& options);

}  // namespace idvo::model
