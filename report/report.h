#pragma once

// `idvo report`: one self-contained HTML page (no network, no script, every plot inline SVG,
// every image a data URI) for one or several methods side by side, built from the outputs of
// `idvo evaluate pose`, `idvo evaluate depth` and training runs; optionally every plot as a
// PNG for papers.

#include "common/fields.h"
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

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = ReportSettings;
    v(IDVO_FIELD(S, png_scale).Range(0.25, 8.0).Help("PNG pixels per page pixel"));
    v(IDVO_FIELD(S, title).Help("Title of the page"));
    v(IDVO_FIELD(S, depth_images)
          .Range(0, 50)
          .Help("Test images drawn per depth input (lowest, median, highest abs_rel, ...)"));
    v(IDVO_FIELD(S, zoom_s).Flag("--zoom").Above(0.0).Unit("s").Help(
        "Length of the zoomed speed/yaw-rate plots"));
  }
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

  // Every field but the manifest (the CLI reads its file: --manifest).
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = ReportOptions;
    v(IDVO_FIELD(S, pose).Repeated().Help(
        "[NAME=]FILE.json of idvo evaluate pose --json FILE --csv-dir DIR (repeat for several "
        "methods)"));
    v(IDVO_FIELD(S, depth).Repeated().Help(
        "[NAME=]FILE.json of idvo evaluate depth --json FILE [--csv FILE] (repeatable)"));
    v(IDVO_FIELD(S, runs).Flag("--run").Repeated().Help(
        "[NAME=]DIR of idvo train --out DIR: loss curves (repeatable)"));
    v(IDVO_FIELD(S, output).Flag("-o,--out").Required().Help("The HTML page to write"));
    v(IDVO_FIELD(S, png_dir).Help("Also write every plot (and depth panel) as PNG here"));
    v(IDVO_FIELD(S, settings));
    v(IDVO_FIELD(S, force).Help("Overwrite existing outputs"));
  }

  void Check() const;  // throws InputError
};

// Loads and checks every input, then writes the page. Returns the exit status.
int RunReport(const ReportOptions& options, std::ostream& out);

}  // namespace idvo::report
