#pragma once

#include "evaluate/pose_evaluation.h"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace idvo::evaluate {

// N methods x M sequences x K runs (seeds) in one evaluation (`idvo evaluate batch`).
//
// A manifest names the ground truth and every method by a path pattern in which `{seq}` and
// `{run}` are replaced:
//
//   {"ground_truth": "poses/{seq}.txt",          // or {"pattern": ..., "times": ...}
//    "sequences": ["09", "10"],
//    "runs": ["1", "2", "3"],                     // optional: one run, no {run}
//                                                 // (a method without {run} runs once)
//    "preset": "kitti-devkit",                    // optional
//    "methods": [{"name": "ours", "pattern": "out/{run}/{seq}.txt", "format": "kitti"}]}
//
// A method may say how its files are read, as the import flags of `evaluate pose` do:
// "relative" (matrix | euler | axis-angle | quaternion), "euler_order", "degrees",
// "quaternion_order" (xyzw | wxyz), "relative_direction" (i-from-next | next-from-i),
// "time_unit" (auto | s | ms | us | ns), "interpolate", "extrinsic" (12 numbers or
// FILE:KEY, FILE relative to the manifest) and "extrinsic_side"; a method with none of these
// keys is read with the command line's import flags.
//
// Relative paths are relative to the manifest's folder. TOML with the same keys is read by
// the CLI and converted to this JSON form.
struct ManifestMethod {
  std::string name;
  std::string pattern;
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  std::optional<PredictionImport> import;  // its own import keys; none: the run's settings
};

struct Manifest {
  std::string source;         // the manifest file, for messages ("" when built from flags)
  std::string gt_pattern;     // must contain {seq}
  std::string times_pattern;  // optional, with {seq}
  std::vector<std::string> sequences;
  std::vector<std::string> runs;  // empty: a single run and no {run} in the patterns
  std::vector<ManifestMethod> methods;
  std::string preset;  // optional protocol preset

  // Throws InputError naming the source and the offending entry: no methods or sequences,
  // duplicate names, a pattern without {seq}, or {run} without runs.
  void Check() const;
};

// Reads the JSON form; `source` names the file in messages and anchors relative paths.
// Unknown keys are refused (a typo must not silently change what is evaluated).
Manifest ManifestFromJson(const nlohmann::json& doc, const std::string& source);
Manifest ReadManifestJson(const std::string& path);

// The runs of one method: the manifest's, or a single one ("") when its pattern has no {run}
// (a deterministic method beside seeded ones).
std::vector<std::string> MethodRuns(const Manifest& manifest, const ManifestMethod& method);

// `pattern` with {seq} and {run} replaced.
std::string ExpandPattern(const std::string& pattern, const std::string& sequence,
                          const std::string& run);

// The metrics tabulated per (method, sequence) and pooled; all are errors (lower is better).
struct BatchMetric {
  std::string key;    // e.g. "t_rel_pct"
  std::string label;  // e.g. "t_rel (%)"
  std::string latex;  // e.g. "$t_{rel}$ (\%)"
  int decimals = 4;   // for the LaTeX table
};
const std::vector<BatchMetric>& BatchMetrics();

// One metric of one method on one sequence (or "pooled"), over the runs.
struct BatchCell {
  std::string method, sequence, metric;
  std::vector<double> values;  // one per run, NaN where it was not computed
  double mean = 0;             // over the finite values (NaN when none)
  double std = 0;              // sample std (ddof 1) over the finite values; NaN below 2
  size_t runs = 0;             // finite values
};

inline constexpr const char* kPooled = "pooled";

struct BatchResult {
  Manifest manifest;
  PoseEvalOptions options;                       // the settings every evaluation ran with
  std::vector<std::vector<PoseReport>> reports;  // [method][run]
  std::vector<BatchCell> cells;  // method-major, then sequence (pooled last), then metric
  const BatchCell* Find(const std::string& method, const std::string& sequence,
                        const std::string& metric) const;
};

// Mean and sample std (ddof 1) of the finite values.
void SummarizeRuns(BatchCell* cell);

// Evaluates every method on every sequence for every run with `settings` (inputs ignored).
// Missing files are refused before anything is evaluated, naming the method, sequence, run
// and path.
BatchResult RunBatch(const Manifest& manifest, const PoseEvalOptions& settings);

inline constexpr int kPoseBatchSchemaVersion = 1;

// Exports. Each starts with (or contains) the settings record.
std::string BatchMarkdown(const BatchResult& result);
std::string BatchCsv(const BatchResult& result);   // long form: one line per cell
std::string BatchJson(const BatchResult& result);  // schema idvo.pose_batch
// A LaTeX `tabular` (no packages needed): methods as rows, for each sequence and the pooled
// figures the `metrics` (keys of BatchMetrics) as columns, mean $\pm$ std, the best mean of
// each column in bold.
std::string BatchLatex(const BatchResult& result, const std::vector<std::string>& metrics);

}  // namespace idvo::evaluate
