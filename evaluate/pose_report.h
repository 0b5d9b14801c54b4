#pragma once

#include "evaluate/pose_evaluation.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>

namespace idvo::evaluate {

// Version of the JSON document `PoseReportJson` writes (schemas/pose_metrics.schema.json).
// Version 2 added the CSV file names per sequence, `csv_dir`, and the positions of the
// frames CSV.
// Version 3 added the preset, the unaligned figures beside the aligned ones (`ape_unaligned`,
// `rpe_unaligned`, `kitti_unaligned`) and the import settings.
inline constexpr int kPoseMetricsSchemaVersion = 3;

// The report as Markdown tables (what `idvo evaluate pose` prints on stdout): one table per
// metric family with a row per sequence (and a pooled row), each headed by its protocol.
std::string PoseReportMarkdown(const PoseReport& report);

// The report as a JSON document following schemas/pose_metrics.schema.json (NaN as null).
// `csv_dir`, when given, is recorded as where the CSV files of `PoseReportCsv` were written
// (the CLI records it relative to the JSON file's folder, so the pair can be moved together).
std::string PoseReportJson(const PoseReport& report, const std::string& csv_dir = "");
// The same document as a JSON value (what the Python module returns as a dict).
nlohmann::json PoseReportDocument(const PoseReport& report, const std::string& csv_dir = "");
// One metric family of a sequence as the document has it ("snippet_ate" of
// sequences[i]), for a result computed on its own.
nlohmann::json SnippetAteJson(const SnippetAteResult& result);
nlohmann::json KittiResultJson(const KittiResult& result, const KittiOptions& options);

// The `settings` object of that document, as JSON text.
std::string PoseSettingsJsonText(const PoseEvalOptions& options);

// The CSV files written for one sequence; a name is empty when the file is not written.
struct PoseCsvFiles {
  std::string frames, segments, rpe, snippets;
};
PoseCsvFiles PoseCsvFileNames(const SequenceReport& sequence);

// Per-frame and per-segment CSV files, by file name: `<seq>_frames.csv` (APE errors and the
// speed, yaw-rate, acceleration and jerk curves), `<seq>_segments.csv` (devkit segments),
// `<seq>_rpe.csv` and `<seq>_snippets.csv`. The frames file ends with the paired positions:
// ground truth and the prediction aligned as for the APE. Undefined values are empty fields.
std::map<std::string, std::string> PoseReportCsv(const PoseReport& report);

}  // namespace idvo::evaluate
