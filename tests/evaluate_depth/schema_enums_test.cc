// Every string `enum` list in the schemas is the code's list of names (common/enum_names.h):
// a value added to an enum, or renamed, fails here until the schema says the same.

#include "common/enum_names.h"
#include "dataset/store.h"
#include "evaluate/alignment.h"
#include "evaluate/ape_rpe.h"
#include "evaluate/association.h"
#include "evaluate/batch.h"
#include "evaluate/depth_evaluation.h"
#include "evaluate/depth_ground_truth.h"
#include "evaluate/depth_metrics.h"
#include "evaluate/kitti_odometry.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_import.h"
#include "evaluate/snippet_ate.h"
#include "evaluate/trajectory.h"
#include "ingest/kitti_dataset.h"
#include "schemas/schemas.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <functional>
#include <map>
#include <set>

namespace idvo::evaluate {
namespace {

using Names = std::vector<std::string>;

// The property (or $defs entry) an `enum` belongs to, with the code's names for it.
const std::map<std::string, Names>& CodeNames() {
  static const std::map<std::string, Names> names = [] {
    Names metrics;
    for (const auto& m : BatchMetrics()) metrics.push_back(m.key);
    Names resolved_units;
    for (const auto& e : EnumEntries<TimeUnit>())
      if (e.value != TimeUnit::kAuto) resolved_units.emplace_back(e.name);
    return std::map<std::string, Names>{
        {"alignment", EnumNames<Alignment>()},
        {"up_axis", EnumNames<Axis>()},
        {"yaw_axis", EnumNames<Axis>()},
        {"association", EnumNames<AssociationMethod>()},
        {"delta_unit", EnumNames<DeltaUnit>()},
        {"pairs_from", EnumNames<RpePath>()},
        {"precision", EnumNames<KittiPrecision>()},
        {"time_unit", EnumNames<TimeUnit>()},
        {"extrinsic_side", EnumNames<ExtrinsicSide>()},
        {"format", EnumNames<TrajectoryFormat>()},
        {"metric", metrics},
        {"resize", EnumNames<DepthResize>()},
        {"gt_value", EnumNames<DepthValue>()},
        {"gt_duplicates", EnumNames<DuplicatePoints>()},
        {"crop", EnumNames<DepthCrop>()},
        {"scaling", EnumNames<DepthScaling>()},
        {"time_steps.source", EnumNames<TimeStepSource>()},
        {"snippet_ate.source", EnumNames<SnippetAteSource>()},
        // The unit the prediction's stamps were read in: detected or given, never "auto".
        {"input.time_unit", resolved_units},
        // The store (dataset/store.h).
        {"kind.value", EnumNames<ingest::ShotKind>()},
        {"source.value", EnumNames<dataset::DepthSource>()},
    };
  }();
  return names;
}

// Calls `found(path, list)` for every `enum` in `schema`, `path` being the dotted names of the
// properties (and $defs entries) it is defined under.
void ForEachEnum(const nlohmann::json& schema, const std::string& path,
                 const std::function<void(const std::string&, const nlohmann::json&)>& found) {
  if (schema.is_object()) {
    for (const auto& [k, v] : schema.items()) {
      if (k == "enum") {
        found(path, v);
      } else if (k == "properties" || k == "$defs") {
        for (const auto& [name, sub] : v.items())
          ForEachEnum(sub, path.empty() ? name : path + "." + name, found);
      } else {
        ForEachEnum(v, path, found);
      }
    }
  } else if (schema.is_array()) {
    for (const auto& v : schema) ForEachEnum(v, path, found);
  }
}

// The code's names for the longest suffix of `path` that CodeNames() knows.
const Names* NamesFor(const std::string& path) {
  for (size_t start = 0; start != std::string::npos;) {
    const auto it = CodeNames().find(path.substr(start));
    if (it != CodeNames().end()) return &it->second;
    const size_t dot = path.find('.', start);
    start = dot == std::string::npos ? dot : dot + 1;
  }
  return nullptr;
}

TEST(SchemaEnums, EverySchemaListIsTheCodes) {
  int compared = 0;
  for (const auto& [file, text] : std::vector<std::pair<std::string, const char*>>{
           {"pose_metrics", schemas::kPoseMetrics},
           {"pose_batch", schemas::kPoseBatch},
           {"depth_metrics", schemas::kDepthMetrics},
           {"snippet_store", schemas::kSnippetStore}}) {
    ForEachEnum(
        nlohmann::json::parse(text), "", [&](const std::string& key, const nlohmann::json& list) {
          if (!list.at(0).is_string()) return;  // numeric (pixel_offset 0/1, camera): not names
          // HDF5's names of the chunk filters a store was written with: HDF5's, not a setting.
          if (key.size() >= 7 && key.compare(key.size() - 7, 7, "filters") == 0) return;
          const Names* names = NamesFor(key);
          ASSERT_NE(names, nullptr)
              << file << ": the enum of \"" << key << "\" has no counterpart in the code's list";
          const std::set<std::string> schema_names(list.begin(), list.end());
          const std::set<std::string> code_names(names->begin(), names->end());
          EXPECT_EQ(schema_names, code_names) << file << ": \"" << key << "\"";
          ++compared;
        });
  }
  EXPECT_GE(compared, 20);  // each pose schema has 10, the depth schema 5
}

}  // namespace
}  // namespace idvo::evaluate
