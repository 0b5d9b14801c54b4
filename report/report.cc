#include "report/report.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "image/image_io.h"
#include "report/depth_images.h"
#include "report/figures.h"
#include "report/raster.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <memory>
#include <ostream>
#include <set>
#include <utility>

namespace idvo::report {

using nlohmann::json;

namespace fs = std::filesystem;

namespace {

// Marks a PNG folder as the report's own, so --force replaces no other folder.
const char* kPngMarker = ".idvo-report";

// `stem`, or `stem_2`, `stem_3`, ... when taken; records the result.
std::string UniqueName(std::set<std::string>* taken, const std::string& stem) {
  std::string name = stem;
  for (int k = 2; taken->count(name); ++k) name = stem + "_" + std::to_string(k);
  taken->insert(name);
  return name;
}

const char* kStyle = R"(
body { font-family: "DejaVu Sans", Arial, Helvetica, sans-serif; margin: 0 auto; max-width: 1280px;
       padding: 0 24px 48px; color: #1a1a1a; background: #ffffff; line-height: 1.4; }
h1 { font-size: 26px; margin: 24px 0 4px; }
h2 { font-size: 21px; border-bottom: 2px solid #cccccc; padding-bottom: 4px; margin-top: 40px; }
h3 { font-size: 17px; margin-top: 28px; }
nav a { margin-right: 16px; }
table { border-collapse: collapse; margin: 8px 0 16px; font-size: 13px; }
th, td { border: 1px solid #d0d0d0; padding: 3px 8px; text-align: right; }
th { background: #f2f2f2; }
td.text, th.text { text-align: left; }
p.protocol { font-size: 13px; color: #333333; margin: 2px 0; }
.grid { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 8px 0 16px; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 12px; color: #444444; max-width: 900px; }
.panels { display: flex; flex-wrap: wrap; gap: 6px; }
.panels img { width: 400px; max-width: 100%; display: block; }
.panels div { font-size: 12px; color: #444444; }
pre { background: #f7f7f7; padding: 8px; font-size: 12px; overflow-x: auto; }
.swatch { display: inline-block; width: 14px; height: 4px; margin-right: 6px; vertical-align: middle; }
)";

std::string Esc(const std::string& s) { return EscapeXml(s); }

std::string Num(const json& v, int digits = 4) {
  if (v.is_null() || !v.is_number()) return "n/a";
  const double d = v.get<double>();
  return std::isfinite(d) ? FormatNumber(d, digits) : "n/a";
}

const json& At(const json& j, std::initializer_list<const char*> path) {
  static const json kNull;
  const json* p = &j;
  for (const char* key : path) {
    if (!p->is_object() || !p->contains(key)) return kNull;
    p = &(*p)[key];
  }
  return *p;
}

struct Table {
  explicit Table(std::vector<std::string> columns, size_t text = 2)
      : header(std::move(columns)), text_columns(text) {}

  std::vector<std::string> header;
  size_t text_columns = 2;
  std::vector<std::vector<std::string>> rows;

  std::string Html() const {
    std::string html = "<table><tr>";
    for (size_t i = 0; i < header.size(); ++i) {
      html +=
          std::string(i < text_columns ? "<th class=\"text\">" : "<th>") + Esc(header[i]) + "</th>";
    }
    html += "</tr>\n";
    for (const auto& row : rows) {
      html += "<tr>";
      for (size_t i = 0; i < row.size(); ++i) {
        html +=
            std::string(i < text_columns ? "<td class=\"text\">" : "<td>") + Esc(row[i]) + "</td>";
      }
      html += "</tr>\n";
    }
    return html + "</table>\n";
  }
};

std::string Swatch(const std::string& color) {
  return "<span class=\"swatch\" style=\"background:" + color + "\"></span>";
}

// One "Protocol" paragraph per distinct protocol, in order of first use, naming the methods
// that used it (always, or only when the methods used several).
std::string ProtocolParagraphs(
    const std::vector<std::pair<std::string, std::string>>& protocol_and_method, bool always_name) {
  std::vector<std::pair<std::string, std::vector<std::string>>> protocols;
  for (const auto& [text, method] : protocol_and_method) {
    // Captured by name: clang before 16 cannot capture a structured binding.
    auto it = std::find_if(protocols.begin(), protocols.end(),
                           [&text = text](const auto& e) { return e.first == text; });
    if (it == protocols.end()) {
      protocols.push_back({text, {method}});
    } else if (std::find(it->second.begin(), it->second.end(), method) == it->second.end()) {
      it->second.push_back(method);
    }
  }
  std::string html;
  for (const auto& [text, names] : protocols) {
    std::string who;
    for (const auto& n : names) who += (who.empty() ? "" : ", ") + n;
    html += "<p class=\"protocol\"><b>Protocol</b>" +
            (always_name || protocols.size() > 1 ? " (" + Esc(who) + ")" : std::string()) + ": " +
            Esc(text) + "</p>\n";
  }
  return html;
}

// Protocol lines of one pose metric family.
std::string ProtocolLines(const std::vector<PoseInput>& inputs,
                          std::initializer_list<const char*> path) {
  std::vector<std::pair<std::string, std::string>> used;
  for (const PoseInput& in : inputs) {
    for (const json& s : in.doc["sequences"]) {
      const json& p = At(s, path);
      if (p.is_string()) used.emplace_back(p.get<std::string>(), in.name);
    }
  }
  return ProtocolParagraphs(used, false);
}

std::string FigureHtml(const Figure& f) {
  return "<figure id=\"fig-" + f.id + "\">\n" + f.svg + "<figcaption>" + Esc(f.caption) +
         "</figcaption></figure>\n";
}

// The metric tables of the pose section, one row per method and sequence (and pooled).
struct PoseTables {
  Table ate{{"method", "sequence", "mean (m)", "std (m)", "windows", "skipped"}};
  // The unaligned figures stand beside the aligned ones ("n/a" where no alignment was chosen).
  Table ape{{"method", "sequence", "alignment", "pairs", "scale", "rmse (m)", "mean", "median",
             "std", "max", "rot rmse (deg)", "rot mean", "rot max", "unaligned rmse (m)",
             "unaligned rot rmse (deg)"},
            3};
  Table rpe{{"method", "sequence", "delta", "pairs", "t rmse (m)", "t mean", "t median", "t max",
             "rot rmse (deg)", "rot mean", "rot max", "unaligned t rmse (m)"},
            3};
  Table kitti{{"method", "sequence", "segments", "t_rel (%)", "r_rel (deg/100 m)", "skipped",
               "unaligned t_rel (%)", "unaligned r_rel (deg/100 m)"}};
  Table smooth{{"method", "sequence", "speed rmse (m/s)", "yaw-rate rmse (deg/s)",
                "roughness gt (m/s)", "roughness pred (m/s)", "ratio", "|a| > a_typ gt (%)",
                "|a| > a_typ pred (%)", "|j| > j_typ gt (%)", "|j| > j_typ pred (%)"}};
  std::string not_applicable;  // <li> lines

  void AddSequence(const PoseInput& in, const json& s) {
    const std::string seq = s["name"].get<std::string>();
    auto pct = [](const json& v) {
      return v.is_null() ? std::string("n/a") : Num(v.get<double>() * 100.0);
    };
    if (s.contains("snippet_ate")) {
      const json& a = s["snippet_ate"];
      ate.rows.push_back({in.name, seq, Num(a["mean"], 5), Num(a["std"], 5),
                          std::to_string(a["windows"].get<size_t>()),
                          std::to_string(a["skipped"].get<size_t>())});
    }
    if (s.contains("ape")) {
      const json& a = s["ape"];
      const json& t = a["translation_m"];
      const json& r = a["rotation_deg"];
      ape.rows.push_back({in.name, seq, a["alignment"].get<std::string>(),
                          std::to_string(t["count"].get<size_t>()), Num(a["scale"], 5),
                          Num(t["rmse"], 5), Num(t["mean"]), Num(t["median"]), Num(t["std"]),
                          Num(t["max"]), Num(r["rmse"]), Num(r["mean"]), Num(r["max"]),
                          Num(At(s, {"ape_unaligned", "translation_m", "rmse"}), 5),
                          Num(At(s, {"ape_unaligned", "rotation_deg", "rmse"}))});
    }
    if (s.contains("rpe")) {
      const json& a = s["rpe"];
      const json& t = a["translation_m"];
      const json& r = a["rotation_deg"];
      rpe.rows.push_back({in.name, seq, Num(a["delta"]) + " " + a["delta_unit"].get<std::string>(),
                          std::to_string(a["pairs"].get<size_t>()), Num(t["rmse"], 5),
                          Num(t["mean"]), Num(t["median"]), Num(t["max"]), Num(r["rmse"]),
                          Num(r["mean"]), Num(r["max"]),
                          Num(At(s, {"rpe_unaligned", "translation_m", "rmse"}), 5)});
    }
    if (s.contains("kitti")) {
      const json& k = s["kitti"];
      kitti.rows.push_back({in.name, seq, std::to_string(k["segments"].get<size_t>()),
                            Num(k["t_rel_pct"], 5), Num(k["r_rel_deg_per_100m"], 5),
                            std::to_string(k["skipped"].get<size_t>()),
                            Num(At(s, {"kitti_unaligned", "t_rel_pct"}), 5),
                            Num(At(s, {"kitti_unaligned", "r_rel_deg_per_100m"}), 5)});
    }
    if (s.contains("smoothness")) {
      const json& m = s["smoothness"];
      smooth.rows.push_back({in.name, seq, Num(m["speed_rmse_mps"]), Num(m["yaw_rate_rmse_dps"]),
                             Num(m["roughness_gt_mps"]), Num(m["roughness_pred_mps"]),
                             Num(m["roughness_ratio"]), pct(m["accel_share_gt"]),
                             pct(m["accel_share_pred"]), pct(m["jerk_share_gt"]),
                             pct(m["jerk_share_pred"])});
    }
    for (const auto& [metric, why] : s["not_applicable"].items()) {
      not_applicable += "<li>" + Esc(in.name) + ", " + Esc(seq) + ": " + Esc(metric) +
                        " not computed (" + Esc(why.get<std::string>()) + ")</li>\n";
    }
  }

  // The pooled rows, for an input of several sequences.
  void AddPooled(const PoseInput& in) {
    const json& pooled = in.doc["pooled"];
    if (pooled.contains("kitti") && in.doc["sequences"].size() > 1) {
      const json& k = pooled["kitti"];
      kitti.rows.push_back({in.name, "all (pooled)", std::to_string(k["segments"].get<size_t>()),
                            Num(k["t_rel_pct"], 5), Num(k["r_rel_deg_per_100m"], 5),
                            std::to_string(k["skipped"].get<size_t>()),
                            Num(At(pooled, {"kitti_unaligned", "t_rel_pct"}), 5),
                            Num(At(pooled, {"kitti_unaligned", "r_rel_deg_per_100m"}), 5)});
    }
    if (pooled.contains("snippet_ate") && in.doc["sequences"].size() > 1) {
      const json& a = pooled["snippet_ate"];
      ate.rows.push_back({in.name, "all", Num(a["mean"], 5), Num(a["std"], 5),
                          std::to_string(a["windows"].get<size_t>()),
                          std::to_string(a["skipped"].get<size_t>())});
    }
  }

  std::string Html(const std::vector<PoseInput>& inputs) const {
    std::string html;
    html += "<h3>Metric tables</h3>\n";
    if (!ate.rows.empty()) {
      html += "<h4>Snippet ATE</h4>\n" + ProtocolLines(inputs, {"snippet_ate", "protocol"}) +
              ate.Html();
    }
    if (!ape.rows.empty()) {
      html += "<h4>APE</h4>\n" + ProtocolLines(inputs, {"ape", "protocol"}) + ape.Html();
    }
    if (!rpe.rows.empty()) {
      html += "<h4>RPE</h4>\n" + ProtocolLines(inputs, {"rpe", "protocol"}) + rpe.Html();
    }
    if (!kitti.rows.empty()) {
      html += "<h4>KITTI odometry t_rel / r_rel</h4>\n" +
              ProtocolLines(inputs, {"kitti", "protocol"}) + kitti.Html();
    }
    if (!smooth.rows.empty()) {
      html += "<h4>Velocity-curve smoothness</h4>\n" +
              ProtocolLines(inputs, {"smoothness", "protocol"}) + smooth.Html();
    }
    if (!not_applicable.empty()) html += "<ul>\n" + not_applicable + "</ul>\n";
    return html;
  }
};

// One row per method and sequence of the headline figures.
std::string PoseSummaryHtml(const std::vector<PoseInput>& inputs) {
  std::string html;
  Table summary{{"method", "sequence", "snippet ATE (m)", "APE rmse (m)", "RPE t rmse (m)",
                 "t_rel (%)", "r_rel (deg/100 m)", "speed rmse (m/s)", "roughness ratio"}};
  for (const PoseInput& in : inputs) {
    for (const json& s : in.doc["sequences"]) {
      const json& ate = At(s, {"snippet_ate", "mean"});
      summary.rows.push_back(
          {in.name, s["name"].get<std::string>(),
           ate.is_null() ? "n/a" : Num(ate) + " ± " + Num(At(s, {"snippet_ate", "std"})),
           Num(At(s, {"ape", "translation_m", "rmse"})),
           Num(At(s, {"rpe", "translation_m", "rmse"})), Num(At(s, {"kitti", "t_rel_pct"})),
           Num(At(s, {"kitti", "r_rel_deg_per_100m"})),
           Num(At(s, {"smoothness", "speed_rmse_mps"})),
           Num(At(s, {"smoothness", "roughness_ratio"}))});
    }
  }
  html += "<h3>Summary</h3>\n" + summary.Html();
  html +=
      "<p class=\"protocol\">Each figure's protocol is named in its table below; the "
      "settings of every method are at the end of this section.</p>\n";
  return html;
}

// The figures, the small ones in a grid.
std::string PoseFiguresHtml(const std::vector<Figure>& figures) {
  std::string html;
  html += "<h3>Trajectories and motion</h3>\n";
  bool grid_open = false;
  for (const Figure& f : figures) {
    const bool small = f.plot.width < 600;
    if (small && !grid_open) {
      html += "<div class=\"grid\">\n";
      grid_open = true;
    } else if (!small && grid_open) {
      html += "</div>\n";
      grid_open = false;
    }
    html += FigureHtml(f);
  }
  if (grid_open) html += "</div>\n";
  return html;
}

// Every method's settings record and inputs, folded.
std::string PoseSettingsHtml(const std::vector<PoseInput>& inputs) {
  std::string html;
  html += "<h3>Settings</h3>\n";
  for (const PoseInput& in : inputs) {
    json record = {{"tool", in.doc["tool"]}, {"settings", in.doc["settings"]}};
    json files = json::array();
    for (const json& s : in.doc["sequences"]) {
      files.push_back({{"sequence", s["name"]},
                       {"ground_truth", s["ground_truth"]},
                       {"prediction", s["prediction"]},
                       {"matching", s["matching"]},
                       {"time_steps", s["time_steps"]}});
    }
    record["inputs"] = files;
    html += "<details><summary>" + Esc(in.name) + " (" + Esc(in.source) + ")</summary><pre>" +
            Esc(DumpJson(record, 2)) + "</pre></details>\n";
  }
  return html;
}

std::string PoseSection(const std::vector<PoseInput>& inputs, const std::vector<Figure>& figures) {
  std::string html = "<section id=\"pose\"><h2>Pose</h2>\n";
  html += "<p>Methods: ";
  for (size_t m = 0; m < inputs.size(); ++m) {
    html += (m ? ", " : "") + Swatch(MethodColor(m)) + "<b>" + Esc(inputs[m].name) + "</b> (" +
            Esc(inputs[m].source) + ")";
  }
  html += ".</p>\n";
  html += PoseSummaryHtml(inputs);
  html += PoseFiguresHtml(figures);
  PoseTables tables;
  for (const PoseInput& in : inputs) {
    for (const json& s : in.doc["sequences"]) tables.AddSequence(in, s);
    tables.AddPooled(in);
  }
  html += tables.Html(inputs);
  html += PoseSettingsHtml(inputs);
  return html + "</section>\n";
}

std::string DepthSection(const std::vector<DepthInput>& inputs, const std::vector<Figure>& figures,
                         const std::vector<DepthSample>& samples) {
  std::string html = "<section id=\"depth\"><h2>Depth</h2>\n";
  Table table{{"method", "abs_rel", "sq_rel", "rmse (m)", "rmse_log", "a1", "a2", "a3", "scored",
               "listed", "scale median", "scale std/median"},
              1};
  for (const DepthInput& in : inputs) {
    const json& m = in.doc["metrics"];
    table.rows.push_back({in.name, Num(m["abs_rel"]), Num(m["sq_rel"]), Num(m["rmse"]),
                          Num(m["rmse_log"]), Num(m["a1"]), Num(m["a2"]), Num(m["a3"]),
                          std::to_string(in.doc["images"]["scored"].get<size_t>()),
                          std::to_string(in.doc["images"]["listed"].get<size_t>()),
                          Num(in.doc["scale"]["median"]), Num(in.doc["scale"]["std_ratio"])});
  }
  std::vector<std::pair<std::string, std::string>> used;
  for (const DepthInput& in : inputs)
    used.emplace_back(in.doc["protocol"].get<std::string>(), in.name);
  html += ProtocolParagraphs(used, true);
  html += table.Html();
  for (const Figure& f : figures) html += FigureHtml(f);
  if (!samples.empty()) {
    html +=
        "<h3>Test images</h3>\n<p class=\"protocol\">Left: the camera image with the "
        "ground-truth points (inverse depth, near is bright, the same colour scale in both "
        "panels). Middle: the prediction, scaled "
        "as the evaluation scaled it. Right: |d - d*| / d* at the points inside the evaluation "
        "crop (white frame), from 0 (blue) to 0.3 and above (red).</p>\n";
  }
  for (const DepthSample& s : samples) {
    html += "<h4>" + Esc(s.method) + ": " + Esc(s.image) + "</h4>\n<p class=\"protocol\">" +
            Esc(s.why) + "; abs_rel " + FormatNumber(s.abs_rel, 4) + ", scale " +
            FormatNumber(s.scale, 4) + ", " + std::to_string(s.points) +
            " ground-truth points</p>\n<div class=\"panels\">\n";
    for (const DepthPanel& p : s.panels) {
      html += "<div><img alt=\"" + Esc(p.title) + "\" src=\"data:image/jpeg;base64," +
              Base64(image::EncodeJpeg(p.image, 88)) + "\">" + Esc(p.title) + "</div>\n";
    }
    html += "</div>\n";
  }
  return html + "</section>\n";
}

std::string RunSection(const std::vector<RunInput>& runs, const std::vector<Figure>& figures) {
  std::string html = "<section id=\"training\"><h2>Training</h2>\n<p>Runs: ";
  for (size_t r = 0; r < runs.size(); ++r) {
    const size_t rows = runs[r].log.rows();
    html += (r ? ", " : "") + Swatch(MethodColor(r)) + "<b>" + Esc(runs[r].name) + "</b> (" +
            Esc(runs[r].dir) + ", " + std::to_string(rows) + " logged iterations)";
  }
  html += ".</p>\n<div class=\"grid\">\n";
  for (const Figure& f : figures) {
    if (f.plot.width < 600) html += FigureHtml(f);
  }
  html += "</div>\n";
  for (const Figure& f : figures) {
    if (f.plot.width >= 600) html += FigureHtml(f);
  }
  return html + "</section>\n";
}

}  // namespace

// The batch's Markdown (headings, list items, pipe tables) as HTML: the same text as the
// terminal shows, so the two cannot disagree.
std::string BatchSection(const std::string& markdown) {
  std::string html = "<section id=\"runs\"><h2>Methods and runs</h2>\n";
  bool in_list = false;
  bool in_table = false;
  size_t row = 0;
  const auto close = [&] {
    if (in_list) html += "</ul>\n";
    if (in_table) html += "</table>\n";
    in_list = in_table = false;
  };
  const auto inline_text = [](std::string text) {
    // `code` and **bold**, escaped.
    std::string out;
    bool code = false, bold = false;
    for (size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '`') {
        out += code ? "</code>" : "<code>";
        code = !code;
      } else if (!code && text.compare(i, 2, "**") == 0) {
        out += bold ? "</b>" : "<b>";
        bold = !bold;
        ++i;
      } else {
        out += Esc(std::string(1, text[i]));
      }
    }
    return out;
  };
  size_t start = 0;
  while (start < markdown.size()) {
    size_t end = markdown.find('\n', start);
    if (end == std::string::npos) end = markdown.size();
    const std::string line = markdown.substr(start, end - start);
    start = end + 1;
    if (line.rfind("# ", 0) == 0) {
      close();
      html += "<p><b>" + inline_text(line.substr(2)) + "</b></p>\n";
    } else if (line.rfind("## ", 0) == 0) {
      close();
      html += "<h3>" + inline_text(line.substr(3)) + "</h3>\n";
    } else if (line.rfind("- ", 0) == 0) {
      if (!in_list) {
        close();
        html += "<ul>\n";
        in_list = true;
      }
      html += "<li>" + inline_text(line.substr(2)) + "</li>\n";
    } else if (line.rfind("|", 0) == 0) {
      if (!in_table) {
        close();
        html += "<table>\n";
        in_table = true;
        row = 0;
      }
      ++row;
      if (row == 2) continue;  // the |---| line
      std::vector<std::string> cells;
      size_t p = 1;
      while (p < line.size()) {
        const size_t q = line.find('|', p);
        if (q == std::string::npos) break;
        std::string cell = line.substr(p, q - p);
        while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
        while (!cell.empty() && cell.back() == ' ') cell.pop_back();
        cells.push_back(cell);
        p = q + 1;
      }
      html += "<tr>";
      for (size_t c = 0; c < cells.size(); ++c) {
        const std::string tag = row == 1 ? "th" : "td";
        html += "<" + tag + (c == 0 ? " class=\"text\"" : "") + ">" + inline_text(cells[c]) + "</" +
                tag + ">";
      }
      html += "</tr>\n";
    } else if (!line.empty()) {
      close();
      html += "<p>" + inline_text(line) + "</p>\n";
    }
  }
  close();
  return html + "</section>\n";
}

ReportFiles BuildReport(const ReportInputs& inputs, const ReportSettings& settings, bool with_png) {
  CheckConsistent(inputs.pose, inputs.depth, inputs.runs);
  if (inputs.pose.empty() && inputs.depth.empty() && inputs.runs.empty()) {
    throw InputError("nothing to report: give --pose, --depth or --run");
  }
  std::vector<Figure> pose_figures = PoseFigures(inputs.pose, settings.zoom_s);
  std::vector<Figure> depth_figures = DepthFigures(inputs.depth);
  std::vector<DepthSample> samples;
  const auto chosen = ChooseDepthSamples(inputs.depth, settings.depth_images);
  for (const DepthInput& d : inputs.depth) {
    for (DepthSample& s : DrawDepthSamples(d, chosen)) samples.push_back(std::move(s));
  }
  std::vector<Figure> run_figures = RunFigures(inputs.runs);
  // Ids are unique on the page (sequence names "a b" and "a_b" map to one id part), and so
  // are the PNG files named after them.
  std::set<std::string> ids;
  for (auto* group : {&pose_figures, &depth_figures, &run_figures}) {
    for (Figure& f : *group) {
      f.id = UniqueName(&ids, f.id);
      f.svg = RenderSvg(f.plot);
    }
  }
  // Image by image, each method under it.
  std::stable_sort(samples.begin(), samples.end(), [&](const DepthSample& a, const DepthSample& b) {
    auto rank = [&](size_t index) {
      for (size_t k = 0; k < chosen.size(); ++k) {
        if (chosen[k].first == index) return k;
      }
      return chosen.size();
    };
    return rank(a.index) < rank(b.index);
  });

  ReportFiles files;
  std::string& html = files.html;
  html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         Esc(settings.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + Esc(settings.title) + "</h1>\n<p>Written by idvo " + std::string(kVersion) +
          " from " + std::to_string(inputs.pose.size()) + " pose, " +
          std::to_string(inputs.depth.size()) + " depth and " + std::to_string(inputs.runs.size()) +
          " training inputs. The page is self-contained: it needs no network.</p>\n<nav>";
  if (!inputs.batch_markdown.empty()) html += "<a href=\"#runs\">Runs</a>";
  if (!inputs.pose.empty()) html += "<a href=\"#pose\">Pose</a>";
  if (!inputs.depth.empty()) html += "<a href=\"#depth\">Depth</a>";
  if (!inputs.runs.empty()) html += "<a href=\"#training\">Training</a>";
  html += "</nav>\n";
  if (!inputs.batch_markdown.empty()) html += BatchSection(inputs.batch_markdown);
  if (!inputs.pose.empty()) html += PoseSection(inputs.pose, pose_figures);
  if (!inputs.depth.empty()) html += DepthSection(inputs.depth, depth_figures, samples);
  if (!inputs.runs.empty()) html += RunSection(inputs.runs, run_figures);
  html += "</body>\n</html>\n";

  if (with_png) {
    for (const auto* group : {&pose_figures, &depth_figures, &run_figures}) {
      for (const Figure& f : *group) {
        files.png[f.id + ".png"] = SvgToPng(f.svg, settings.png_scale);
      }
    }
    const char* kPanelNames[] = {"points", "prediction", "error"};
    for (const DepthSample& s : samples) {
      for (size_t p = 0; p < s.panels.size() && p < 3; ++p) {
        std::string stem =
            "depth_" + s.method + "_" + std::to_string(s.index) + "_" + kPanelNames[p];
        for (char& c : stem) {
          if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') c = '_';
        }
        files.png[UniqueName(&ids, stem) + ".png"] = image::EncodePng(s.panels[p].image, 6);
      }
    }
  }
  return files;
}

void WriteReport(const ReportFiles& files, const std::string& html_path, const std::string& png_dir,
                 bool force) {
  // The PNG folder first (it replaces an old one as a whole), then the page.
  if (!png_dir.empty()) {
    StagedDirectory pngs(png_dir, force);
    for (const auto& [name, bytes] : files.png) pngs.Write(name, bytes);
    pngs.Write(kPngMarker, "written by idvo report; --force may replace this folder\n");
    pngs.Commit();
  }
  if (!html_path.empty()) WriteFileAtomic(html_path, files.html, ReplaceIf(force));
}

ReportInputs BatchReportInputs(const evaluate::BatchResult& batch) {
  ReportInputs inputs;
  const evaluate::Manifest& m = batch.manifest;
  for (size_t mi = 0; mi < m.methods.size(); ++mi) {
    for (size_t ri = 0; ri < batch.reports[mi].size(); ++ri) {
      const evaluate::PoseReport& report = batch.reports[mi][ri];
      const std::string run = evaluate::MethodRuns(m, m.methods[mi])[ri];
      const std::string name = m.methods[mi].name + (run.empty() ? std::string() : "#" + run);
      inputs.pose.push_back(PoseInputFromMemory(name, evaluate::PoseReportJson(report),
                                                evaluate::PoseReportCsv(report),
                                                "idvo evaluate batch"));
    }
  }
  inputs.batch_markdown = evaluate::BatchMarkdown(batch);
  return inputs;
}

void ReportOptions::Check() const {
  CheckFields(*this);  // --out given, the ranges
  if (!png_dir.empty()) {
    const fs::path page = fs::absolute(output).lexically_normal();
    const fs::path dir = fs::absolute(png_dir).lexically_normal();
    const fs::path rel = page.lexically_relative(dir);
    if (page == dir || (!rel.empty() && *rel.begin() != "..")) {
      throw InputError(output, 0,
                       "is inside --png-dir " + png_dir +
                           ", which is replaced as a whole; write the page elsewhere");
    }
  }
  if (pose.empty() && depth.empty() && runs.empty() && !manifest) {
    throw InputError(
        "nothing to report: give --pose FILE.json, --depth FILE.json, --run DIR or --manifest");
  }
}

int RunReport(const ReportOptions& options, std::ostream& out) {
  options.Check();
  CheckFileOutputPath(options.output, options.force);
  if (!options.png_dir.empty()) {
    CheckOutputPath(options.png_dir, options.force);
    // --force replaces the folder as a whole: only one this command wrote.
    std::error_code ec;
    if (fs::exists(options.png_dir, ec) &&
        (!fs::is_directory(options.png_dir, ec) ||
         !fs::exists(fs::path(options.png_dir) / kPngMarker, ec))) {
      throw InputError(options.png_dir, 0,
                       "exists and was not written by idvo report; refusing to replace it "
                       "(choose another --png-dir)");
    }
  }
  ReportInputs inputs;
  if (options.manifest) {
    evaluate::PoseEvalOptions settings;
    if (!options.manifest->preset.empty())
      evaluate::ApplyPosePreset(options.manifest->preset, &settings);
    inputs = BatchReportInputs(evaluate::RunBatch(*options.manifest, settings));
  }
  for (const auto& spec : options.pose) inputs.pose.push_back(LoadPoseInput(spec));
  for (const auto& spec : options.depth) inputs.depth.push_back(LoadDepthInput(spec));
  for (const auto& spec : options.runs) inputs.runs.push_back(LoadRunInput(spec));
  const ReportFiles files = BuildReport(inputs, options.settings, !options.png_dir.empty());
  WriteReport(files, options.output, options.png_dir, options.force);
  out << "wrote " << options.output << " (" << files.html.size() / 1024 << " KiB)";
  if (!options.png_dir.empty()) {
    out << " and " << files.png.size() << " PNG files in " << options.png_dir;
  }
  out << "\n";
  return 0;
}

}  // namespace idvo::report
