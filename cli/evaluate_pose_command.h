#pragma once

#include "evaluate/outputs.h"
#include "evaluate/pose_evaluation.h"

#include <iosfwd>
#include <string>

namespace idvo::cli {

// Where `idvo evaluate pose` writes, besides the Markdown table on stdout.
struct PoseOutputs {
  evaluate::PoseOutputPaths files;  // --json, --csv-dir, --force (evaluate/outputs.h)
  std::string report_path;          // --report FILE.html: the HTML report of this evaluation
  std::string method;               // --method: the method's name in the report
};

// Evaluates, then writes every output atomically (nothing is written when any input is
// bad). Returns the exit status; throws InputError for bad input.
int RunEvaluatePose(const evaluate::PoseEvalOptions& options, const PoseOutputs& outputs,
                    std::ostream& out);

}  // namespace idvo::cli
