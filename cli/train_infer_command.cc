#include "cli/commands.h"
#include "cli/field_flags.h"
#include "cli/setting_overlay.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "model/infer.h"
#include "model/options.h"
#include "model/trainer.h"

#include <CLI/CLI.hpp>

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
