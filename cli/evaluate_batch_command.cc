#include "cli/commands.h"
#include "cli/data_hooks.h"
#include "cli/leakage_flags.h"
#include "cli/manifest_file.h"
#include "cli/pose_flags.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "evaluate/batch.h"
#include "evaluate/outputs.h"
#include "evaluate/trajectory_io.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <ostream>

namespace idvo::cli {

namespace {

struct BatchFlags {
  std::string manifest, gt, times;
  std::vector<std::string> sequences, runs, methods;
  evaluate::BatchOutputPaths files;  // --markdown, --csv, --json, --latex, --force
  std::string report;
};

// The manifest, refined by the flags: --gt, --times, --sequences and --runs replace its
// entries, each --method NAME=PATTERN adds a method.
evaluate::Manifest BuildManifest(const BatchFlags& b, evaluate::TrajectoryFormat format) {
  evaluate::Manifest m;
  if (!b.manifest.empty()) m = ReadManifestFile(b.manifest);
  if (!b.gt.empty()) m.gt_pattern = b.gt;
  if (!b.times.empty()) m.times_pattern = b.times;
  if (!b.sequences.empty()) m.sequences = b.sequences;
  if (!b.runs.empty()) m.runs = b.runs;
  for (const std::string& spec : b.methods) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      throw InputError(
          "--method: expected NAME=PATTERN (with {seq}, and {run} for runs), found \"" + spec +
          "\"");
    }
    m.methods.push_back({spec.substr(0, eq), spec.substr(eq + 1), format, std::nullopt});
  }
  m.Check();
  return m;
}

}  // namespace

void AddEvaluateBatchCommand(CLI::App* evaluate, const CommandRunnerSlot& select) {
  auto flags = std::make_shared<PoseFlags>();
  auto batch = std::make_shared<BatchFlags>();
  CLI::App* cmd = evaluate->add_subcommand(
      "batch",
      "Evaluate N methods x M sequences x K runs (seeds) from a manifest or flags: tables of "
      "mean +- std over runs, pooled devkit figures; Markdown, CSV, JSON, LaTeX and HTML");
  const char* kInputs = "Inputs";
  cmd->add_option("--manifest", batch->manifest,
                  "Manifest (.json or .toml): ground_truth, sequences, runs, methods [{name, "
                  "pattern, format}], preset; paths relative to its folder")
      ->group(kInputs);
  cmd->add_option("--gt", batch->gt, "Ground-truth pattern with {seq}, e.g. poses/{seq}.txt")
      ->group(kInputs);
  cmd->add_option("--times", batch->times, "times.txt pattern with {seq} (optional)")
      ->group(kInputs);
  cmd->add_option("--sequences", batch->sequences, "Sequences, e.g. 09,10")
      ->delimiter(',')
      ->group(kInputs);
  cmd->add_option("--runs", batch->runs, "Runs (seeds) replacing {run}, e.g. 1,2,3")
      ->delimiter(',')
      ->group(kInputs);
  cmd->add_option("--method", batch->methods,
                  "NAME=PATTERN of one method's predictions, {seq} and {run} replaced "
                  "(repeatable)")
      ->group(kInputs);
  AddPoseFlags(cmd, flags.get(), PoseInputFlags::kFormatDt);

  const char* kOutputs = "Outputs (the Markdown tables are also printed)";
  cmd->add_option("--markdown", batch->files.markdown, "Write the Markdown tables")
      ->group(kOutputs);
  cmd->add_option("--csv", batch->files.csv,
                  "Write one line per method, sequence and metric: mean, std and every run")
      ->group(kOutputs);
  cmd->add_option("--json", batch->files.json, "Write the cells as JSON (schema idvo.pose_batch)")
      ->group(kOutputs);
  cmd->add_option("--latex", batch->files.latex,
                  "Write a LaTeX tabular: methods x (sequences x metrics), mean $\\pm$ std, best "
                  "in bold")
      ->group(kOutputs);
  cmd->add_option("--latex-metrics", batch->files.latex_metrics,
                  "Metrics of the LaTeX table: snippet_ate, ape_rmse_m, rpe_t_rmse_m, "
                  "rpe_r_rmse_deg, t_rel_pct, r_rel_deg_per_100m")
      ->delimiter(',')
      ->capture_default_str()
      ->group(kOutputs);
  cmd->add_option("--report", batch->report,
                  "Write the HTML report: every method and run side by side, and the tables")
      ->group(kOutputs);
  cmd->add_flag("--force", batch->files.force, "Overwrite existing outputs")->group(kOutputs);

  auto leakage = std::make_shared<LeakageFlags>();
  AddLeakageFlags(cmd, leakage.get());

  cmd->callback([flags, batch, leakage, select] {
    select([flags, batch, leakage](std::ostream& out) {
      const evaluate::Manifest manifest = BuildManifest(*batch, flags->options.pred_format);
      PoseFlags effective = *flags;
      if (effective.preset.empty()) effective.preset = manifest.preset;
      if (!flags->preset.empty() && !manifest.preset.empty() && flags->preset != manifest.preset) {
        LogWarning("--preset " + flags->preset + " replaces the manifest's preset " +
                   manifest.preset);
      }
      evaluate::PoseEvalOptions options = effective.Effective();
      if (LeakageGuardGiven(*leakage)) {  // reads a store: idvo-data's
        options.leakage = DataHooksOrHandOver().odometry_leakage(*leakage, manifest.sequences);
      }
      // The report needs librsvg: idvo-data's (handed over before any work).
      const DataHooks* hooks = batch->report.empty() ? nullptr : &DataHooksOrHandOver();
      const evaluate::BatchOutputPaths& paths = batch->files;
      evaluate::CheckBatchOutputs(paths);
      if (!batch->report.empty()) CheckFileOutputPath(batch->report, batch->files.force);
      const evaluate::BatchResult result = evaluate::RunBatch(manifest, options);
      const std::string markdown = evaluate::BatchMarkdown(result);
      std::string html;
      if (hooks != nullptr) html = hooks->batch_report_html(result, manifest);
      OutputSet written(paths.force);
      evaluate::StageBatchFiles(result, paths, &written);
      written.AddFile(batch->report, html);
      written.Commit();
      out << markdown;
      return 0;
    });
  });
}

}  // namespace idvo::cli
