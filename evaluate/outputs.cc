#include "evaluate/outputs.h"

#include "common/file_io.h"
#include "common/log.h"
#include "evaluate/pose_report.h"

#include <initializer_list>

namespace idvo::evaluate {

void CheckPoseOutputs(const PoseOutputPaths& paths) {
  if (!paths.json.empty()) CheckFileOutputPath(paths.json, paths.force);
  if (!paths.csv_dir.empty()) CheckOutputPath(paths.csv_dir, paths.force);
}

PoseFiles RenderPoseFiles(const PoseReport& report, const PoseOutputPaths& paths) {
  PoseFiles files;
  files.markdown = PoseReportMarkdown(report);
  files.csv = PoseReportCsv(report);
  files.json = PoseReportJson(report, PathRelativeToFile(paths.csv_dir, paths.json));
  return files;
}

void WritePoseFiles(const PoseFiles& files, const PoseOutputPaths& paths) {
  if (!paths.csv_dir.empty()) {
    StagedDirectory csv(paths.csv_dir, paths.force);
    for (const auto& [name, content] : files.csv) csv.Write(name, content);
    csv.Commit();
    LogInfo("wrote " + paths.csv_dir);
  }
  if (!paths.json.empty()) {
    WriteFileAtomic(paths.json, files.json, ReplaceIf(paths.force));
    LogInfo("wrote " + paths.json);
  }
}

void CheckBatchOutputs(const BatchOutputPaths& paths) {
  for (const std::string* path : {&paths.markdown, &paths.csv, &paths.json, &paths.latex}) {
    if (!path->empty()) CheckFileOutputPath(*path, paths.force);
  }
}

void WriteBatchFiles(const BatchResult& result, const BatchOutputPaths& paths) {
  // Rendered first: a bad --latex-metrics leaves nothing written.
  const std::string latex =
      paths.latex.empty() ? std::string() : BatchLatex(result, paths.latex_metrics);
  if (!paths.markdown.empty())
    WriteFileAtomic(paths.markdown, BatchMarkdown(result), ReplaceIf(paths.force));
  if (!paths.csv.empty()) WriteFileAtomic(paths.csv, BatchCsv(result), ReplaceIf(paths.force));
  if (!paths.json.empty()) WriteFileAtomic(paths.json, BatchJson(result), ReplaceIf(paths.force));
  if (!paths.latex.empty()) WriteFileAtomic(paths.latex, latex, ReplaceIf(paths.force));
}

}  // namespace idvo::evaluate
