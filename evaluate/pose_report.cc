#include "evaluate/pose_report.h"

#include "common/json_schema.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/pose_presets.h"
#include "evaluate/trajectory_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace idvo::evaluate {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json StatsJson(const ErrorStats& s) {
  return {{"count", s.count},           {"rmse", Number(s.rmse)}, {"mean", Number(s.mean)},
          {"median", Number(s.median)}, {"std", Number(s.std)},   {"min", Number(s.min)},
          {"max", Number(s.max)},       {"sse", Number(s.sse)}};
}

json SnippetJson(const SnippetAteResult& r) {
  return {{"protocol", SnippetAteProtocol(r)},
          {"window", r.window},
          {"source", EnumName(r.source)},
          {"mean", Number(r.mean)},
          {"std", Number(r.std)},
          {"windows", r.windows.size()},
          {"skipped", r.skipped}};
}

json KittiJson(const KittiResult& r, const KittiOptions& options) {
  json by_length = json::array();
  for (const KittiBin& b : r.by_length) {
    by_length.push_back({{"length_m", b.key},
                         {"segments", b.segments},
                         {"t_rel_pct", Number(b.t_rel_pct)},
                         {"r_rel_deg_per_100m", Number(b.r_rel_deg_per_100m)}});
  }
  json by_speed = json::array();
  for (const KittiBin& b : r.by_speed) {
    by_speed.push_back({{"speed_mps", b.key},
                        {"speed_kmh", b.key * 3.6},
                        {"segments", b.segments},
                        {"t_rel_pct", Number(b.t_rel_pct)},
                        {"r_rel_deg_per_100m", Number(b.r_rel_deg_per_100m)}});
  }
  return {{"protocol", KittiProtocol(options)},
          {"t_rel_pct", Number(r.t_rel_pct)},
          {"r_rel_deg_per_100m", Number(r.r_rel_deg_per_100m)},
          {"segments", r.segments.size()},
          {"skipped", r.skipped},
          {"by_length", by_length},
          {"by_speed", by_speed}};
}

json InputJson(const InputInfo& in) {
  json out = {{"path", in.path}, {"format", EnumName(in.format)}, {"poses", in.poses}};
  if (!in.fingerprint.empty()) out["fnv1a64"] = in.fingerprint;
  return out;
}

json ApeJson(const ApeResult& ape) {
  const Similarity& t = ape.transform;
  json rotation = json::array();
  for (int r = 0; r < 3; ++r) {
    rotation.push_back({t.rotation(r, 0), t.rotation(r, 1), t.rotation(r, 2)});
  }
  return {{"protocol", ApeProtocol(ape)},
          {"alignment", EnumName(ape.alignment)},
          {"scale", t.scale},
          {"rotation", rotation},
          {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}},
          {"translation_m", StatsJson(ape.translation_stats)},
          {"rotation_deg", StatsJson(ape.rotation_stats)}};
}

json RpeJson(const RpeResult& rpe) {
  return {{"protocol", RpeProtocol(rpe)},
          {"delta", rpe.options.delta},
          {"delta_unit", EnumName(rpe.options.unit)},
          {"pairs", rpe.pairs.size()},
          {"translation_m", StatsJson(rpe.translation_stats)},
          {"rotation_deg", StatsJson(rpe.rotation_stats)}};
}

KittiOptions Unaligned(KittiOptions options) {
  options.aligned = false;
  return options;
}

json SequenceJson(const SequenceReport& s, const PoseEvalOptions& options) {
  json out = {{"name", s.name},
              {"ground_truth", InputJson(s.gt)},
              {"prediction", InputJson(s.pred)},
              {"matching", {{"method", s.matching}, {"pairs", s.pair_frame_ids.size()}}},
              {"time_steps", {{"source", EnumName(s.times.source)}}}};
  if (!s.times.path.empty()) out["time_steps"]["path"] = s.times.path;
  if (s.times.source == TimeStepSource::kFixedPeriod)
    out["time_steps"]["period_s"] = s.times.period_s;
  if (s.snippet_ate) out["snippet_ate"] = SnippetJson(*s.snippet_ate);
  if (s.ape) out["ape"] = ApeJson(*s.ape);
  if (s.ape_unaligned) out["ape_unaligned"] = ApeJson(*s.ape_unaligned);
  if (s.rpe) out["rpe"] = RpeJson(*s.rpe);
  if (s.rpe_unaligned) out["rpe_unaligned"] = RpeJson(*s.rpe_unaligned);
  if (s.kitti) out["kitti"] = KittiJson(*s.kitti, options.kitti);
  if (s.kitti_unaligned) {
    out["kitti_unaligned"] = KittiJson(*s.kitti_unaligned, Unaligned(options.kitti));
  }
  if (s.smoothness) {
    const SmoothnessResult& m = *s.smoothness;
    out["smoothness"] = {{"protocol", SmoothnessProtocol(m.options)},
                         {"position_scale", m.position_scale},
                         {"speed_rmse_mps", Number(m.speed_rmse_mps)},
                         {"yaw_rate_rmse_dps", Number(m.yaw_rate_rmse_dps)},
                         {"roughness_gt_mps", Number(m.roughness_gt_mps)},
                         {"roughness_pred_mps", Number(m.roughness_pred_mps)},
                         {"roughness_ratio", Number(m.roughness_ratio)},
                         {"accel_share_gt", Number(m.accel_share_gt)},
                         {"accel_share_pred", Number(m.accel_share_pred)},
                         {"jerk_share_gt", Number(m.jerk_share_gt)},
                         {"jerk_share_pred", Number(m.jerk_share_pred)}};
  }
  out["not_applicable"] = s.not_applicable;
  if (!s.pred_time_unit.empty()) out["prediction"]["time_unit"] = s.pred_time_unit;
  out["import_notes"] = s.import_notes;
  const PoseCsvFiles names = PoseCsvFileNames(s);
  json files = json::object();
  if (!names.frames.empty()) files["frames"] = names.frames;
  if (!names.segments.empty()) files["segments"] = names.segments;
  if (!names.rpe.empty()) files["rpe"] = names.rpe;
  if (!names.snippets.empty()) files["snippets"] = names.snippets;
  out["csv_files"] = files;
  return out;
}

json SettingsJson(const PoseEvalOptions& o) {
  json settings = FieldsToJson(o);
  // The relative form's flags are recorded as one sentence, null for absolute poses.
  settings["import"]["relative"] =
      o.import.relative ? json(RelativeFormatText(o.import.relative_format)) : json(nullptr);
  return settings;
}

// ---- Markdown ----

std::string Cell(double v) { return FormatNumber(v, 5); }

std::string Row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const auto& c : cells) out += " " + c + " |";
  return out + "\n";
}

std::string Header(const std::vector<std::string>& cells, size_t left_aligned = 1) {
  std::string out = Row(cells) + "|";
  for (size_t i = 0; i < cells.size(); ++i) out += i < left_aligned ? "---|" : "---:|";
  return out + "\n";
}

std::string NotApplicableLines(const PoseReport& report, const std::string& metric) {
  std::string out;
  for (const auto& s : report.sequences) {
    const auto it = s.not_applicable.find(metric);
    if (it != s.not_applicable.end()) {
      out += "- " + s.name + ": not computed (" + it->second + ")\n";
    }
  }
  return out;
}

// ---- CSV ----

std::string SafeName(const std::string& name) {
  std::string out;
  for (char c : name) {
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  }
  return out.empty() ? "sequence" : out;
}

}  // namespace

std::string PoseSettingsJsonText(const PoseEvalOptions& options) {
  return DumpJson(SettingsJson(options));
}

PoseCsvFiles PoseCsvFileNames(const SequenceReport& sequence) {
  const std::string base = SafeName(sequence.name);
  PoseCsvFiles names;
  if (sequence.snippet_ate) names.snippets = base + "_snippets.csv";
  if (sequence.ape || sequence.smoothness) names.frames = base + "_frames.csv";
  if (sequence.rpe) names.rpe = base + "_rpe.csv";
  if (sequence.kitti) names.segments = base + "_segments.csv";
  return names;
}

json SnippetAteJson(const SnippetAteResult& result) { return SnippetJson(result); }

json KittiResultJson(const KittiResult& result, const KittiOptions& options) {
  return KittiJson(result, options);
}

std::string PoseReportJson(const PoseReport& report, const std::string& csv_dir) {
  return DumpJson(PoseReportDocument(report, csv_dir), 2) + "\n";
}

json PoseReportDocument(const PoseReport& report, const std::string& csv_dir) {
  json doc = {{"schema", "idvo.pose_metrics"},
              {"schema_version", kPoseMetricsSchemaVersion},
              {"tool", {{"name", "idvo"}, {"version", kVersion}}},
              {"settings", SettingsJson(report.options)}};
  json sequences = json::array();
  for (const auto& s : report.sequences) sequences.push_back(SequenceJson(s, report.options));
  doc["sequences"] = sequences;
  json pooled = json::object();
  if (report.pooled_snippet_ate) pooled["snippet_ate"] = SnippetJson(*report.pooled_snippet_ate);
  if (report.pooled_kitti) pooled["kitti"] = KittiJson(*report.pooled_kitti, report.options.kitti);
  if (report.pooled_kitti_unaligned) {
    pooled["kitti_unaligned"] =
        KittiJson(*report.pooled_kitti_unaligned, Unaligned(report.options.kitti));
  }
  doc["pooled"] = pooled;
  if (!csv_dir.empty()) doc["csv_dir"] = csv_dir;
  return doc;
}

namespace {

// One line per sequence: its files, how they were paired, the time steps.
std::string InputsMarkdown(const PoseReport& report) {
  std::string md;
  for (const auto& s : report.sequences) {
    md += "- **" + s.name + "**: ground truth `" + s.gt.path + "` (" + EnumName(s.gt.format) +
          ", " + std::to_string(s.gt.poses) + "), prediction `" + s.pred.path + "` (" +
          EnumName(s.pred.format) + ", " + std::to_string(s.pred.poses) + "), paired by " +
          s.matching +
          (s.pair_frame_ids.empty() ? ""
                                    : " (" + std::to_string(s.pair_frame_ids.size()) + " pairs)") +
          ", time steps: " + EnumName(s.times.source) +
          (s.times.source == TimeStepSource::kFixedPeriod
               ? " " + FormatNumber(s.times.period_s) + " s"
               : "") +
          "\n";
    for (const std::string& note : s.import_notes) md += "  - prediction: " + note + "\n";
  }
  return md;
}

// The snippet-ATE table, pooled over the sequences when there are several.
std::string SnippetAteMarkdown(const PoseReport& report) {
  const bool many = report.sequences.size() > 1;
  std::string md;
  if (report.pooled_snippet_ate) {
    md += "\n## " + std::to_string(report.pooled_snippet_ate->window) + "-frame snippet ATE\n\n";
    md += "Protocol: " + SnippetAteProtocol(*report.pooled_snippet_ate) + ".\n\n";
    md += Header({"sequence", "mean", "std", "windows", "skipped"});
    for (const auto& s : report.sequences) {
      if (!s.snippet_ate) continue;
      md += Row({s.name, Cell(s.snippet_ate->mean), Cell(s.snippet_ate->std),
                 std::to_string(s.snippet_ate->windows.size()),
                 std::to_string(s.snippet_ate->skipped)});
    }
    if (many) {
      const auto& p = *report.pooled_snippet_ate;
      md += Row({"all", Cell(p.mean), Cell(p.std), std::to_string(p.windows.size()),
                 std::to_string(p.skipped)});
    }
  }
  return md;
}

// The APE table, the unaligned figures beside the aligned ones.
std::string ApeMarkdown(const PoseReport& report) {
  const PoseEvalOptions& o = report.options;
  std::string md;
  bool any_ape = false;
  for (const auto& s : report.sequences) any_ape = any_ape || s.ape.has_value();
  if (any_ape) {
    md += "\n## APE (alignment " + EnumName(o.alignment) + ")\n\n";
    md += "Protocol: evo-ape: Umeyama " + EnumName(o.alignment) +
          " alignment on positions; translation |p_est - p_ref| in m, rotation angle of "
          "R_ref^T R_est in deg; std ddof 0.\n\n";
    const bool side = o.alignment != Alignment::kNone;
    std::vector<std::string> header = {"sequence", "pairs",          "scale",    "rmse (m)",
                                       "mean",     "median",         "std",      "min",
                                       "max",      "rot rmse (deg)", "rot mean", "rot max"};
    if (side) {
      header.insert(header.end(), {"unaligned rmse (m)", "unaligned rot rmse (deg)"});
    }
    md += Header(header);
    for (const auto& s : report.sequences) {
      if (!s.ape) continue;
      const ErrorStats& t = s.ape->translation_stats;
      const ErrorStats& r = s.ape->rotation_stats;
      std::vector<std::string> row = {s.name,
                                      std::to_string(t.count),
                                      Cell(s.ape->transform.scale),
                                      Cell(t.rmse),
                                      Cell(t.mean),
                                      Cell(t.median),
                                      Cell(t.std),
                                      Cell(t.min),
                                      Cell(t.max),
                                      Cell(r.rmse),
                                      Cell(r.mean),
                                      Cell(r.max)};
      if (side) {
        const double nan = std::nan("");
        row.push_back(Cell(s.ape_unaligned ? s.ape_unaligned->translation_stats.rmse : nan));
        row.push_back(Cell(s.ape_unaligned ? s.ape_unaligned->rotation_stats.rmse : nan));
      }
      md += Row(row);
    }
  }
  md += NotApplicableLines(report, "ape");
  return md;
}

// The RPE table.
std::string RpeMarkdown(const PoseReport& report) {
  const PoseEvalOptions& o = report.options;
  std::string md;
  bool any_rpe = false;
  for (const auto& s : report.sequences) any_rpe = any_rpe || s.rpe.has_value();
  if (any_rpe) {
    md += "\n## RPE (delta " + FormatNumber(o.rpe.delta) + " " + EnumName(o.rpe.unit) + ")\n\n";
    for (const auto& s : report.sequences) {
      if (s.rpe) {
        md += "Protocol: " + RpeProtocol(*s.rpe) + ".\n\n";
        break;
      }
    }
    const bool side = o.alignment != Alignment::kNone;
    std::vector<std::string> header = {"sequence",       "pairs",    "t rmse (m)",
                                       "t mean",         "t median", "t max",
                                       "rot rmse (deg)", "rot mean", "rot max"};
    if (side) header.emplace_back("unaligned t rmse (m)");
    md += Header(header);
    for (const auto& s : report.sequences) {
      if (!s.rpe) continue;
      const ErrorStats& t = s.rpe->translation_stats;
      const ErrorStats& r = s.rpe->rotation_stats;
      std::vector<std::string> row = {s.name,         std::to_string(t.count),
                                      Cell(t.rmse),   Cell(t.mean),
                                      Cell(t.median), Cell(t.max),
                                      Cell(r.rmse),   Cell(r.mean),
                                      Cell(r.max)};
      if (side) {
        row.push_back(
            Cell(s.rpe_unaligned ? s.rpe_unaligned->translation_stats.rmse : std::nan("")));
      }
      md += Row(row);
    }
  }
  md += NotApplicableLines(report, "rpe");
  return md;
}

// The devkit's t_rel / r_rel: per sequence, pooled, by segment length and by speed.
std::string KittiMarkdown(const PoseReport& report) {
  const PoseEvalOptions& o = report.options;
  const bool many = report.sequences.size() > 1;
  std::string md;
  if (report.pooled_kitti) {
    md += "\n## KITTI odometry t_rel / r_rel\n\n";
    md += "Protocol: " + KittiProtocol(o.kitti) + ".\n\n";
    const bool side = o.kitti.aligned;
    std::vector<std::string> header = {"sequence", "segments", "t_rel (%)", "r_rel (deg/100 m)",
                                       "skipped"};
    if (side) header.insert(header.end(), {"unaligned t_rel (%)", "unaligned r_rel (deg/100 m)"});
    md += Header(header);
    const auto row = [&](const std::string& name, const KittiResult& k,
                         const std::optional<KittiResult>& unaligned) {
      std::vector<std::string> cells = {name, std::to_string(k.segments.size()), Cell(k.t_rel_pct),
                                        Cell(k.r_rel_deg_per_100m), std::to_string(k.skipped)};
      if (side) {
        const double nan = std::nan("");
        cells.push_back(Cell(unaligned ? unaligned->t_rel_pct : nan));
        cells.push_back(Cell(unaligned ? unaligned->r_rel_deg_per_100m : nan));
      }
      return Row(cells);
    };
    for (const auto& s : report.sequences) {
      if (s.kitti) md += row(s.name, *s.kitti, s.kitti_unaligned);
    }
    const KittiResult& p = *report.pooled_kitti;
    if (many) md += row("all (pooled)", p, report.pooled_kitti_unaligned);
    md += "\nBy segment length" + std::string(many ? " (all sequences pooled)" : "") + ":\n\n";
    md += Header({"length (m)", "segments", "t_rel (%)", "r_rel (deg/100 m)"});
    for (const KittiBin& b : p.by_length) {
      md += Row({FormatNumber(b.key), std::to_string(b.segments), Cell(b.t_rel_pct),
                 Cell(b.r_rel_deg_per_100m)});
    }
    md +=
        "\nBy speed (bins centred every 2 m/s, |v - c| < 2 m/s, overlapping; the devkit plots bins "
        "with at least 3 segments):\n\n";
    md += Header({"speed (m/s)", "speed (km/h)", "segments", "t_rel (%)", "r_rel (deg/100 m)"});
    for (const KittiBin& b : p.by_speed) {
      md += Row({FormatNumber(b.key), FormatNumber(b.key * 3.6), std::to_string(b.segments),
                 Cell(b.t_rel_pct), Cell(b.r_rel_deg_per_100m)});
    }
  }
  md += NotApplicableLines(report, "kitti");
  return md;
}

// The velocity-curve smoothness table.
std::string SmoothnessMarkdown(const PoseReport& report) {
  const PoseEvalOptions& o = report.options;
  std::string md;
  bool any_smooth = false;
  for (const auto& s : report.sequences) any_smooth = any_smooth || s.smoothness.has_value();
  if (any_smooth) {
    md += "\n## Velocity-curve smoothness\n\n";
    md += "Protocol: " + SmoothnessProtocol(o.smoothness) + ".\n\n";
    const std::string a = FormatNumber(o.smoothness.accel_limit_mps2);
    const std::string j = FormatNumber(o.smoothness.jerk_limit_mps3);
    md += Header({"sequence", "speed rmse (m/s)", "yaw-rate rmse (deg/s)", "roughness gt (m/s)",
                  "roughness pred (m/s)", "ratio", "|a|>" + a + " gt", "|a|>" + a + " pred",
                  "|j|>" + j + " gt", "|j|>" + j + " pred"});
    for (const auto& s : report.sequences) {
      if (!s.smoothness) continue;
      const SmoothnessResult& m = *s.smoothness;
      auto pct = [](double share) {
        return std::isnan(share) ? std::string("n/a") : FormatNumber(share * 100.0, 4) + "%";
      };
      md +=
          Row({s.name, Cell(m.speed_rmse_mps), Cell(m.yaw_rate_rmse_dps), Cell(m.roughness_gt_mps),
               Cell(m.roughness_pred_mps), Cell(m.roughness_ratio), pct(m.accel_share_gt),
               pct(m.accel_share_pred), pct(m.jerk_share_gt), pct(m.jerk_share_pred)});
    }
  }
  md += NotApplicableLines(report, "smoothness");
  return md;
}

}  // namespace

std::string PoseReportMarkdown(const PoseReport& report) {
  const PoseEvalOptions& o = report.options;
  std::string md = "# Pose evaluation (idvo " + std::string(kVersion) + ")\n\n";
  md += "Settings: `" + PoseSettingsLine(o) + "`\n\n";
  if (!o.leakage.empty()) md += "**Leakage " + o.leakage + "**\n\n";
  return md + InputsMarkdown(report) + SnippetAteMarkdown(report) + ApeMarkdown(report) +
         RpeMarkdown(report) + KittiMarkdown(report) + SmoothnessMarkdown(report);
}

std::map<std::string, std::string> PoseReportCsv(const PoseReport& report) {
  std::map<std::string, std::string> files;
  const double nan = std::nan("");
  // Every file starts with the settings record, as a comment line.
  const std::string settings = "# " + PoseSettingsLine(report.options) + "\n";
  for (const auto& s : report.sequences) {
    const PoseCsvFiles names = PoseCsvFileNames(s);
    if (s.snippet_ate) {
      std::string csv = settings + "first_frame,ate,scale\n";
      csv.reserve(s.snippet_ate->windows.size() * 48);
      for (const auto& w : s.snippet_ate->windows) {
        AppendCsv(&csv, w.first_frame, ',');
        AppendCsv(&csv, w.ate, ',');
        AppendCsv(&csv, w.scale, '\n');
      }
      files[names.snippets] = std::move(csv);
    }
    if (s.ape || s.smoothness) {
      std::string csv =
          settings +
          "frame,time_s,ape_translation_m,ape_rotation_deg,speed_gt_mps,speed_pred_mps,"
          "yaw_rate_gt_dps,yaw_rate_pred_dps,accel_gt_mps2,accel_pred_mps2,jerk_gt_mps3,"
          "jerk_pred_mps3,gt_x_m,gt_y_m,gt_z_m,pred_x_m,pred_y_m,pred_z_m\n";
      csv.reserve(s.pair_frame_ids.size() * 320);
      const SmoothnessResult* m = s.smoothness ? &*s.smoothness : nullptr;
      const std::vector<double> none;
      const auto& ape_t = s.ape ? s.ape->translation_m : none;
      const auto& ape_r = s.ape ? s.ape->rotation_deg : none;
      const std::vector<const std::vector<double>*> curves = {
          m ? &m->gt.speed_mps : &none,    m ? &m->pred.speed_mps : &none,
          m ? &m->gt.yaw_rate_dps : &none, m ? &m->pred.yaw_rate_dps : &none,
          m ? &m->gt.accel_mps2 : &none,   m ? &m->pred.accel_mps2 : &none,
          m ? &m->gt.jerk_mps3 : &none,    m ? &m->pred.jerk_mps3 : &none};
      for (size_t k = 0; k < s.pair_frame_ids.size(); ++k) {
        AppendCsv(&csv, s.pair_frame_ids[k], ',');
        AppendCsv(&csv, s.pair_times_s[k], ',');
        AppendCsv(&csv, k < ape_t.size() ? ape_t[k] : nan, ',');
        AppendCsv(&csv, k < ape_r.size() ? ape_r[k] : nan, ',');
        for (size_t c = 0; c < curves.size(); ++c) {
          const std::vector<double>& curve = *curves[c];
          AppendCsv(&csv, k < curve.size() ? curve[k] : nan, ',');
        }
        const bool has_position = k < s.gt_positions.size() && k < s.pred_positions.size();
        for (int c = 0; c < 6; ++c) {
          const double v = !has_position ? nan
                           : c < 3       ? s.gt_positions[k](c)
                                         : s.pred_positions[k](c - 3);
          AppendCsv(&csv, v, c == 5 ? '\n' : ',');
        }
      }
      files[names.frames] = std::move(csv);
    }
    if (s.rpe) {
      std::string csv =
          settings + "first_pair,second_pair,first_frame,second_frame,translation_m,rotation_deg\n";
      csv.reserve(s.rpe->pairs.size() * 80);
      for (size_t k = 0; k < s.rpe->pairs.size(); ++k) {
        const auto [i, j] = s.rpe->pairs[k];
        AppendCsv(&csv, i, ',');
        AppendCsv(&csv, j, ',');
        AppendCsv(&csv, s.pair_frame_ids[i], ',');
        AppendCsv(&csv, s.pair_frame_ids[j], ',');
        AppendCsv(&csv, s.rpe->translation_m[k], ',');
        AppendCsv(&csv, s.rpe->rotation_deg[k], '\n');
      }
      files[names.rpe] = std::move(csv);
    }
    if (s.kitti) {
      std::string csv =
          settings + "first_frame,last_frame,length_m,speed_mps,t_err_pct,r_err_deg_per_100m\n";
      csv.reserve(s.kitti->segments.size() * 80);
      for (const auto& g : s.kitti->segments) {
        AppendCsv(&csv, g.first_frame, ',');
        AppendCsv(&csv, g.last_frame, ',');
        AppendCsv(&csv, g.length_m, ',');
        AppendCsv(&csv, g.speed_mps, ',');
        AppendCsv(&csv, g.t_err * 100.0, ',');
        AppendCsv(&csv, g.r_err * kRadToDeg * 100.0, '\n');
      }
      files[names.segments] = std::move(csv);
    }
  }
  return files;
}

}  // namespace idvo::evaluate
