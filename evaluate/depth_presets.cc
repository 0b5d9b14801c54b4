#include "evaluate/depth_presets.h"

#include "common/error.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "evaluate/preset_table.h"

namespace idvo::evaluate {
namespace {

void ResetSettings(DepthEvalOptions* o) {
  const DepthEvalOptions defaults;
  o->resize = defaults.resize;
  o->projection = defaults.projection;
  o->metrics = defaults.metrics;
}

void EigenGargMedian(DepthEvalOptions* /*o*/) {}  // the protocol as published: the defaults
void EigenGargMedianCap50(DepthEvalOptions* o) { o->metrics.max_depth_m = 50.0; }
void EigenCropMedian(DepthEvalOptions* o) { o->metrics.crop = DepthCrop::kEigen; }
void SfmLearner(DepthEvalOptions* o) { o->projection.duplicates = DuplicatePoints::kSfmLearner; }

void Monodepth2(DepthEvalOptions* o) {
  // export_gt_depths.py: generate_depth_map(..., vel_depth=True) with the same sub2ind
  // duplicate handling as SfMLearner; evaluate_depth.py resizes the disparity, then inverts.
  o->projection.duplicates = DuplicatePoints::kSfmLearner;
  o->resize = DepthResize::kDisparity;
}

void Monodepth2Stereo(DepthEvalOptions* o) {
  Monodepth2(o);
  o->metrics.scaling = DepthScaling::kFixed;  // --eval_stereo: no median scaling, ...
  o->metrics.fixed_scale = 5.4;               // ... STEREO_SCALE_FACTOR (baseline 0.54 m / 0.1)
}

}  // namespace

const std::vector<DepthPreset>& DepthPresets() {
  static const std::vector<DepthPreset> presets = {
      {"eigen-garg-median",
       "the published Eigen-split protocol (SfMLearner eval_depth.py and the paper's Table 3): "
       "velodyne-x ground truth, MATLAB pixel offset, nearest point per pixel, depth resized, "
       "Garg crop, 1e-3 < gt < 80 m, per-image median scaling",
       EigenGargMedian},
      {"eigen-garg-median-cap50", "as eigen-garg-median with the 50 m cap of Garg et al.",
       EigenGargMedianCap50},
      {"eigen-crop-median", "as eigen-garg-median with the crop of Eigen et al. (2014)",
       EigenCropMedian},
      {"sfmlearner",
       "as eigen-garg-median with the ground truth of SfMLearner's code bit for bit (its sub2ind "
       "duplicate handling; differs in image columns 0 and W-1)",
       SfmLearner},
      {"monodepth2",
       "monodepth2's evaluate_depth.py --eval_mono on its gt_depths.npz: the disparity resized "
       "then inverted (give --disparity), SfMLearner's duplicate handling, Garg crop, 80 m, "
       "median scaling",
       Monodepth2},
      {"monodepth2-stereo",
       "monodepth2's --eval_stereo: as monodepth2, no median scaling, the fixed factor 5.4",
       Monodepth2Stereo},
  };
  return presets;
}

void ApplyDepthPreset(const std::string& name, DepthEvalOptions* options) {
  ApplyNamedPreset(DepthPresets(), "depth", name, ResetSettings, options);
}

// "median", "none" or "fixed:S" (the fixed scaling carries its factor).
std::string DepthScalingText(const DepthMetricOptions& m) {
  const std::string name = EnumName(m.scaling);
  return m.scaling == DepthScaling::kFixed ? name + ":" + FormatNumber(m.fixed_scale) : name;
}

void ParseDepthScaling(const std::string& text, DepthMetricOptions* m) {
  const std::string fixed = EnumName(DepthScaling::kFixed) + ":";
  if (text.rfind(fixed, 0) == 0 && TryParseDouble(text.substr(fixed.size()), &m->fixed_scale)) {
    m->scaling = DepthScaling::kFixed;
    return;
  }
  const std::optional<DepthScaling> plain = EnumFromName<DepthScaling>(text);
  if (!plain || *plain == DepthScaling::kFixed)
    throw InputError("--scaling: expected median, none or fixed:S, found \"" + text + "\"");
  m->scaling = *plain;
}

std::string DepthSettingsLine(const DepthEvalOptions& o) {
  return std::string("idvo ") + kVersion + " preset=" + (o.preset.empty() ? "none" : o.preset) +
         " gt_value=" + EnumName(o.projection.value) +
         " pixel_offset=" + std::to_string(o.projection.pixel_offset) +
         " gt_duplicates=" + EnumName(o.projection.duplicates) +
         " input=" + (o.disparity ? "disparity" : "depth") + " resize=" + EnumName(o.resize) +
         " crop=" + EnumName(o.metrics.crop) +
         " min_depth_m=" + FormatNumber(o.metrics.min_depth_m) +
         " max_depth_m=" + FormatNumber(o.metrics.max_depth_m) +
         " scaling=" + DepthScalingText(o.metrics) + (o.leakage.empty() ? "" : " leakage=flagged");
}

}  // namespace idvo::evaluate
