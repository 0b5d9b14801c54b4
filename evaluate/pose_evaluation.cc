#include "evaluate/pose_evaluation.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "evaluate/trajectory_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace idvo::evaluate {

void PoseEvalOptions::Check() const {
  const bool single = !gt_path.empty() || !pred_path.empty();
  const bool multi = !gt_dir.empty() || !pred_dir.empty() || !sequences.empty();
  if (!inputs.empty()) {
    if (single || multi) {
      throw InputError("give either a list of inputs or --gt/--gt-dir, not both");
    }
    if (!times_dir.empty() || !times_path.empty()) {
      throw InputError("the times of listed inputs are given per input");
    }
    return CheckSettings();
  }
  if (single && multi) {
    throw InputError("give either --gt/--pred or --gt-dir/--pred-dir/--sequences, not both");
  }
  if (single && (gt_path.empty() || pred_path.empty())) {
    throw InputError("--gt and --pred must be given together");
  }
  if (multi && (gt_dir.empty() || pred_dir.empty() || sequences.empty())) {
    throw InputError("--gt-dir, --pred-dir and --sequences must be given together");
  }
  if (!single && !multi) throw InputError("nothing to evaluate: give --gt and --pred");
  if (!times_path.empty() && multi) {
    throw InputError("--times is for one sequence; use --times-dir");
  }
  CheckSettings();
}

void PoseEvalOptions::CheckSettings() const {
  CheckFields(*this);  // the ranges, and the Euler order
  if (import.relative) {
    if (pred_format != TrajectoryFormat::kAuto && pred_format != TrajectoryFormat::kKitti) {
      throw InputError("--relative reads lines of relative motion; --format " +
                       EnumName(pred_format) + " does not apply");
    }
    if (import.interpolate) {
      throw InputError("--interpolate needs timestamped (TUM) predictions, not --relative");
    }
  }
  if (!import.extrinsic.empty()) ParseExtrinsic(import.extrinsic);  // a bad one fails first
  if (rpe.unit == DeltaUnit::kFrames && rpe.delta != std::floor(rpe.delta)) {
    throw InputError("--delta must be a whole number of frames with --delta-unit frames");
  }
  if (rpe.all_pairs && rpe.unit != DeltaUnit::kFrames) {
    throw InputError("--all-pairs is supported with --delta-unit frames only");
  }
  if (kitti.lengths_m.empty()) throw InputError("--lengths must list at least one length");
  for (double length : kitti.lengths_m) {
    if (!(length > 0)) {
      throw InputError("--lengths must be positive, found " + FormatNumber(length));
    }
  }
}

std::string SnippetAteProtocol(const SnippetAteResult& result) {
  const std::string w = std::to_string(result.window);
  std::string text = "sfmlearner-ate" + w + ": windows of " + w +
                     " frames in the window's first frame, offset to the first position, one "
                     "least-squares scale over all " +
                     w + " positions, sqrt(sum |e|^2)/" + w +
                     "; mean and std (ddof 0) over windows; ";
  if (result.source == SnippetAteSource::kSnippetsVsSnippets) {
    text =
        "sfmlearner-ate (eval_pose.py): snippet files paired by name, lines associated by "
        "stamp (tum-greedy, < max diff), offset to the first position, one scale, "
        "sqrt(sum |e|^2)/matches; mean and std (ddof 0); ";
  }
  return text + "source " + EnumName(result.source);
}

std::string ApeProtocol(const ApeResult& result) {
  return std::string(result.alignment == Alignment::kYaw ? "evo-ape: 4-DoF alignment "
                                                         : "evo-ape: Umeyama alignment ") +
         AlignOptionsText(result.alignment, result.align_options) +
         " on positions; translation |p_est - p_ref| (m), rotation angle of R_ref^T R_est via "
         "the SO(3) log (deg); std ddof 0";
}

std::string RpeProtocol(const RpeResult& result) {
  const RpeOptions& o = result.options;
  std::string text = "evo-rpe: E = inv(inv(G_i) G_j) inv(P_i) P_j, delta " + FormatNumber(o.delta) +
                     " " + EnumName(o.unit) + ", ";
  if (o.unit == DeltaUnit::kFrames) {
    text += o.all_pairs ? "all pairs (i, i+d)" : "consecutive pairs (0,d), (d,2d), ...";
  } else {
    text +=
        std::string("pairs from the path of the ") + EnumName(o.path) + " (evo default: estimate)";
  }
  return text + "; estimate aligned as for APE";
}

std::string KittiProtocol(const KittiOptions& options) {
  std::string lengths;
  for (double l : options.lengths_m) lengths += (lengths.empty() ? "" : ",") + FormatNumber(l);
  return "kitti-devkit: lengths " + lengths + " m, start every " +
         std::to_string(options.step_frames) + " frames, end = first frame with path > start + " +
         "length, E = inv(inv(P_s) P_e) inv(G_s) G_e, " +
         (options.aligned ? "estimate aligned as for the APE first (kitti-odom-eval --align)"
                          : "no alignment") +
         ", segments pooled; " +
         (options.precision == KittiPrecision::kFloat32 ? "float32 as the official C++ code"
                                                        : "float64 (the official code "
                                                          "uses float32: ~5th-6th digit)");
}

std::string SmoothnessProtocol(const SmoothnessOptions& options) {
  return std::string("idvo-smoothness-1: speed |dp|/dt and yaw rate (camera ") +
         EnumName(options.yaw_axis) +
         " axis) per frame from real time steps, prediction scaled by the APE alignment scale; "
         "roughness = RMS of the second difference of speed; shares of |a| > " +
         FormatNumber(options.accel_limit_mps2) + " m/s^2 and |j| > " +
         FormatNumber(options.jerk_limit_mps3) + " m/s^3";
}

namespace {

// KITTI odometry layout: <root>/poses/NN.txt next to <root>/sequences/NN/times.txt.
std::string DiscoverTimes(const std::string& gt_path) {
  const fs::path gt(gt_path);
  if (gt.parent_path().filename() != "poses") return "";
  const fs::path candidate = gt.parent_path().parent_path() / "sequences" / gt.stem() / "times.txt";
  std::error_code ec;
  return fs::is_regular_file(candidate, ec) ? candidate.string() : "";
}

std::vector<SequenceSource> ResolveInputs(const PoseEvalOptions& options) {
  std::vector<SequenceSource> inputs;
  std::error_code ec;
  for (const auto& listed : options.inputs) {
    SequenceSource in;
    in.name = listed.name;
    in.gt_path = listed.gt_path;
    in.pred_path = listed.pred_path;
    in.times_path = listed.times_path.empty() ? DiscoverTimes(in.gt_path) : listed.times_path;
    inputs.push_back(in);
  }
  if (!inputs.empty()) return inputs;
  if (!options.gt_path.empty()) {
    SequenceSource in;
    in.name = options.name.empty() ? fs::path(options.gt_path).stem().string() : options.name;
    in.gt_path = options.gt_path;
    in.pred_path = options.pred_path;
    in.times_path = options.times_path.empty() ? DiscoverTimes(in.gt_path) : options.times_path;
    inputs.push_back(in);
    return inputs;
  }
  for (const std::string& seq : options.sequences) {
    SequenceSource in;
    in.name = seq;
    in.gt_path = (fs::path(options.gt_dir) / (seq + ".txt")).string();
    const fs::path pred_file = fs::path(options.pred_dir) / (seq + ".txt");
    const fs::path pred_folder = fs::path(options.pred_dir) / seq;
    in.pred_path = fs::exists(pred_file, ec) || !fs::is_directory(pred_folder, ec)
                       ? pred_file.string()
                       : pred_folder.string();
    if (!options.times_dir.empty()) {
      const fs::path nested = fs::path(options.times_dir) / seq / "times.txt";
      const fs::path flat = fs::path(options.times_dir) / (seq + ".txt");
      if (fs::is_regular_file(nested, ec)) {
        in.times_path = nested.string();
      } else if (fs::is_regular_file(flat, ec)) {
        in.times_path = flat.string();
      } else {
        throw InputError(options.times_dir, 0,
                         "has no times for sequence " + seq + " (expected " + nested.string() +
                             " or " + flat.string() + ")");
      }
    } else {
      in.times_path = DiscoverTimes(in.gt_path);
    }
    inputs.push_back(in);
  }
  return inputs;
}

// Runs one metric; a metric that cannot be computed for this input (too few poses, a delta
// that yields no pair) is recorded as not applicable, with a warning, instead of failing the
// whole evaluation.
template <typename Fn>
void TryMetric(SequenceReport* report, const std::string& metric, Fn&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    report->not_applicable[metric] = e.what();
    LogWarning(report->name + ": " + metric + " not computed: " + e.what());
  }
}

// The devkit's segments of every sequence, pooled (one list per variant).
struct PooledSegments {
  std::vector<KittiSegment> segments;
  size_t skipped = 0;
};

const char* const kSnippetOnly = "the prediction is a snippet folder, not a full trajectory";

void MarkFullTrajectoryMetricsNotApplicable(SequenceReport* report) {
  for (const char* m : {"ape", "rpe", "kitti", "smoothness"}) {
    report->not_applicable[m] = kSnippetOnly;
  }
}

// A snippet-folder ground truth: only the snippet ATE, against a snippet-folder prediction.
void EvaluateSnippetsVsSnippets(const SequenceSource& input, const PoseEvalOptions& options,
                                SequenceReport* report) {
  if (report->pred.format != TrajectoryFormat::kSnippets) {
    throw InputError(input.gt_path, 0,
                     "is a snippet folder; a snippet-folder ground truth needs a snippet-folder "
                     "prediction (or give the full ground-truth trajectory)");
  }
  const SnippetSet gt = ReadSnippetFolder(input.gt_path);
  const SnippetSet pred = ReadSnippetFolder(input.pred_path);
  report->gt.poses = gt.snippets.size();
  report->pred.poses = pred.snippets.size();
  report->matching = "snippet file name";
  report->times = {TimeStepSource::kTumStamps, "", 0.0};
  report->snippet_ate = SnippetAteSnippetsVsSnippets(gt, pred, options.max_time_diff_s);
  MarkFullTrajectoryMetricsNotApplicable(report);
}

// The times.txt of a ground truth of `poses` poses.
std::vector<double> ReadTimesFor(const SequenceSource& input, size_t poses) {
  std::vector<double> times = ReadTimes(input.times_path);
  if (times.size() != poses) {
    throw InputError(input.times_path, 0,
                     "has " + std::to_string(times.size()) + " times but the ground truth " +
                         input.gt_path + " has " + std::to_string(poses) +
                         " poses (expected one time per pose)");
  }
  return times;
}

// The ground truth with its time steps: TUM stamps, a times.txt, or the fixed frame period.
// A trajectory given in memory is shared, not copied, unless a times.txt is added to it.
std::shared_ptr<const Trajectory> ReadGroundTruth(const SequenceSource& input,
                                                  const PoseEvalOptions& options,
                                                  SequenceReport* report) {
  std::shared_ptr<const Trajectory> gt = input.gt;
  if (!gt) {
    uint64_t hash = 0;  // read once: parsed and hashed
    Trajectory read = ReadTrajectory(input.gt_path, report->gt.format, &hash);
    report->gt.fingerprint = FingerprintText(hash);
    if (read.format != TrajectoryFormat::kTum && !input.times_path.empty()) {
      read.timestamps_s = ReadTimesFor(input, read.size());  // recorded as times.txt below
    }
    gt = std::make_shared<const Trajectory>(std::move(read));
  }
  report->gt.poses = gt->size();
  if (report->gt.format == TrajectoryFormat::kTum) {
    report->times = {TimeStepSource::kTumStamps, "", 0.0};
  } else if (!gt->timestamps_s.empty()) {  // a times.txt, or a trajectory in memory with its times
    report->times = {TimeStepSource::kTimesTxt, input.times_path, 0.0};
  } else if (!input.times_path.empty()) {
    auto timed = std::make_shared<Trajectory>(*gt);
    timed->timestamps_s = ReadTimesFor(input, gt->size());
    gt = std::move(timed);
    report->times = {TimeStepSource::kTimesTxt, input.times_path, 0.0};
  } else {
    report->times = {TimeStepSource::kFixedPeriod, "", options.default_frame_period_s};
  }
  return gt;
}

// The import's extrinsic, when it has one, applied to the prediction and noted.
void ApplyImportedExtrinsic(const PredictionImport& import, Trajectory* pred,
                            std::vector<std::string>* notes) {
  if (import.extrinsic.empty()) return;
  ApplyExtrinsic(pred, ParseExtrinsic(import.extrinsic), import.extrinsic_side);
  notes->push_back("extrinsic " + import.extrinsic + " applied (" +
                   EnumName(import.extrinsic_side) + ")");
}

// The prediction as imported: relative lines chained, the extrinsic applied (a trajectory
// given in memory is shared unless the extrinsic changes it).
std::shared_ptr<const Trajectory> ReadPrediction(const SequenceSource& input,
                                                 const PredictionImport& import,
                                                 SequenceReport* report) {
  std::shared_ptr<const Trajectory> pred = input.pred;
  if (!pred) {
    pred = std::make_shared<const Trajectory>(
        ImportPrediction(input.pred_path, report->pred.format, import, &report->import_notes));
  } else if (!import.extrinsic.empty()) {
    auto moved = std::make_shared<Trajectory>(*pred);
    ApplyImportedExtrinsic(import, moved.get(), &report->import_notes);
    pred = std::move(moved);
  }
  report->pred.poses = pred->size();
  return pred;
}

// A TUM prediction paired by stamp: its unit resolved, interpolated if asked, associated.
PosePairs PairByTime(const Trajectory& gt, const Trajectory& given, const PoseEvalOptions& options,
                     SequenceReport* report) {
  const PredictionImport& import = options.import;
  TimeUnit unit = import.time_unit;
  if (unit == TimeUnit::kAuto) {
    const TimeUnitChoice choice = gt.timestamps_s.empty()
                                      ? TimeUnitChoice{TimeUnit::kSeconds, "no ground-truth stamps"}
                                      : DetectTimeUnit(given.timestamps_s, gt.timestamps_s);
    unit = choice.unit;
    if (unit != TimeUnit::kSeconds) {
      report->import_notes.push_back("stamps in " + EnumName(unit) + ": " + choice.reason);
      LogInfo(report->name + ": prediction stamps in " + EnumName(unit) + " (" + choice.reason +
              ")");
    }
  }
  report->pred_time_unit = EnumName(unit);
  // A copy only when the stamps or the poses change.
  Trajectory changed;
  const Trajectory* pred = &given;
  if (unit != TimeUnit::kSeconds) {
    changed = given;
    ConvertStamps(&changed, unit);
    pred = &changed;
  }
  if (import.interpolate) {
    if (gt.timestamps_s.empty()) {
      throw InputError(gt.path, 0,
                       "has no timestamps to interpolate the prediction at (give --times)");
    }
    std::vector<double> stamps = gt.timestamps_s;
    for (double& t : stamps) t -= options.time_offset_s;  // into the prediction's clock
    changed = InterpolateAt(*pred, stamps, gt.frame_ids);
    pred = &changed;
    report->import_notes.push_back(
        "interpolated at " + std::to_string(pred->size()) +
        " ground-truth stamps inside the estimate's time range (translation linear, rotation "
        "SLERP)");
  }
  PosePairs pairs;
  try {
    pairs =
        MatchByTime(gt, *pred, options.association, options.max_time_diff_s, options.time_offset_s);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + "; " +
                     DiagnoseNoMatch(gt.timestamps_s, pred->timestamps_s, options.max_time_diff_s,
                                     options.time_offset_s));
  }
  if (2 * pairs.size() < std::min(gt.size(), pred->size())) {
    LogWarning(report->name + ": only " + std::to_string(pairs.size()) + " of " +
               std::to_string(pred->size()) + " predicted poses pair with the ground truth; " +
               DiagnoseNoMatch(gt.timestamps_s, pred->timestamps_s, options.max_time_diff_s,
                               options.time_offset_s));
  }
  return pairs;
}

// A KITTI prediction paired by frame id (or line, for 12 columns: the counts must agree).
PosePairs PairByFrame(const Trajectory& gt, const Trajectory& pred,
                      const PoseEvalOptions& options) {
  if (options.import.interpolate) {
    throw InputError(pred.path, 0,
                     "has no timestamps to interpolate (--interpolate needs a TUM prediction)");
  }
  if (gt.format == TrajectoryFormat::kTum) {
    throw InputError(pred.path, 0,
                     "is a KITTI trajectory without timestamps but the ground truth " + gt.path +
                         " is TUM; write the prediction in TUM format");
  }
  if (pred.format == TrajectoryFormat::kKitti && gt.size() != pred.size()) {
    throw InputError(pred.path, 0,
                     "has " + std::to_string(pred.size()) + " poses but the ground truth " +
                         gt.path + " has " + std::to_string(gt.size()) + ": " +
                         DiagnoseCountMismatch(gt.size(), pred.size()));
  }
  return MatchByFrame(gt, pred);
}

// How the poses were paired, and the time of each pair.
void RecordPairs(const PosePairs& pairs, const PoseEvalOptions& options, SequenceReport* report) {
  report->matching = pairs.method;
  report->pair_frame_ids = pairs.frame_ids;
  if (pairs.timestamps_s.empty()) {
    report->pair_times_s.resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      report->pair_times_s[k] =
          static_cast<double>(pairs.gt_index[k]) * options.default_frame_period_s;
    }
  } else {
    report->pair_times_s = pairs.timestamps_s;
  }
}

// APE (and the positions shown in the report) and RPE. Returns the prediction aligned as for
// the APE, empty when the APE could not be computed.
std::vector<Pose> AddApeAndRpe(const PosePairs& pairs, const PoseEvalOptions& options,
                               bool with_rpe, SequenceReport* report) {
  std::vector<Pose> aligned;
  TryMetric(report, "ape", [&] {
    report->ape = ComputeApe(pairs.gt, pairs.pred, options.alignment, options.align);
    aligned = ApplySimilarity(report->ape->transform, pairs.pred);
    if (options.alignment != Alignment::kNone) {
      report->ape_unaligned = ComputeApe(pairs.gt, pairs.pred, Alignment::kNone, {});
    }
  });
  if (!with_rpe) return aligned;
  const std::vector<Pose>& shown = report->ape ? aligned : pairs.pred;
  report->gt_positions.reserve(pairs.size());
  report->pred_positions.reserve(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    report->gt_positions.push_back(pairs.gt[k].block<3, 1>(0, 3));
    report->pred_positions.push_back(shown[k].block<3, 1>(0, 3));
  }
  if (report->ape) {
    TryMetric(report, "rpe", [&] {
      report->rpe = ComputeRpe(pairs.gt, aligned, options.rpe);
      if (report->ape_unaligned) {
        report->rpe_unaligned = ComputeRpe(pairs.gt, pairs.pred, options.rpe);
      }
    });
  } else {
    report->not_applicable["rpe"] = "needs the APE alignment";
  }
  return aligned;
}

// The devkit's t_rel / r_rel, on the estimate as given or aligned as for the APE.
void AddKitti(const Trajectory& gt, const PosePairs& pairs, const std::vector<Pose>& aligned,
              const PoseEvalOptions& options, SequenceReport* report, PooledSegments* pooled,
              PooledSegments* pooled_unaligned) {
  const auto devkit = [&](const PosePairs& scored, PooledSegments* pool) {
    size_t skipped = 0;
    std::vector<KittiSegment> segments =
        KittiSegments(gt.world_from_cam, scored, options.kitti, &skipped);
    pool->segments.insert(pool->segments.end(), segments.begin(), segments.end());
    pool->skipped += skipped;
    return SummarizeKitti(std::move(segments), skipped, options.kitti);
  };
  if (!options.kitti.aligned) {
    TryMetric(report, "kitti", [&] { report->kitti = devkit(pairs, pooled); });
  } else if (!report->ape) {
    report->not_applicable["kitti"] = "needs the APE alignment (kitti aligned)";
  } else {
    TryMetric(report, "kitti", [&] {
      PosePairs scored = pairs;
      scored.pred = aligned;
      report->kitti = devkit(scored, pooled);
      report->kitti_unaligned = devkit(pairs, pooled_unaligned);
    });
  }
}

void AddSmoothness(const PosePairs& pairs, const PoseEvalOptions& options, SequenceReport* report) {
  // Pairs must be strictly increasing in time for derivatives (an evo-nearest association
  // can use a ground-truth stamp twice).
  bool increasing = true;
  for (size_t k = 1; k < report->pair_times_s.size(); ++k) {
    increasing = increasing && report->pair_times_s[k] > report->pair_times_s[k - 1];
  }
  if (!increasing) {
    report->not_applicable["smoothness"] =
        "paired times are not strictly increasing (a ground-truth stamp was paired twice)";
    return;
  }
  const double scale = report->ape ? report->ape->transform.scale : 1.0;
  TryMetric(report, "smoothness", [&] {
    report->smoothness =
        ComputeSmoothness(pairs.gt, pairs.pred, report->pair_times_s, scale, options.smoothness);
  });
}

// A full ground truth and prediction, read: paired, then every metric family asked for.
void ScoreSequence(const Trajectory& gt, const Trajectory& pred, const PoseEvalOptions& options,
                   SequenceReport* report, PooledSegments* pooled,
                   PooledSegments* pooled_unaligned) {
  const MetricFamilies& families = options.families;
  const PosePairs pairs = pred.format == TrajectoryFormat::kTum
                              ? PairByTime(gt, pred, options, report)
                              : PairByFrame(gt, pred, options);
  RecordPairs(pairs, options, report);
  if (families.snippet_ate) {
    report->snippet_ate = SnippetAteFromPairs(pairs, gt.frame_ids, options.window);
  }
  // The devkit's aligned variant and the smoothness scale need the APE's alignment.
  const bool ape = families.ape_rpe || (families.kitti && options.kitti.aligned) ||
                   (families.smoothness && options.alignment != Alignment::kNone);
  std::vector<Pose> aligned;
  if (ape) aligned = AddApeAndRpe(pairs, options, families.ape_rpe, report);
  if (families.kitti) AddKitti(gt, pairs, aligned, options, report, pooled, pooled_unaligned);
  if (families.smoothness) AddSmoothness(pairs, options, report);
  if (!families.ape_rpe) {
    report->ape.reset();
    report->ape_unaligned.reset();
    report->not_applicable.erase("ape");
  }
}

// One sequence: read, import, pair, then every metric family that applies.
SequenceReport EvaluateSequence(const SequenceSource& input, const PoseEvalOptions& options,
                                PooledSegments* pooled, PooledSegments* pooled_unaligned) {
  SequenceReport report;
  report.name = input.name;
  if (input.gt) CheckTrajectory(*input.gt);
  if (input.pred) CheckTrajectory(*input.pred);
  if (input.pred && options.import.relative) {
    throw InputError(input.pred_path, 0,
                     "is a trajectory in memory: the relative form applies to reading a file "
                     "(give its path, or chain the motions first)");
  }
  const TrajectoryFormat gt_format = input.gt ? input.gt->format
                                     : options.gt_format == TrajectoryFormat::kAuto
                                         ? DetectFormat(input.gt_path)
                                         : options.gt_format;
  const TrajectoryFormat pred_format = input.pred                ? input.pred->format
                                       : options.import.relative ? TrajectoryFormat::kKitti
                                       : options.pred_format == TrajectoryFormat::kAuto
                                           ? DetectFormat(input.pred_path)
                                           : options.pred_format;
  report.gt = {input.gt_path, gt_format, 0, ""};
  report.pred = {input.pred_path, pred_format, 0, ""};
  if (gt_format == TrajectoryFormat::kSnippets) {
    EvaluateSnippetsVsSnippets(input, options, &report);
    return report;
  }
  const std::shared_ptr<const Trajectory> gt = ReadGroundTruth(input, options, &report);
  if (pred_format == TrajectoryFormat::kSnippets) {
    const SnippetSet pred = ReadSnippetFolder(input.pred_path);
    report.pred.poses = pred.snippets.size();
    report.matching = "snippet first frame (file name) + line";
    report.snippet_ate = SnippetAteFromSnippets(*gt, pred, options.window);
    MarkFullTrajectoryMetricsNotApplicable(&report);
    return report;
  }
  const std::shared_ptr<const Trajectory> pred = ReadPrediction(input, options.import, &report);
  ScoreSequence(*gt, *pred, options, &report, pooled, pooled_unaligned);
  return report;
}

// The pooled snippet ATE and devkit figures over every sequence of `report`.
void Pool(PooledSegments* pooled_segments, PooledSegments* pooled_unaligned, PoseReport* report) {
  SnippetAteResult pooled_ate;
  bool any_ate = false;
  for (const SequenceReport& seq : report->sequences) {
    if (!seq.snippet_ate) continue;
    if (!any_ate) {
      pooled_ate.window = seq.snippet_ate->window;
      pooled_ate.source = seq.snippet_ate->source;
    } else if (pooled_ate.source != seq.snippet_ate->source) {
      pooled_ate.source = SnippetAteSource::kMixed;
    }
    any_ate = true;
    pooled_ate.windows.insert(pooled_ate.windows.end(), seq.snippet_ate->windows.begin(),
                              seq.snippet_ate->windows.end());
    pooled_ate.skipped += seq.snippet_ate->skipped;
  }
  if (any_ate) {
    Summarize(&pooled_ate);
    report->pooled_snippet_ate = std::move(pooled_ate);
  }
  bool any_kitti = false;
  bool any_unaligned = false;
  for (const auto& seq : report->sequences) {
    any_kitti = any_kitti || seq.kitti.has_value();
    any_unaligned = any_unaligned || seq.kitti_unaligned.has_value();
  }
  const KittiOptions& kitti = report->options.kitti;
  if (any_kitti) {
    report->pooled_kitti =
        SummarizeKitti(std::move(pooled_segments->segments), pooled_segments->skipped, kitti);
  }
  if (any_unaligned) {
    KittiOptions unaligned = kitti;
    unaligned.aligned = false;
    report->pooled_kitti_unaligned =
        SummarizeKitti(std::move(pooled_unaligned->segments), pooled_unaligned->skipped, unaligned);
  }
}

}  // namespace

std::string Fingerprint(std::string_view bytes) {
  return FingerprintText(Fnv1a64(kFnv1a64Basis, bytes));
}

std::string FingerprintText(uint64_t fnv1a64) {
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(fnv1a64));  // NOLINT
  return hex;
}

std::vector<std::string> SequenceNames(const PoseEvalOptions& options) {
  std::vector<std::string> names;
  for (const SequenceSource& input : ResolveInputs(options)) names.push_back(input.name);
  return names;
}

Trajectory ImportPrediction(const std::string& path, TrajectoryFormat format,
                            const PredictionImport& import, std::vector<std::string>* notes) {
  Trajectory pred = import.relative ? ReadRelativeTrajectory(path, import.relative_format)
                                    : ReadTrajectory(path, format);
  if (import.relative) {
    notes->push_back(RelativeFormatText(import.relative_format) + ": " +
                     std::to_string(pred.size() - 1) + " lines, " + std::to_string(pred.size()) +
                     " poses");
  }
  ApplyImportedExtrinsic(import, &pred, notes);
  return pred;
}

namespace {

PoseReport EvaluateSources(const PoseEvalOptions& options,
                           const std::vector<SequenceSource>& sources) {
  PoseReport report;
  report.options = options;
  PooledSegments pooled_segments;
  PooledSegments pooled_unaligned;
  for (const SequenceSource& input : sources) {
    report.sequences.push_back(
        EvaluateSequence(input, options, &pooled_segments, &pooled_unaligned));
  }
  Pool(&pooled_segments, &pooled_unaligned, &report);
  return report;
}

}  // namespace

PoseReport EvaluatePose(const PoseEvalOptions& options) {
  options.Check();
  return EvaluateSources(options, ResolveInputs(options));
}

PoseReport EvaluatePoseSources(const PoseEvalOptions& settings,
                               const std::vector<SequenceSource>& sources) {
  if (!settings.gt_path.empty() || !settings.pred_path.empty() || !settings.gt_dir.empty() ||
      !settings.pred_dir.empty() || !settings.sequences.empty() || !settings.inputs.empty() ||
      !settings.times_path.empty() || !settings.times_dir.empty()) {
    throw InputError("give the sequences as sources or in the options, not both");
  }
  if (sources.empty()) throw InputError("nothing to evaluate: no sequence given");
  settings.CheckSettings();
  std::vector<SequenceSource> resolved = sources;
  for (SequenceSource& source : resolved) {
    if (!source.gt && source.times_path.empty()) source.times_path = DiscoverTimes(source.gt_path);
  }
  return EvaluateSources(settings, resolved);
}

}  // namespace idvo::evaluate
