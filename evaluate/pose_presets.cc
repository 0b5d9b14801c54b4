#include "evaluate/pose_presets.h"

#include "common/error.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/preset_table.h"

namespace idvo::evaluate {
namespace {

// Every setting back to its default; the inputs (paths, formats, times, the time offset and
// the frame period of the data) are kept.
void ResetSettings(PoseEvalOptions* o) {
  const PoseEvalOptions defaults;
  o->association = defaults.association;
  o->max_time_diff_s = defaults.max_time_diff_s;
  o->window = defaults.window;
  o->alignment = defaults.alignment;
  o->align = defaults.align;
  o->rpe = defaults.rpe;
  o->kitti = defaults.kitti;
  o->smoothness = defaults.smoothness;
}

void KittiDevkit(PoseEvalOptions* o) {
  o->kitti.precision = KittiPrecision::kFloat32;  // the official C++ code's arithmetic
  o->kitti.aligned = false;
  o->alignment = Alignment::kNone;  // the devkit aligns nothing; APE and RPE follow it
}

void KittiOdomEval7Dof(PoseEvalOptions* o) {
  o->alignment = Alignment::kSim3;  // kitti-odom-eval --align 7dof: Umeyama Sim(3) on all poses
  o->kitti.aligned = true;
}

void SfmLearnerAte5(PoseEvalOptions* o) { o->window = 5; }

void EvoApe(PoseEvalOptions* o) { o->alignment = Alignment::kNone; }
void EvoApeSe3(PoseEvalOptions* o) { o->alignment = Alignment::kSe3; }
void EvoApeSim3(PoseEvalOptions* o) { o->alignment = Alignment::kSim3; }

void TumRgbdAte(PoseEvalOptions* o) {
  o->association = AssociationMethod::kTumGreedy;  // associate.py
  o->max_time_diff_s = 0.02;                       // associate.py --max_difference default
  o->alignment = Alignment::kSe3;                  // evaluate_ate.py: Horn, no scale
}

}  // namespace

const std::vector<PosePreset>& PosePresets() {
  static const std::vector<PosePreset> presets = {
      {"kitti-devkit",
       "the official KITTI odometry devkit (evaluate_odometry.cpp): lengths 100-800 m every 10 "
       "frames, float32 arithmetic, no alignment anywhere",
       KittiDevkit},
      {"kitti-odom-eval-7dof",
       "kitti-odom-eval --align 7dof (monocular methods): the estimate Sim(3)-aligned to the "
       "ground truth on all poses, then the devkit's segments in float64",
       KittiOdomEval7Dof},
      {"sfmlearner-ate5",
       "SfMLearner's eval_pose.py: 5-frame snippet ATE, one least-squares scale per window "
       "(snippet files paired by name, their lines greedily by stamp within 0.01 s)",
       SfmLearnerAte5},
      {"evo-ape", "evo_ape / evo_rpe without alignment, evo's nearest-stamp association", EvoApe},
      {"evo-ape-se3", "evo_ape -a: Umeyama SE(3) alignment on all poses", EvoApeSe3},
      {"evo-ape-sim3", "evo_ape -as: Umeyama Sim(3) alignment on all poses (monocular)",
       EvoApeSim3},
      {"tum-rgbd-ate",
       "the TUM RGB-D benchmark's evaluate_ate.py: greedy association within 0.02 s, SE(3) "
       "alignment without scale",
       TumRgbdAte},
  };
  return presets;
}

void ApplyPosePreset(const std::string& name, PoseEvalOptions* options) {
  ApplyNamedPreset(PosePresets(), "pose", name, ResetSettings, options);
}

std::string PoseSettingsLine(const PoseEvalOptions& o) {
  std::string lengths;
  for (double l : o.kitti.lengths_m) lengths += (lengths.empty() ? "" : ",") + FormatNumber(l);
  std::string line =
      std::string("idvo ") + kVersion + " preset=" + (o.preset.empty() ? "none" : o.preset) +
      " window=" + std::to_string(o.window) + " align=" + EnumName(o.alignment) +
      " align_first=" + std::to_string(o.align.first_n) + " up_axis=" + EnumName(o.align.up_axis) +
      " association=" + EnumName(o.association) +
      " max_time_diff_s=" + FormatNumber(o.max_time_diff_s) +
      " time_offset_s=" + FormatNumber(o.time_offset_s) +
      " rpe_delta=" + FormatNumber(o.rpe.delta) + EnumName(o.rpe.unit) +
      (o.rpe.all_pairs ? " rpe_all_pairs" : "") +
      (o.rpe.unit == DeltaUnit::kMeters ? std::string(" rpe_path=") + EnumName(o.rpe.path)
                                        : std::string()) +
      " kitti_lengths_m=" + lengths + " kitti_step=" + std::to_string(o.kitti.step_frames) +
      " kitti_precision=" + EnumName(o.kitti.precision) +
      " kitti_aligned=" + (o.kitti.aligned ? "yes" : "no") +
      " a_typ=" + FormatNumber(o.smoothness.accel_limit_mps2) +
      " j_typ=" + FormatNumber(o.smoothness.jerk_limit_mps3) +
      " yaw_axis=" + EnumName(o.smoothness.yaw_axis) + " time_unit=" + EnumName(o.import.time_unit);
  const PredictionImport& im = o.import;
  if (im.relative) {
    const RelativeFormat& f = im.relative_format;
    line += " relative=" + EnumName(f.rotation);
    if (f.rotation == RotationForm::kEuler) {
      line += ":" + f.euler_order + (f.degrees ? ":deg" : ":rad");
    }
    if (f.rotation == RotationForm::kQuaternion) line += ":" + EnumName(f.quaternion_order);
    line += f.direction == RelativeDirection::kCurrentFromNext ? " relative_direction=i_from_next"
                                                               : " relative_direction=next_from_i";
  }
  if (im.interpolate) line += " interpolate=linear+slerp";
  if (!im.extrinsic.empty()) {
    std::string spec = im.extrinsic;  // one token: spaces of a 12-number spec become commas
    for (char& c : spec) c = c == ' ' ? ',' : c;
    line += " extrinsic=" + spec + " extrinsic_side=" + EnumName(im.extrinsic_side);
  }
  if (!o.leakage.empty()) line += " leakage=flagged";
  return line;
}

}  // namespace idvo::evaluate
