#pragma once

#include "evaluate/pose_evaluation.h"

#include <iosfwd>
#include <string>

namespace idvo::cli {

// Where `idvo evaluate pose` writes, besides the Markdown table on stdout.
struct PoseOutputs {
  std::string json_path;    // --json FILE (schemas/pose_metrics.schema.json)
  std::string csv_dir;      // --csv-dir DIR: per-frame and per-segment CSV files
  std::string report_path;  // --report FILE.html: the HTML report of this evaluation
  std::string method;       // --method: the method's name in the report
  bool force = false;       // overwrite existing outputs
};

// Evaluates, then writes every output atomically (nothing is written when any input is
// bad). Returns the exit status; throws InputError for bad input.
int RunEvaluatePose(const evaluate::PoseEvalOptions& options, const PoseOutputs& outputs,
                    std::ostream& out);

}  // namespace idvo::cli
