#include "cli/cli.h"
#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/setting_overlay.h"
#include "common/error.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "common/worker_launcher.h"
#include "model/infer.h"
#include "model/options.h"
#include "model/trainer.h"

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>
#include <memory>
#include <ostream>

namespace idvo::cli {

namespace {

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

// `idvo train --nproc-per-node N`: N workers of this command line on this machine, with
// torchrun's variables (a free port on the loopback interface); the first to fail gives the
// exit status.
int LaunchLocalWorkers(const model::TrainOptions& options, std::ostream& out) {
  if (std::getenv("RANK") != nullptr || std::getenv("WORLD_SIZE") != nullptr) {
    throw InputError(
        "--nproc-per-node: this process is already a worker of a launcher (RANK/WORLD_SIZE are "
        "set, as torchrun sets them): give --nproc-per-node or use the launcher, not both");
  }
  std::vector<std::string> args;
  const std::vector<std::string>& given = CurrentArguments();
  for (size_t i = 0; i < given.size(); ++i) {
    if (given[i] == "--nproc-per-node") {
      ++i;  // and its value
      continue;
    }
    if (given[i].rfind("--nproc-per-node=", 0) == 0) continue;
    args.push_back(given[i]);
  }
  const int n = options.nproc_per_node;
  const std::string port = std::to_string(FreeLocalPort());
  std::vector<WorkerCommand> workers(static_cast<size_t>(n));
  for (int rank = 0; rank < n; ++rank) {
    WorkerCommand& w = workers[static_cast<size_t>(rank)];
    w.argv.push_back(ModelBinaryPath());
    w.argv.insert(w.argv.end(), args.begin(), args.end());
    w.environment = {{"RANK", std::to_string(rank)},
                     {"LOCAL_RANK", std::to_string(rank)},
                     {"WORLD_SIZE", std::to_string(n)},
                     {"LOCAL_WORLD_SIZE", std::to_string(n)},
                     {"MASTER_ADDR", "127.0.0.1"},
                     {"MASTER_PORT", port},
                     {"IDVO_LAUNCHED", "1"}};
  }
  LogInfo("starting " + std::to_string(n) + " workers (MASTER_ADDR 127.0.0.1, MASTER_PORT " + port +
          ")");
  const LaunchOutcome outcome = RunWorkers(workers, out, std::cerr, options.dist_timeout_s + 30.0);
  // (Stopped by Ctrl-C, every worker ends with 130 and worker 0 has said where it stopped.)
  const bool stopped = outcome.forwarded_signal != 0 && outcome.exit_status == 130;
  if (outcome.first_failed >= 0 && !stopped)
    std::cerr << "idvo train: " << outcome.failure << ", the first worker to end in failure\n";
  return outcome.exit_status;
}

}  // namespace

void AddTrainCommand(CLI::App* app, const CommandRunnerSlot& select) {
  // Every option flag refines the preset: the preset is applied after parsing, and every flag
  // given (or set in the config file) is copied back over it.
  struct Flags {
    model::TrainOptions options;
    SettingOverlay<model::TrainOptions> overlay;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand(
      "train", "Train iDVO (or the sfmlearner baseline) on an HDF5 store from idvo prepare");
  AddFieldFlags(cmd, &flags->options, &flags->overlay);
  cmd->footer(
      "Defaults shown are the idvo preset's; --preset and --size apply first, then every flag "
      "given (or set in the --config file's [train] section) refines them.");
  cmd->callback([flags, select] {
    select([flags](std::ostream& out) {
      model::TrainOptions options = flags->options;
      options.ApplyPresets();
      flags->overlay.Apply(flags->options, &options);
      if (options.nproc_per_node > 0 && std::getenv("IDVO_LAUNCHED") == nullptr)
        return LaunchLocalWorkers(options, out);
      const model::TrainSummary s = model::RunTrain(options);
      if (s.rank != 0) return s.interrupted ? 130 : 0;  // worker 0 reports
      out << "trained " << s.iterations << " iterations"
          << (s.first_iteration > 0 ? " (resumed at " + std::to_string(s.first_iteration) + ")"
                                    : "")
          << " in " << FormatNumber(s.seconds, 4) << " s, " << FormatNumber(s.iterations_per_s, 3)
          << " it/s; last loss " << FormatNumber(s.last_loss, 4) << "\n";
      if (s.world > 1) {
        out << s.world << " workers, global batch " << s.global_batch << ": "
            << FormatNumber(1000.0 * s.exchange_s_per_step, 4) << " ms per step in all-reduces of "
            << FormatNumber(s.reduced_bytes_per_step / 1e6, 4) << " MB\n";
      }
      PrintValidations(s, out);
      out << "last checkpoint: " << s.last_checkpoint << "\n";
      if (!s.best_checkpoint.empty()) out << "best checkpoint: " << s.best_checkpoint << "\n";
      if (!s.best_depth_checkpoint.empty())
        out << "best depth checkpoint: " << s.best_depth_checkpoint << "\n";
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
  AddFieldFlags(d, depth.get());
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
  AddFieldFlags(p, pose.get());
  p->callback([pose, select] {
    select([pose](std::ostream& out) {
      const model::InferSummary s = model::RunInferPose(*pose);
      out << "wrote " << pose->out.output_dir << ": " << s.outputs.size() << " sequences, "
          << s.items << " frames in " << FormatNumber(s.seconds, 3) << " s\n";
      return 0;
    });
  });

  auto mean = std::make_shared<model::MeanOdometryOptions>();
  CLI::App* m = infer->add_subcommand(
      "mean-odometry", "The \"Mean Odom.\" baseline: every step the training store's mean motion");
  AddFieldFlags(m, mean.get());
  m->callback([mean, select] {
    select([mean](std::ostream& out) {
      const model::InferSummary s = model::RunMeanOdometry(*mean);
      out << "wrote " << mean->out.output_dir << ": " << s.outputs.size() << " sequences, "
          << s.items << " frames\n";
      return 0;
    });
  });
}

}  // namespace idvo::cli
