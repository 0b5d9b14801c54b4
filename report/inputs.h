#pragma once

// What `idvo report` reads: the JSON and CSV outputs of `idvo evaluate pose` and `idvo
// evaluate depth`, and training run folders. Every loader checks the document's schema and
// version, the CSV files it names and their row counts before anything is drawn, and throws
// InputError naming the file (and line) otherwise.

#include "report/csv_table.h"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace idvo::report {

// One method's pose evaluation.
struct PoseInput {
  std::string name;                     // in legends and tables
  std::string source;                   // the JSON file, for messages
  nlohmann::json doc;                   // schemas/pose_metrics.schema.json
  std::map<std::string, CsvTable> csv;  // the CSV files the document names, by file name
};

// One method's depth evaluation.
struct DepthInput {
  std::string name;
  std::string source;
  nlohmann::json doc;              // schemas/depth_metrics.schema.json
  std::optional<CsvTable> images;  // the per-image CSV, when it was written
};

// One training run folder (`idvo train --out DIR`).
struct RunInput {
  std::string name;
  std::string dir;
  CsvTable log;                        // log.csv: iteration, elapsed_s, total, terms...
  std::optional<CsvTable> validation;  // validation.csv
};

// `[NAME=]PATH`: the name shown for the input (default: the file's or folder's stem).
std::pair<std::string, std::string> SplitNamedPath(const std::string& spec);

// `--pose [NAME=]FILE.json`: the JSON of `idvo evaluate pose --json FILE --csv-dir DIR` and the
// CSV files in DIR (recorded in the JSON, relative to its folder).
PoseInput LoadPoseInput(const std::string& spec);
// The same from memory (`idvo evaluate pose --report`): the JSON text and the CSV files by name.
PoseInput PoseInputFromMemory(const std::string& name, const std::string& json_text,
                              const std::map<std::string, std::string>& csv_files,
                              const std::string& source);

// `--depth [NAME=]FILE.json`: the JSON of `idvo evaluate depth --json FILE` and, when it was
// written with `--csv`, the per-image CSV.
DepthInput LoadDepthInput(const std::string& spec);
DepthInput DepthInputFromMemory(const std::string& name, const std::string& json_text,
                                const std::string& csv_text, const std::string& source);

// `--run [NAME=]DIR`: a training run folder.
RunInput LoadRunInput(const std::string& spec);

// Checks the inputs against each other: distinct names, and the same ground truth wherever
// two pose inputs share a sequence name. Throws InputError.
void CheckConsistent(const std::vector<PoseInput>& pose, const std::vector<DepthInput>& depth,
                     const std::vector<RunInput>& runs);

}  // namespace idvo::report
