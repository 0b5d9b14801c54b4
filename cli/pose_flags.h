#pragma once

// The flags `idvo evaluate pose` and `idvo evaluate batch` share: the protocol settings a
// preset fixes, and how the prediction is imported.

#include "cli/evaluate_pose_command.h"
#include "cli/setting_overlay.h"
#include "evaluate/pose_evaluation.h"
#include "evaluate/pose_presets.h"

#include <string>

namespace CLI {
class App;
}

namespace idvo::cli {

struct PoseFlags {
  evaluate::PoseEvalOptions options;
  PoseOutputs outputs;
  std::string gt_format = "auto";
  std::string pred_format = "auto";
  std::string association = "evo";
  std::string alignment = "sim3";
  std::string delta_unit = "frames";
  std::string rpe_pairs_from = "estimate";
  std::string kitti_precision = "float64";
  std::string yaw_axis = "y";
  std::string up_axis = "y";
  std::string kitti_align = "no";
  std::string preset;
  // Import flags (evaluate::PredictionImport).
  std::string relative;  // empty: absolute poses
  std::string quaternion_order = "xyzw";
  std::string relative_direction = "i-from-next";
  std::string time_unit = "auto";
  std::string extrinsic_side = "conjugate";

  // The options as run: the preset's settings, refined by every setting flag given.
  evaluate::PoseEvalOptions Effective(const SettingOverlay<PoseFlags>& overlay) const {
    if (preset.empty()) return Resolve();
    PoseFlags effective = *this;
    effective.options = Resolve();
    evaluate::ApplyPosePreset(preset, &effective.options);
    // The string flags of the preset's settings, so Resolve() below keeps them.
    effective.SetStringsFrom(effective.options);
    overlay.Apply(*this, &effective);
    evaluate::PoseEvalOptions result = effective.Resolve();
    result.preset = preset;
    return result;
  }

  void SetStringsFrom(const evaluate::PoseEvalOptions& o) {
    association = EnumName(o.association);
    alignment = EnumName(o.alignment);
    delta_unit = EnumName(o.rpe.unit);
    rpe_pairs_from = EnumName(o.rpe.path);
    kitti_precision = EnumName(o.kitti.precision);
    kitti_align = o.kitti.aligned ? "yes" : "no";
    yaw_axis = EnumName(o.smoothness.yaw_axis);
    up_axis = EnumName(o.align.up_axis);
  }

  evaluate::PoseEvalOptions Resolve() const {
    evaluate::PoseEvalOptions o = options;
    o.gt_format = evaluate::ParseFormatName(gt_format);
    o.pred_format = evaluate::ParseFormatName(pred_format);
    o.association = evaluate::ParseAssociationName(association);
    o.alignment = evaluate::ParseAlignmentName(alignment);
    o.rpe.unit = evaluate::ParseDeltaUnitName(delta_unit);
    o.rpe.path = ParseEnum<evaluate::RpePath>(rpe_pairs_from, "--rpe-pairs-from");
    o.kitti.precision = ParseEnum<evaluate::KittiPrecision>(kitti_precision, "--kitti-precision");
    o.smoothness.yaw_axis = ParseEnum<Axis>(yaw_axis, "--yaw-axis");
    o.align.up_axis = ParseEnum<Axis>(up_axis, "--up-axis");
    o.kitti.aligned = kitti_align == "yes";
    o.import.relative = !relative.empty();
    if (o.import.relative) {
      o.import.relative_format.rotation = evaluate::ParseRotationFormName(relative);
    }
    o.import.relative_format.quaternion_wxyz = quaternion_order == "wxyz";
    o.import.relative_format.direction = relative_direction == "next-from-i"
                                             ? evaluate::RelativeDirection::kNextFromCurrent
                                             : evaluate::RelativeDirection::kCurrentFromNext;
    o.import.time_unit = evaluate::ParseTimeUnitName(time_unit);
    o.import.extrinsic_side = evaluate::ParseExtrinsicSideName(extrinsic_side);
    return o;
  }
};

// --preset and every setting flag (groups "Protocol", "Metrics", "Timestamp association").
void AddPoseSettingFlags(CLI::App* cmd, PoseFlags* flags, SettingOverlay<PoseFlags>* overlay);
// --relative, --time-unit, --interpolate, --extrinsic and their options.
void AddPoseImportFlags(CLI::App* cmd, PoseFlags* flags);
// The groups whose flags a preset fixes (for SettingOverlay::CheckCovers).
inline const std::vector<std::string>& PoseSettingGroups() {
  static const std::vector<std::string> groups = {"Metrics", "Timestamp association (TUM files)"};
  return groups;
}

}  // namespace idvo::cli
