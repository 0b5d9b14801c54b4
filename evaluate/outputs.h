#pragma once

// Writing an evaluation's files, for the CLI and for any program that links idvo::evaluate: the
// same files `idvo evaluate pose|batch` write, with the same rules: an existing output is
// refused before any work unless `force`, every file appears whole (written to a temporary
// sibling, then renamed), and the JSON names the CSV folder relative to itself.

#include "common/file_io.h"
#include "evaluate/batch.h"
#include "evaluate/pose_evaluation.h"

#include <map>
#include <string>
#include <vector>

namespace idvo::evaluate {

// Where `idvo evaluate pose` writes besides the Markdown table on stdout; empty: not written.
struct PoseOutputPaths {
  std::string json;     // --json FILE (schemas/pose_metrics.schema.json)
  std::string csv_dir;  // --csv-dir DIR: per-frame and per-segment CSV files
  bool force = false;   // replace existing outputs
};

// The files of one pose evaluation, rendered (nothing written yet).
struct PoseFiles {
  std::string markdown;                    // the tables printed on stdout
  std::string json;                        // refers to the CSV folder relative to itself
  std::map<std::string, std::string> csv;  // file name in the CSV folder -> content
};

// Throws InputError for an output that exists (unless `force`) or a file path that is a folder.
// Call before evaluating, so a run that would fail at the end fails at the start.
void CheckPoseOutputs(const PoseOutputPaths& paths);
// The CSV files are rendered when `with_csv` (they are most of the work for a long sequence):
// for --csv-dir, and for a report, which plots them.
PoseFiles RenderPoseFiles(const PoseReport& report, const PoseOutputPaths& paths,
                          bool with_csv = true);
// The CSV folder and the JSON, written to their temporaries and added to `out`, which moves
// them into place with the command's other outputs (a failure writing any leaves none).
void StagePoseFiles(const PoseFiles& files, const PoseOutputPaths& paths, OutputSet* out);
// StagePoseFiles on their own; logs each one written.
void WritePoseFiles(const PoseFiles& files, const PoseOutputPaths& paths);

// Where `idvo evaluate batch` writes besides the Markdown on stdout; empty: not written.
struct BatchOutputPaths {
  std::string markdown, csv, json, latex;
  std::vector<std::string> latex_metrics = {"snippet_ate", "t_rel_pct", "r_rel_deg_per_100m"};
  bool force = false;
};

void CheckBatchOutputs(const BatchOutputPaths& paths);
// BatchMarkdown, BatchCsv, BatchJson and BatchLatex, each to its path, added to `out`.
void StageBatchFiles(const BatchResult& result, const BatchOutputPaths& paths, OutputSet* out);
// StageBatchFiles on their own.
void WriteBatchFiles(const BatchResult& result, const BatchOutputPaths& paths);

}  // namespace idvo::evaluate
