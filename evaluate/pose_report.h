#pragma once

#include "evaluate/pose_evaluation.h"

#include <map>
#include <string>

namespace idvo::evaluate {

// Version of the JSON document `PoseReportJson` writes (schemas/pose_metrics.schema.json).
inline constexpr int kPoseMetricsSchemaVersion = 1;

// The report as Markdown tables (what `idvo evaluate pose` prints on stdout): one table per
// metric family with a row per sequence (and a pooled row), each headed by its protocol.
std::string PoseReportMarkdown(const PoseReport& report);

// The report as a JSON document following schemas/pose_metrics.schema.json (NaN as null).
std::string PoseReportJson(const PoseReport& report);

// Per-frame and per-segment CSV files, by file name: `<seq>_frames.csv` (APE errors and the
// speed, yaw-rate, acceleration and jerk curves), `<seq>_segments.csv` (devkit segments),
// `<seq>_rpe.csv` and `<seq>_snippets.csv`. Undefined values are empty fields.
std::map<std::string, std::string> PoseReportCsv(const PoseReport& report);

}  // namespace idvo::evaluate
