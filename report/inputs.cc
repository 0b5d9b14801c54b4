#include "report/inputs.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "evaluate/depth_evaluation.h"
#include "evaluate/pose_report.h"
#include "schemas/schemas.h"

#include <filesystem>
#include <set>

namespace idvo::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The document's kind and version, then the full schema.
void CheckDocument(const json& doc, const std::string& source, const std::string& kind, int version,
                   const char* schema_text, const std::string& writer) {
  if (!doc.is_object() || !doc.contains("schema") || !doc["schema"].is_string()) {
    throw InputError(source, 0,
                     "is not an idvo metrics file (no \"schema\" field); expected the "
                     "JSON of " +
                         writer + " --json");
  }
  const std::string found = doc["schema"].get<std::string>();
  if (found != kind) {
    const std::string hint = found == "idvo.depth_metrics"
                                 ? " (depth metrics: pass it with --depth)"
                             : found == "idvo.pose_metrics" ? " (pose metrics: pass it with --pose)"
                                                            : "";
    throw InputError(source, 0, "holds \"" + found + "\" but " + kind + " was expected" + hint);
  }
  if (!doc.contains("schema_version") || !doc["schema_version"].is_number_integer()) {
    throw InputError(
        source, 0, "has no integer \"schema_version\"; expected the JSON of " + writer + " --json");
  }
  const int v = doc["schema_version"].get<int>();
  if (v < version) {
    throw InputError(source, 0,
                     "was written by an older idvo (schema_version " + std::to_string(v) +
                         "; this idvo reads " + std::to_string(version) + "): run " + writer +
                         " again");
  }
  if (v > version) {
    throw InputError(source, 0,
                     "was written by a newer idvo (schema_version " + std::to_string(v) +
                         "; this idvo reads " + std::to_string(version) + ")");
  }
  const std::vector<std::string> errors = JsonSchema(json::parse(schema_text)).Validate(doc);
  if (!errors.empty()) {
    throw InputError(
        source, 0,
        "does not follow its schema: " + errors.front() +
            (errors.size() > 1 ? " (and " + std::to_string(errors.size() - 1) + " more)" : ""));
  }
}

void CheckRows(const CsvTable& table, size_t expected, const std::string& what,
               const std::string& source) {
  if (table.rows() != expected) {
    throw InputError(table.source(), 0,
                     "has " + std::to_string(table.rows()) + " rows but " + source + " counts " +
                         std::to_string(expected) + " " + what +
                         ": the CSV files are from another evaluation");
  }
}

// Every CSV file a pose document names, with the columns and row counts it implies.
void CheckPoseCsv(const PoseInput& input) {
  for (const json& seq : input.doc["sequences"]) {
    const std::string name = seq["name"].get<std::string>();
    const json& files = seq["csv_files"];
    auto table = [&](const char* kind) -> const CsvTable* {
      if (!files.contains(kind)) return nullptr;
      const std::string file = files[kind].get<std::string>();
      const auto it = input.csv.find(file);
      if (it == input.csv.end()) {
        throw InputError(input.source, 0,
                         "names " + file + " for sequence " + name + " but it is missing");
      }
      return &it->second;
    };
    if (const CsvTable* t = table("frames")) {
      t->Require({"frame", "time_s", "ape_translation_m", "speed_gt_mps", "speed_pred_mps",
                  "yaw_rate_gt_dps", "yaw_rate_pred_dps", "accel_gt_mps2", "accel_pred_mps2",
                  "jerk_gt_mps3", "jerk_pred_mps3", "gt_x_m", "gt_y_m", "gt_z_m", "pred_x_m",
                  "pred_y_m", "pred_z_m"});
      CheckRows(*t, seq["matching"]["pairs"].get<size_t>(), "pairs of sequence " + name,
                input.source);
    }
    if (const CsvTable* t = table("segments")) {
      t->Require({"first_frame", "length_m", "speed_mps", "t_err_pct", "r_err_deg_per_100m"});
      if (seq.contains("kitti")) {
        CheckRows(*t, seq["kitti"]["segments"].get<size_t>(), "segments of sequence " + name,
                  input.source);
      }
    }
    if (const CsvTable* t = table("snippets")) {
      t->Require({"first_frame", "ate", "scale"});
      if (seq.contains("snippet_ate")) {
        CheckRows(*t, seq["snippet_ate"]["windows"].get<size_t>(),
                  "snippet windows of sequence " + name, input.source);
      }
    }
  }
}

void CheckDepthCsv(const DepthInput& input) {
  if (!input.images) return;
  input.images->Require({"index", "image", "pixels", "scale", "abs_rel", "sq_rel", "rmse",
                         "rmse_log", "a1", "a2", "a3"});
  CheckRows(*input.images, input.doc["images"]["scored"].get<size_t>(), "scored images",
            input.source);
}

std::string StemOf(const std::string& path) {
  fs::path p(path);
  if (p.filename().empty()) p = p.parent_path();
  return p.stem().string();
}

fs::path Beside(const std::string& json_path, const std::string& recorded) {
  const fs::path r(recorded);
  return r.is_absolute() ? r : fs::path(json_path).parent_path() / r;
}

}  // namespace

std::pair<std::string, std::string> SplitNamedPath(const std::string& spec) {
  // A name before '=' has no '/': "/data/a=b/m.json" is a path.
  const size_t eq = spec.find('=');
  if (eq != std::string::npos && eq > 0 && spec.substr(0, eq).find('/') == std::string::npos) {
    return {spec.substr(0, eq), spec.substr(eq + 1)};
  }
  return {StemOf(spec), spec};
}

namespace {

// The name, the source and the checked document of an input.
template <typename Input>
Input StartInput(const std::string& name, const std::string& source, const std::string& text,
                 bool pose) {
  Input input;
  input.name = name;
  input.source = source;
  input.doc = ParseJson(text, source);
  if (pose) {
    CheckDocument(input.doc, source, "idvo.pose_metrics", evaluate::kPoseMetricsSchemaVersion,
                  schemas::kPoseMetrics, "idvo evaluate pose");
  } else {
    CheckDocument(input.doc, source, "idvo.depth_metrics", evaluate::kDepthMetricsSchemaVersion,
                  schemas::kDepthMetrics, "idvo evaluate depth");
  }
  return input;
}

}  // namespace

PoseInput PoseInputFromMemory(const std::string& name, const std::string& json_text,
                              const std::map<std::string, std::string>& csv_files,
                              const std::string& source) {
  PoseInput input = StartInput<PoseInput>(name, source, json_text, true);
  for (const auto& [file, text] : csv_files) input.csv.emplace(file, CsvTable::Parse(text, file));
  CheckPoseCsv(input);
  return input;
}

PoseInput LoadPoseInput(const std::string& spec) {
  const auto [name, path] = SplitNamedPath(spec);
  PoseInput input = StartInput<PoseInput>(name, path, ReadTextFile(path), true);
  if (!input.doc.contains("csv_dir")) {
    throw InputError(path, 0,
                     "records no CSV folder: run idvo evaluate pose with --csv-dir as well as "
                     "--json (the plots are drawn from the per-frame CSV files)");
  }
  const fs::path dir = Beside(path, input.doc["csv_dir"].get<std::string>());
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(path, 0,
                     "records the CSV folder " + dir.string() +
                         " but it is not there (move the "
                         "JSON and its CSV folder together)");
  }
  for (const json& seq : input.doc["sequences"]) {
    for (const auto& [kind, file] : seq["csv_files"].items()) {
      const fs::path csv = dir / file.get<std::string>();
      if (!fs::is_regular_file(csv, ec)) {
        throw InputError(csv.string(), 0,
                         "is missing (" + path + " names it for sequence " +
                             seq["name"].get<std::string>() + ")");
      }
      input.csv.emplace(file.get<std::string>(), CsvTable::Read(csv.string()));
    }
  }
  CheckPoseCsv(input);
  return input;
}

DepthInput DepthInputFromMemory(const std::string& name, const std::string& json_text,
                                const std::string& csv_text, const std::string& source) {
  DepthInput input = StartInput<DepthInput>(name, source, json_text, false);
  if (!csv_text.empty()) input.images = CsvTable::Parse(csv_text, source + " (per-image CSV)");
  CheckDepthCsv(input);
  return input;
}

DepthInput LoadDepthInput(const std::string& spec) {
  const auto [name, path] = SplitNamedPath(spec);
  DepthInput input = StartInput<DepthInput>(name, path, ReadTextFile(path), false);
  if (input.doc.contains("csv")) {
    const fs::path csv = Beside(path, input.doc["csv"].get<std::string>());
    std::error_code ec;
    if (!fs::is_regular_file(csv, ec)) {
      throw InputError(csv.string(), 0,
                       "is missing (" + path + " records it as its per-image CSV)");
    }
    input.images = CsvTable::Read(csv.string());
  }
  CheckDepthCsv(input);
  return input;
}

RunInput LoadRunInput(const std::string& spec) {
  const auto [name, dir] = SplitNamedPath(spec);
  RunInput run;
  run.name = name;
  run.dir = dir;
  const fs::path log = fs::path(dir) / "log.csv";
  std::error_code ec;
  if (!fs::is_regular_file(log, ec)) {
    throw InputError(log.string(), 0,
                     "is missing: --run expects the folder of idvo train --out (log.csv, "
                     "validation.csv, checkpoints/)");
  }
  run.log = CsvTable::Read(log.string());
  run.log.Require({"iteration", "elapsed_s", "total"});
  const fs::path validation = fs::path(dir) / "validation.csv";
  if (fs::is_regular_file(validation, ec)) {
    run.validation = CsvTable::Read(validation.string());
    run.validation->Require({"iteration", "snippet_ate"});
  }
  return run;
}

void CheckConsistent(const std::vector<PoseInput>& pose, const std::vector<DepthInput>& depth,
                     const std::vector<RunInput>& runs) {
  auto unique = [](const std::vector<std::string>& names, const char* flag) {
    std::set<std::string> seen;
    for (const auto& n : names) {
      if (!seen.insert(n).second) {
        throw InputError(std::string("two ") + flag + " inputs are named \"" + n +
                         "\": name them with " + flag + " NAME=PATH");
      }
    }
  };
  std::vector<std::string> names;
  for (const auto& p : pose) names.push_back(p.name);
  unique(names, "--pose");
  names.clear();
  for (const auto& d : depth) names.push_back(d.name);
  unique(names, "--depth");
  names.clear();
  for (const auto& r : runs) names.push_back(r.name);
  unique(names, "--run");

  // Sequence name -> the first input's ground truth of it.
  std::map<std::string, std::pair<const json*, std::string>> ground_truth;
  for (const PoseInput& p : pose) {
    for (const json& seq : p.doc["sequences"]) {
      const std::string name = seq["name"].get<std::string>();
      const json& gt = seq["ground_truth"];
      const size_t poses = gt["poses"].get<size_t>();
      const auto [it, fresh] = ground_truth.emplace(name, std::make_pair(&gt, p.source));
      if (fresh) continue;
      const json& first = *it->second.first;
      if (first["poses"].get<size_t>() != poses) {
        const size_t first_poses = first["poses"].get<size_t>();
        throw InputError(p.source, 0,
                         "and " + it->second.second + " disagree on the ground truth of sequence " +
                             name + " (" + std::to_string(poses) + " vs " +
                             std::to_string(first_poses) +
                             " poses): they were not evaluated on the same sequence");
      }
      if (first.contains("fnv1a64") && gt.contains("fnv1a64") &&
          first["fnv1a64"] != gt["fnv1a64"]) {
        throw InputError(p.source, 0,
                         "and " + it->second.second + " disagree on the ground truth of sequence " +
                             name + " (the files " + gt["path"].get<std::string>() + " and " +
                             first["path"].get<std::string>() +
                             " differ): they were not evaluated on the same sequence");
      }
    }
  }
  // Depth evaluations side by side must score the same list.
  for (size_t i = 1; i < depth.size(); ++i) {
    const size_t a = depth[0].doc["images"]["listed"].get<size_t>();
    const size_t b = depth[i].doc["images"]["listed"].get<size_t>();
    if (a != b) {
      throw InputError(depth[i].source, 0,
                       "lists " + std::to_string(b) + " test images but " + depth[0].source +
                           " lists " + std::to_string(a) + ": not the same test split");
    }
  }
}

}  // namespace idvo::report
