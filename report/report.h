#pragma once

// `idvo report`: one self-contained HTML page (no network, no script, every plot inline SVG,
// every image a data URI) for one or several methods side by side, built from the outputs of
// `idvo evaluate pose`, `idvo evaluate depth` and training runs; optionally every plot as a
// PNG for papers.

#include "evaluate/batch.h"
#include "report/inputs.h"

#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace idvo::report {

struct ReportSettings {
  std::string title = "idvo evaluation report";
  int depth_images = 3;    // test images drawn per depth input (0: none)
  double zoom_s = 20.0;    // s: length of the zoomed speed and yaw-rate plots
  double png_scale = 2.0;  // PNG pixels per SVG pixel (2: 1800 px wide plots)
};

struct ReportInputs {
  std::vector<PoseInput> pose;
  std::vector<DepthInput> depth;
  std::vector<RunInput> runs;
  std::string batch_markdown;  // tables of mean +- std over runs (evaluate::BatchMarkdown)
};

// One pose input per method and run of a batch (named after the method, plus "#run" when
// there are several runs) and the batch's tables.
ReportInputs BatchReportInputs(const evaluate::BatchResult& batch);

struct ReportFiles {
  std::string html;
  std::map<std::string, std::string> png;  // file name -> bytes (only when asked for)
};

// Builds the page (and, with `with_png`, every plot and depth panel as PNG). Throws
// InputError for inconsistent inputs.
ReportFiles BuildReport(const ReportInputs& inputs, const ReportSettings& settings, bool with_png);

// Writes the page atomically and the PNG folder as a whole (nothing half-written); refuses
// existing outputs without `force`.
void WriteReport(const ReportFiles& files, const std::string& html_path, const std::string& png_dir,
                 bool force);

// Everything `idvo report` needs; the CLI binds flags to these fields.
struct ReportOptions {
  std::vector<std::string> pose;   // [NAME=]metrics.json (with its CSV folder)
  std::vector<std::string> depth;  // [NAME=]depth.json
  std::vector<std::string> runs;   // [NAME=]run folder
  // A batch manifest (read by the CLI), evaluated with its preset: its methods and runs.
  std::optional<evaluate::Manifest> manifest;
  std::string output;   // the HTML page
  std::string png_dir;  // also every plot as PNG here
  bool force = false;
  ReportSettings settings;
  void Check() const;  // throws InputError
};

// Loads and checks every input, then writes the page. Returns the exit status.
int RunReport(const ReportOptions& options, std::ostream& out);

}  // namespace idvo::report
