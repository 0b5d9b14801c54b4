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

PoseFiles RenderPoseFiles(const PoseReport& report, const PoseOutputPaths& paths, bool with_csv) {
  PoseFiles files;
  files.markdown = PoseReportMarkdown(report);
  if (with_csv || !paths.csv_dir.empty()) files.csv = PoseReportCsv(report);
  files.json = PoseReportJson(report, PathRelativeToFile(paths.csv_dir, paths.json));
  return files;
}

void StagePoseFiles(const PoseFiles& files, const PoseOutputPaths& paths, OutputSet* out) {
  if (!paths.csv_dir.empty()) {
    StagedDirectory& csv = out->AddDirectory(paths.csv_dir);
    for (const auto& [name, content] : files.csv) csv.Write(name, content);
  }
  out->AddFile(paths.json, files.json);
}

void WritePoseFiles(const PoseFiles& files, const PoseOutputPaths& paths) {
  OutputSet out(paths.force);
  StagePoseFiles(files, paths, &out);
  out.Commit();
  for (const std::string* path : {&paths.csv_dir, &paths.json})
    if (!path->empty()) LogInfo("wrote " + *path);
}

void CheckBatchOutputs(const BatchOutputPaths& paths) {
  for (const std::string* path : {&paths.markdown, &paths.csv, &paths.json, &paths.latex}) {
    if (!path->empty()) CheckFileOutputPath(*path, paths.force);
  }
}

void StageBatchFiles(const BatchResult& result, const BatchOutputPaths& paths, OutputSet* out) {
  // Rendered first: a bad --latex-metrics leaves nothing written.
  const std::string latex =
      paths.latex.empty() ? std::string() : BatchLatex(result, paths.latex_metrics);
  if (!paths.markdown.empty()) out->AddFile(paths.markdown, BatchMarkdown(result));
  if (!paths.csv.empty()) out->AddFile(paths.csv, BatchCsv(result));
  if (!paths.json.empty()) out->AddFile(paths.json, BatchJson(result));
  out->AddFile(paths.latex, latex);
}

void WriteBatchFiles(const BatchResult& result, const BatchOutputPaths& paths) {
  OutputSet out(paths.force);
  StageBatchFiles(result, paths, &out);
  out.Commit();
}

}  // namespace idvo::evaluate
