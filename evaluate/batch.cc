#include "evaluate/batch.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/pose_presets.h"
#include "evaluate/pose_report.h"
#include "evaluate/trajectory_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace idvo::evaluate {

using nlohmann::json;

namespace {

const char* kExample =
    "expected {\"ground_truth\": \"poses/{seq}.txt\", \"sequences\": [...], \"methods\": "
    "[{\"name\": ..., \"pattern\": ...}]}";

std::string Resolve(const std::string& path, const std::string& source) {
  if (path.empty() || source.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(source).parent_path() / path).lexically_normal().string();
}

std::string StringAt(const json& value, const std::string& source, const std::string& where) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_integer()) return std::to_string(value.get<int64_t>());
  throw InputError(source, 0, where + ": expected a string, found " + DumpJson(value));
}

std::vector<std::string> StringList(const json& value, const std::string& source,
                                    const std::string& where) {
  if (!value.is_array()) {
    throw InputError(source, 0, where + ": expected a list of strings, found " + DumpJson(value));
  }
  std::vector<std::string> out;
  for (size_t i = 0; i < value.size(); ++i) {
    out.push_back(StringAt(value[i], source, where + "[" + std::to_string(i) + "]"));
  }
  return out;
}

void RefuseUnknownKeys(const json& object, const std::set<std::string>& known,
                       const std::string& source, const std::string& where) {
  for (const auto& item : object.items()) {
    if (known.count(item.key()) == 0) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(source, 0,
                       where + "unknown key \"" + item.key() + "\" (expected " + list + ")");
    }
  }
}

double Nan() { return std::nan(""); }

bool BoolAt(const json& value, const std::string& source, const std::string& where) {
  if (!value.is_boolean()) {
    throw InputError(source, 0, where + ": expected true or false, found " + DumpJson(value));
  }
  return value.get<bool>();
}

// A method's import keys (see batch.h), or nothing when it has none.
std::optional<PredictionImport> ImportOf(const json& item, const std::string& source,
                                         const std::string& where) {
  static const char* kKeys[] = {"relative",         "euler_order",        "degrees",
                                "quaternion_order", "relative_direction", "time_unit",
                                "interpolate",      "extrinsic",          "extrinsic_side"};
  bool any = false;
  for (const char* key : kKeys) any = any || item.contains(key);
  if (!any) return std::nullopt;
  PredictionImport im;
  const auto text = [&](const char* key) { return StringAt(item[key], source, where + "." + key); };
  try {
    if (item.contains("relative")) {
      im.relative = true;
      im.relative_format.rotation = ParseRotationFormName(text("relative"));
    }
    if (item.contains("euler_order")) im.relative_format.euler_order = text("euler_order");
    if (item.contains("degrees")) {
      im.relative_format.degrees = BoolAt(item["degrees"], source, where + ".degrees");
    }
    if (item.contains("quaternion_order")) {
      im.relative_format.quaternion_order =
          ParseEnumName<QuaternionOrder>(text("quaternion_order"), "quaternion order");
    }
    if (item.contains("relative_direction")) {
      im.relative_format.direction =
          ParseEnumName<RelativeDirection>(text("relative_direction"), "relative direction");
    }
    if (item.contains("time_unit")) im.time_unit = ParseTimeUnitName(text("time_unit"));
    if (item.contains("interpolate")) {
      im.interpolate = BoolAt(item["interpolate"], source, where + ".interpolate");
    }
    if (item.contains("extrinsic")) {
      im.extrinsic = text("extrinsic");
      // FILE:KEY: the file is relative to the manifest, like the patterns.
      const size_t colon = im.extrinsic.rfind(':');
      if (colon != std::string::npos && colon > 0 &&
          im.extrinsic.find_first_not_of("0123456789+-.eE, \t") != std::string::npos) {
        im.extrinsic = Resolve(im.extrinsic.substr(0, colon), source) + im.extrinsic.substr(colon);
      }
    }
    if (item.contains("extrinsic_side")) {
      im.extrinsic_side = ParseExtrinsicSideName(text("extrinsic_side"));
    }
    if (im.relative) im.relative_format.Check();
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind(source, 0) == 0) throw;
    throw InputError(source, 0, where + ": " + e.what());
  }
  return im;
}

}  // namespace

void Manifest::Check() const {
  const std::string& s = source.empty() ? std::string("the batch") : source;
  if (gt_pattern.empty()) throw InputError(s, 0, "names no ground truth; " + std::string(kExample));
  if (gt_pattern.find("{seq}") == std::string::npos) {
    throw InputError(s, 0,
                     "ground_truth \"" + gt_pattern +
                         "\" has no {seq}: every sequence would read the same file");
  }
  if (sequences.empty()) throw InputError(s, 0, "lists no sequences");
  if (methods.empty()) throw InputError(s, 0, "lists no methods");
  std::set<std::string> seen;
  for (const auto& seq : sequences) {
    if (seq.empty() || seq == kPooled) {
      throw InputError(s, 0, "sequence name \"" + seq + "\" is empty or reserved");
    }
    if (!seen.insert(seq).second) throw InputError(s, 0, "lists sequence \"" + seq + "\" twice");
  }
  seen.clear();
  for (const auto& run : runs) {
    if (!seen.insert(run).second) throw InputError(s, 0, "lists run \"" + run + "\" twice");
  }
  seen.clear();
  for (const auto& m : methods) {
    if (m.name.empty()) throw InputError(s, 0, "has a method without a name");
    if (!seen.insert(m.name).second) {
      throw InputError(s, 0, "names method \"" + m.name + "\" twice");
    }
    if (m.pattern.find("{seq}") == std::string::npos) {
      throw InputError(s, 0,
                       "method " + m.name + ": pattern \"" + m.pattern +
                           "\" has no {seq}: every sequence would read the same file");
    }
    const bool has_run = m.pattern.find("{run}") != std::string::npos;
    if (runs.empty() && has_run) {
      throw InputError(s, 0, "method " + m.name + ": the pattern has {run} but no runs are listed");
    }
  }
}

Manifest ManifestFromJson(const json& doc, const std::string& source) {
  if (!doc.is_object()) throw InputError(source, 0, std::string("is not an object; ") + kExample);
  RefuseUnknownKeys(doc, {"ground_truth", "sequences", "runs", "methods", "preset"}, source, "");
  Manifest m;
  m.source = source;
  if (!doc.contains("ground_truth")) {
    throw InputError(source, 0, std::string("has no ground_truth; ") + kExample);
  }
  const json& gt = doc["ground_truth"];
  if (gt.is_object()) {
    RefuseUnknownKeys(gt, {"pattern", "times"}, source, "ground_truth: ");
    if (!gt.contains("pattern")) throw InputError(source, 0, "ground_truth: has no pattern");
    m.gt_pattern = Resolve(StringAt(gt["pattern"], source, "ground_truth.pattern"), source);
    if (gt.contains("times")) {
      m.times_pattern = Resolve(StringAt(gt["times"], source, "ground_truth.times"), source);
    }
  } else {
    m.gt_pattern = Resolve(StringAt(gt, source, "ground_truth"), source);
  }
  if (doc.contains("sequences")) m.sequences = StringList(doc["sequences"], source, "sequences");
  if (doc.contains("runs")) m.runs = StringList(doc["runs"], source, "runs");
  if (doc.contains("preset")) m.preset = StringAt(doc["preset"], source, "preset");
  if (!doc.contains("methods") || !doc["methods"].is_array()) {
    throw InputError(source, 0, std::string("has no list of methods; ") + kExample);
  }
  const json& methods = doc["methods"];
  for (size_t i = 0; i < methods.size(); ++i) {
    const std::string where = "methods[" + std::to_string(i) + "]";
    const json& item = methods[i];
    if (!item.is_object()) {
      throw InputError(source, 0, where + ": expected {\"name\": ..., \"pattern\": ...}");
    }
    RefuseUnknownKeys(
        item,
        {"name", "pattern", "format", "relative", "euler_order", "degrees", "quaternion_order",
         "relative_direction", "time_unit", "interpolate", "extrinsic", "extrinsic_side"},
        source, where + ": ");
    ManifestMethod method;
    if (!item.contains("name") || !item.contains("pattern")) {
      throw InputError(source, 0, where + ": needs a name and a pattern");
    }
    method.name = StringAt(item["name"], source, where + ".name");
    method.pattern = Resolve(StringAt(item["pattern"], source, where + ".pattern"), source);
    if (item.contains("format")) {
      try {
        method.format = ParseFormatName(StringAt(item["format"], source, where + ".format"));
      } catch (const InputError& e) {
        throw InputError(source, 0, where + ".format: " + e.what());
      }
    }
    method.import = ImportOf(item, source, where);
    m.methods.push_back(method);
  }
  m.Check();
  return m;
}

Manifest ReadManifestJson(const std::string& path) {
  const std::string text = ReadTextFile(path);
  const json doc = ParseJson(text, path);
  return ManifestFromJson(doc, path);
}

std::string ExpandPattern(const std::string& pattern, const std::string& sequence,
                          const std::string& run) {
  std::string out;
  for (size_t i = 0; i < pattern.size();) {
    if (pattern.compare(i, 5, "{seq}") == 0) {
      out += sequence;
      i += 5;
    } else if (pattern.compare(i, 5, "{run}") == 0) {
      out += run;
      i += 5;
    } else {
      out += pattern[i++];
    }
  }
  return out;
}

const std::vector<BatchMetric>& BatchMetrics() {
  static const std::vector<BatchMetric> metrics = {
      {"snippet_ate", "snippet ATE (m)", "ATE (m)", 4},
      {"ape_rmse_m", "APE rmse (m)", "APE (m)", 3},
      {"rpe_t_rmse_m", "RPE t rmse (m)", "RPE$_t$ (m)", 4},
      {"rpe_r_rmse_deg", "RPE r rmse (deg)", "RPE$_r$ ($^\\circ$)", 4},
      {"t_rel_pct", "t_rel (%)", "$t_{rel}$ (\\%)", 2},
      {"r_rel_deg_per_100m", "r_rel (deg/100 m)", "$r_{rel}$ ($^\\circ$/100m)", 2},
  };
  return metrics;
}

void SummarizeRuns(BatchCell* cell) {
  double sum = 0;
  size_t n = 0;
  for (double v : cell->values) {
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  }
  cell->runs = n;
  cell->mean = n > 0 ? sum / static_cast<double>(n) : Nan();
  if (n < 2) {
    cell->std = Nan();
    return;
  }
  double ss = 0;
  for (double v : cell->values) {
    if (std::isfinite(v)) ss += (v - cell->mean) * (v - cell->mean);
  }
  cell->std = std::sqrt(ss / static_cast<double>(n - 1));
}

const BatchCell* BatchResult::Find(const std::string& method, const std::string& sequence,
                                   const std::string& metric) const {
  for (const BatchCell& c : cells) {
    if (c.method == method && c.sequence == sequence && c.metric == metric) return &c;
  }
  return nullptr;
}

namespace {

double SequenceMetric(const SequenceReport& s, const std::string& key) {
  if (key == "snippet_ate") return s.snippet_ate ? s.snippet_ate->mean : Nan();
  if (key == "ape_rmse_m") return s.ape ? s.ape->translation_stats.rmse : Nan();
  if (key == "rpe_t_rmse_m") return s.rpe ? s.rpe->translation_stats.rmse : Nan();
  if (key == "rpe_r_rmse_deg") return s.rpe ? s.rpe->rotation_stats.rmse : Nan();
  if (key == "t_rel_pct") return s.kitti ? s.kitti->t_rel_pct : Nan();
  if (key == "r_rel_deg_per_100m") return s.kitti ? s.kitti->r_rel_deg_per_100m : Nan();
  return Nan();
}

// Pooled as the single evaluation pools: windows and devkit segments of every sequence.
// APE and RPE have no pooled form.
double PooledMetric(const PoseReport& r, const std::string& key) {
  if (key == "snippet_ate") return r.pooled_snippet_ate ? r.pooled_snippet_ate->mean : Nan();
  if (key == "t_rel_pct") return r.pooled_kitti ? r.pooled_kitti->t_rel_pct : Nan();
  if (key == "r_rel_deg_per_100m") {
    return r.pooled_kitti ? r.pooled_kitti->r_rel_deg_per_100m : Nan();
  }
  return Nan();
}

std::vector<std::string> RunLabels(const Manifest& m) {
  return m.runs.empty() ? std::vector<std::string>{""} : m.runs;
}

}  // namespace

std::vector<std::string> MethodRuns(const Manifest& manifest, const ManifestMethod& method) {
  if (method.pattern.find("{run}") == std::string::npos) return {""};
  return RunLabels(manifest);
}

BatchResult RunBatch(const Manifest& manifest, const PoseEvalOptions& settings) {
  manifest.Check();
  settings.CheckSettings();
  // Every file first: a missing one is refused before minutes of evaluation.
  std::vector<std::vector<PoseEvalOptions>> jobs(manifest.methods.size());
  std::error_code ec;
  for (size_t mi = 0; mi < manifest.methods.size(); ++mi) {
    const ManifestMethod& method = manifest.methods[mi];
    for (const std::string& run : MethodRuns(manifest, method)) {
      PoseEvalOptions job = settings;
      job.gt_path.clear();
      job.pred_path.clear();
      job.gt_dir.clear();
      job.pred_dir.clear();
      job.sequences.clear();
      job.times_path.clear();
      job.times_dir.clear();
      job.inputs.clear();
      job.pred_format = method.format;
      if (method.import) job.import = *method.import;
      for (const std::string& seq : manifest.sequences) {
        PoseEvalOptions::SequencePaths paths;
        paths.name = seq;
        paths.gt_path = ExpandPattern(manifest.gt_pattern, seq, run);
        paths.pred_path = ExpandPattern(method.pattern, seq, run);
        if (!manifest.times_pattern.empty()) {
          paths.times_path = ExpandPattern(manifest.times_pattern, seq, run);
        }
        const std::string where =
            (manifest.source.empty() ? std::string("batch") : manifest.source) + ": method " +
            method.name + ", sequence " + seq + (run.empty() ? "" : ", run " + run);
        for (const std::string* p : {&paths.gt_path, &paths.pred_path, &paths.times_path}) {
          if (!p->empty() && !fs::exists(*p, ec)) {
            throw InputError(where + ": " + *p + " does not exist");
          }
        }
        job.inputs.push_back(paths);
      }
      jobs[mi].push_back(std::move(job));
    }
  }

  BatchResult result;
  result.manifest = manifest;
  result.options = settings;
  result.reports.resize(manifest.methods.size());
  for (size_t mi = 0; mi < manifest.methods.size(); ++mi) {
    for (const PoseEvalOptions& job : jobs[mi]) result.reports[mi].push_back(EvaluatePose(job));
  }
  std::vector<std::string> sequences = manifest.sequences;
  sequences.emplace_back(kPooled);
  for (size_t mi = 0; mi < manifest.methods.size(); ++mi) {
    for (size_t si = 0; si < sequences.size(); ++si) {
      for (const BatchMetric& metric : BatchMetrics()) {
        BatchCell cell;
        cell.method = manifest.methods[mi].name;
        cell.sequence = sequences[si];
        cell.metric = metric.key;
        for (const PoseReport& report : result.reports[mi]) {
          cell.values.push_back(si < manifest.sequences.size()
                                    ? SequenceMetric(report.sequences[si], metric.key)
                                    : PooledMetric(report, metric.key));
        }
        SummarizeRuns(&cell);
        bool any = false;
        for (double v : cell.values) any = any || std::isfinite(v);
        if (any) result.cells.push_back(std::move(cell));
      }
    }
  }
  return result;
}

// ---- exports ----

namespace {

std::string Decimals(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

// The metrics that have a value somewhere in `sequence`.
std::vector<const BatchMetric*> MetricsOf(const BatchResult& r, const std::string& sequence) {
  std::vector<const BatchMetric*> out;
  for (const BatchMetric& metric : BatchMetrics()) {
    for (const auto& m : r.manifest.methods) {
      if (r.Find(m.name, sequence, metric.key) != nullptr) {
        out.push_back(&metric);
        break;
      }
    }
  }
  return out;
}

// The best (smallest) mean of a column, as formatted, so ties at the printed precision are
// all marked.
std::string BestText(const BatchResult& r, const std::string& sequence, const std::string& metric,
                     int decimals) {
  double best = std::nan("");
  for (const auto& m : r.manifest.methods) {
    const BatchCell* c = r.Find(m.name, sequence, metric);
    if (c != nullptr && std::isfinite(c->mean) && !(c->mean >= best)) best = c->mean;
  }
  return std::isfinite(best) ? Decimals(best, decimals) : "";
}

std::string RunsText(const Manifest& m) {
  if (m.runs.empty()) return "1 run";
  std::string list;
  for (const auto& run : m.runs) list += (list.empty() ? "" : ", ") + run;
  return std::to_string(m.runs.size()) + " runs (" + list + "), mean ± std (sample std, ddof 1)";
}

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string BatchMarkdown(const BatchResult& r) {
  const Manifest& m = r.manifest;
  std::string md = "# Pose evaluation: " + std::to_string(m.methods.size()) + " methods x " +
                   std::to_string(m.sequences.size()) + " sequences x " + RunsText(m) + "\n\n";
  md += "Settings: `" + PoseSettingsLine(r.options) + "`\n\n";
  if (!r.reports.empty() && !r.reports[0].empty() && !r.reports[0][0].sequences.empty()) {
    const SequenceReport& s = r.reports[0][0].sequences[0];
    if (s.snippet_ate) md += "- snippet ATE: " + SnippetAteProtocol(*s.snippet_ate) + "\n";
    if (s.ape) md += "- APE: " + ApeProtocol(*s.ape) + "\n";
    if (s.rpe) md += "- RPE: " + RpeProtocol(*s.rpe) + "\n";
  }
  md += "- KITTI: " + KittiProtocol(r.options.kitti) + "\n";
  for (const auto& method : m.methods) {
    if (!method.import) continue;
    PoseEvalOptions read = r.options;
    read.import = *method.import;
    const std::string line = PoseSettingsLine(read);
    const size_t at = line.find(" time_unit=");
    md += "- " + method.name + " read with its own import settings:" +
          (at == std::string::npos ? std::string(" (none)") : line.substr(at)) + "\n";
  }
  md += "- Best mean per column in bold.\n";
  std::vector<std::string> sequences = m.sequences;
  sequences.emplace_back(kPooled);
  for (const std::string& seq : sequences) {
    const std::vector<const BatchMetric*> metrics = MetricsOf(r, seq);
    if (metrics.empty()) continue;
    md += seq == kPooled ? "\n## All sequences (pooled: every window and devkit segment)\n\n"
                         : "\n## Sequence " + seq + "\n\n";
    md += "| method |";
    for (const auto* metric : metrics) md += " " + metric->label + " |";
    md += "\n|---|";
    for (size_t i = 0; i < metrics.size(); ++i) md += "---:|";
    md += "\n";
    for (const auto& method : m.methods) {
      md += "| " + method.name + " |";
      for (const auto* metric : metrics) {
        const BatchCell* c = r.Find(method.name, seq, metric->key);
        std::string text = "n/a";
        if (c != nullptr && std::isfinite(c->mean)) {
          const int digits = metric->decimals + 1;
          text = Decimals(c->mean, digits);
          if (text == BestText(r, seq, metric->key, digits)) text = "**" + text + "**";
          if (std::isfinite(c->std)) text += " ± " + Decimals(c->std, digits);
          if (c->runs < c->values.size()) {
            text += " (" + std::to_string(c->runs) + " of " + std::to_string(c->values.size()) +
                    " runs)";
          }
        }
        md += " " + text + " |";
      }
      md += "\n";
    }
  }
  return md;
}

std::string BatchCsv(const BatchResult& r) {
  // `values` holds every run's value in run order, separated by spaces (empty: not computed).
  std::string csv =
      "# " + PoseSettingsLine(r.options) + "\nmethod,sequence,metric,runs,mean,std,values\n";
  for (const BatchCell& c : r.cells) {
    csv += c.method + "," + c.sequence + "," + c.metric + ",";
    AppendCsv(&csv, c.runs, ',');
    AppendCsv(&csv, c.mean, ',');
    AppendCsv(&csv, c.std, ',');
    std::string values;
    for (size_t k = 0; k < c.values.size(); ++k) {
      std::string one;
      AppendCsv(&one, c.values[k], k + 1 == c.values.size() ? '\n' : ' ');
      values += one;
    }
    csv += values.empty() ? "\n" : values;
  }
  return csv;
}

std::string BatchJson(const BatchResult& r) {
  auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json methods = json::array();
  for (const auto& m : r.manifest.methods) {
    json method = {{"name", m.name},
                   {"pattern", m.pattern},
                   {"format", EnumName(m.format)},
                   {"runs", MethodRuns(r.manifest, m)}};
    // How its files were read: its own keys, or the run's import settings.
    PoseEvalOptions read = r.options;
    if (m.import) read.import = *m.import;
    method["import"] = json::parse(PoseSettingsJsonText(read))["import"];
    methods.push_back(method);
  }
  json cells = json::array();
  for (const BatchCell& c : r.cells) {
    json values = json::array();
    for (double v : c.values) values.push_back(number(v));
    cells.push_back({{"method", c.method},
                     {"sequence", c.sequence},
                     {"metric", c.metric},
                     {"runs", c.runs},
                     {"mean", number(c.mean)},
                     {"std", number(c.std)},
                     {"values", values}});
  }
  json doc = {{"schema", "idvo.pose_batch"},
              {"schema_version", kPoseBatchSchemaVersion},
              {"tool", {{"name", "idvo"}, {"version", kVersion}}},
              {"settings", json::parse(PoseSettingsJsonText(r.options))},
              {"settings_line", PoseSettingsLine(r.options)},
              {"manifest",
               {{"source", r.manifest.source},
                {"ground_truth", r.manifest.gt_pattern},
                {"sequences", r.manifest.sequences},
                {"runs", r.manifest.runs},
                {"methods", methods}}},
              {"std_ddof", 1},
              {"cells", cells}};
  return DumpJson(doc, 2) + "\n";
}

std::string BatchLatex(const BatchResult& r, const std::vector<std::string>& keys) {
  std::vector<const BatchMetric*> metrics;
  for (const std::string& key : keys) {
    const BatchMetric* found = nullptr;
    for (const BatchMetric& metric : BatchMetrics()) {
      if (metric.key == key) found = &metric;
    }
    if (found == nullptr) {
      std::string known;
      for (const BatchMetric& metric : BatchMetrics()) {
        known += (known.empty() ? "" : ", ") + metric.key;
      }
      throw InputError("unknown metric \"" + key + "\" for the LaTeX table (expected " + known +
                       ")");
    }
    metrics.push_back(found);
  }
  // Column groups: every sequence, then the pooled figures where a metric has them.
  std::vector<std::pair<std::string, std::vector<const BatchMetric*>>> groups;
  std::vector<std::string> sequences = r.manifest.sequences;
  sequences.emplace_back(kPooled);
  for (const std::string& seq : sequences) {
    std::vector<const BatchMetric*> present;
    for (const BatchMetric* metric : metrics) {
      for (const auto& m : r.manifest.methods) {
        if (r.Find(m.name, seq, metric->key) != nullptr) {
          present.push_back(metric);
          break;
        }
      }
    }
    if (!present.empty()) groups.emplace_back(seq, present);
  }
  std::string tex = "% idvo: " + PoseSettingsLine(r.options) + "\n% " + RunsText(r.manifest) +
                    "; best mean per column in bold\n\\begin{tabular}{l";
  size_t columns = 0;
  for (const auto& g : groups) {
    tex += "|" + std::string(g.second.size(), 'c');
    columns += g.second.size();
  }
  tex += "}\n\\hline\n";
  std::string top = "Method";
  std::string second;
  for (const auto& g : groups) {
    const std::string title = g.first == kPooled ? "All" : "Seq.\\ " + LatexEscape(g.first);
    top += " & \\multicolumn{" + std::to_string(g.second.size()) + "}{c}{" + title + "}";
    for (const BatchMetric* metric : g.second) second += " & " + metric->latex;
  }
  tex += top + " \\\\\n" + second + " \\\\\n\\hline\n";
  for (const auto& m : r.manifest.methods) {
    tex += LatexEscape(m.name);
    for (const auto& g : groups) {
      for (const BatchMetric* metric : g.second) {
        const BatchCell* c = r.Find(m.name, g.first, metric->key);
        std::string cell = "--";
        if (c != nullptr && std::isfinite(c->mean)) {
          const std::string mean = Decimals(c->mean, metric->decimals);
          cell = mean == BestText(r, g.first, metric->key, metric->decimals)
                     ? "\\textbf{" + mean + "}"
                     : mean;
          if (std::isfinite(c->std)) cell += " $\\pm$ " + Decimals(c->std, metric->decimals);
        }
        tex += " & " + cell;
      }
    }
    tex += " \\\\\n";
  }
  (void)columns;
  tex += "\\hline\n\\end{tabular}\n";
  return tex;
}

}  // namespace idvo::evaluate
