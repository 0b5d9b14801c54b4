#pragma once

#include "evaluate/ape_rpe.h"
#include "evaluate/association.h"
#include "evaluate/kitti_odometry.h"
#include "evaluate/pose_import.h"
#include "evaluate/smoothness.h"
#include "evaluate/snippet_ate.h"
#include "evaluate/trajectory.h"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace idvo::evaluate {

// The groups of the flags in --help; a preset fixes the flags of the association and metrics
// groups (the inputs and the import are the user's).
inline constexpr const char* kPoseInputsGroup = "Inputs";
inline constexpr const char* kPoseAssociationGroup = "Timestamp association (TUM files)";
inline constexpr const char* kPoseMetricsGroup = "Metrics";
inline constexpr const char* kPoseImportGroup = "Import (how the prediction is read)";

// How the prediction's file is read (pose_import.h): learned-VO methods seldom write what the
// devkit reads. Recorded in the settings; the defaults read the file as it is.
struct PredictionImport {
  bool relative = false;                 // lines are relative motions i -> i+1, chained
  RelativeFormat relative_format;        // their rotation form and direction
  TimeUnit time_unit = TimeUnit::kAuto;  // of TUM stamps; auto: detected against the GT
  bool interpolate = false;  // the estimate at the ground truth's stamps (linear + SLERP)
  std::string extrinsic;     // 12 numbers or FILE:KEY; empty: none
  ExtrinsicSide extrinsic_side = ExtrinsicSide::kConjugate;

  // `relative` and the rotation form are set together by --relative FORM (cli/pose_flags.h), and
  // recorded together as RelativeFormatText's sentence (PoseSettingsJson).
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = PredictionImport;
    v(IDVO_FIELD(S, relative).NoFlag().NotRecorded());
    v(IDVO_FIELD(S, relative_format).NotRecorded());  // recorded as one sentence (below)
    v(IDVO_FIELD(S, time_unit)
          .Help(
              "Unit of the prediction's TUM stamps (auto: detected against the ground truth's and "
              "reported)"));
    v(IDVO_FIELD(S, interpolate)
          .Help("Interpolate the prediction at the ground truth's stamps (translation linear, "
                "rotation SLERP; off by default, recorded when used)"));
    v(IDVO_FIELD(S, extrinsic)
          .NullWhenEmpty()
          .Help("A fixed transform applied to the prediction: 12 numbers (row-major 3x4) or "
                "FILE:KEY of a KITTI calib file, e.g. calib.txt:Tr"));
    v(IDVO_FIELD(S, extrinsic_side)
          .Help("conjugate: E P inv(E) (KITTI Tr: camera poses from LiDAR poses); right: P E "
                "(body_from_cam); left: E P"));
  }
};

// Which metric families EvaluatePose computes (every one by default; the Python module's
// snippet_ate() and kitti_errors() ask for theirs only). A family left out is absent from the
// report, without a not-applicable reason.
struct MetricFamilies {
  bool snippet_ate = true;
  bool ape_rpe = true;  // and the positions of the frames CSV
  bool kitti = true;
  bool smoothness = true;
};

// Everything `idvo evaluate pose` needs; the CLI only binds flags to these fields.
struct PoseEvalOptions {
  std::string preset;   // the protocol preset the settings started from (empty: none)
  std::string leakage;  // "flagged: ..." when evaluated despite training-store overlap

  // Inputs: either one pair of files ...
  std::string gt_path;    // ground-truth trajectory (KITTI 12/13 or TUM), or a snippet folder
  std::string pred_path;  // predicted trajectory, or an SfMLearner snippet folder
  std::string name;       // sequence name in the report; default: the ground truth's file stem
  // ... or many sequences: <gt_dir>/<seq>.txt against <pred_dir>/<seq>.txt (or the snippet
  // folder <pred_dir>/<seq>/).
  std::string gt_dir;
  std::string pred_dir;
  std::vector<std::string> sequences;
  // ... or a list of named pairs (what `idvo evaluate batch` builds from its patterns).
  struct SequencePaths {
    std::string name, gt_path, pred_path, times_path;  // times_path may be empty
  };
  std::vector<SequencePaths> inputs;
  TrajectoryFormat gt_format = TrajectoryFormat::kAuto;  // detected from content by default
  TrajectoryFormat pred_format = TrajectoryFormat::kAuto;
  PredictionImport import;

  // Time steps of KITTI ground truth (TUM files carry their own stamps). Without these,
  // `<root>/sequences/<seq>/times.txt` is used when the ground truth is `<root>/poses/<seq>.txt`
  // (the KITTI odometry layout), else a fixed frame period.
  std::string times_path;               // times.txt of the single ground truth
  std::string times_dir;                // <dir>/<seq>/times.txt or <dir>/<seq>.txt
  double default_frame_period_s = 0.1;  // s; KITTI's 10 Hz

  // Pairing of timestamped (TUM) trajectories.
  AssociationMethod association = AssociationMethod::kEvoNearest;
  double max_time_diff_s = 0.01;  // s
  double time_offset_s = 0.0;     // s, added to the prediction's stamps

  int window = 5;                          // frames per snippet-ATE window (SfMLearner: 5)
  Alignment alignment = Alignment::kSim3;  // for APE, RPE and the smoothness scale
  AlignOptions align;                      // fit on the first n pairs; 4-DoF vertical axis
  RpeOptions rpe;
  KittiOptions kitti;
  SmoothnessOptions smoothness;
  MetricFamilies families;  // not a setting of the protocol: not recorded, no flag

  // Every field but `inputs` and `families` (set by `idvo evaluate batch`); the groups are those of
  // --help. The inputs are not recorded (the report names each sequence's files); the settings are.
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = PoseEvalOptions;
    v(IDVO_FIELD(S, preset).NoFlag().NullWhenEmpty());  // --preset is bound by the CLI
    v(IDVO_FIELD(S, leakage).NoFlag().NullWhenEmpty());
    const char* in = kPoseInputsGroup;
    v(IDVO_FIELD(S, gt_path)
          .Flag("--gt")
          .NotRecorded()
          .Group(in)
          .Help("Ground-truth trajectory (KITTI 12/13 columns, TUM) or snippet folder"));
    v(IDVO_FIELD(S, pred_path)
          .Flag("--pred")
          .NotRecorded()
          .Group(in)
          .Help("Predicted trajectory, or an SfMLearner snippet folder"));
    v(IDVO_FIELD(S, name).NotRecorded().Group(in).Help(
        "Sequence name in the report (default: the ground truth's file stem)"));
    v(IDVO_FIELD(S, gt_dir).NotRecorded().Group(in).Help(
        "Folder of ground truths <seq>.txt (e.g. KITTI dataset/poses)"));
    v(IDVO_FIELD(S, pred_dir)
          .NotRecorded()
          .Group(in)
          .Help("Folder of predictions <seq>.txt or snippet folders <seq>/"));
    v(IDVO_FIELD(S, sequences)
          .NotRecorded()
          .Group(in)
          .Help("Sequences to evaluate with --gt-dir, e.g. 09,10"));
    v(IDVO_FIELD(S, gt_format).Group(in).Help("Ground-truth format"));
    v(IDVO_FIELD(S, pred_format)
          .Flag("--format")
          .Group(in)
          .Help("Prediction format (auto: detected from content)"));
    v(IDVO_FIELD(S, times_path)
          .Flag("--times")
          .NotRecorded()
          .Group(in)
          .Help("times.txt of the ground truth (default: found next to KITTI poses/)"));
    v(IDVO_FIELD(S, times_dir)
          .NotRecorded()
          .Group(in)
          .Help("Folder with <seq>/times.txt or <seq>.txt (KITTI dataset/sequences)"));
    v(IDVO_FIELD(S, default_frame_period_s)
          .Flag("--dt")
          .Above(0.0)
          .Unit("s")
          .Group(in)
          .Help("Frame period when no times are known"));
    const char* match = kPoseAssociationGroup;
    v(IDVO_FIELD(S, association)
          .Group(match)
          .Help("evo: nearest stamp of the longer file; tum: greedy, closest first"));
    v(IDVO_FIELD(S, max_time_diff_s)
          .Flag("--max-time-diff")
          .AtLeast(0.0)
          .Unit("s")
          .Group(match)
          .Help("Largest stamp difference for a pair"));
    v(IDVO_FIELD(S, time_offset_s)
          .Flag("--time-offset")
          .Unit("s")
          .Group(match)
          .Help("Added to the prediction's stamps"));
    const char* metrics = kPoseMetricsGroup;
    v(IDVO_FIELD(S, window).AtLeast(2).Group(metrics).Help("Frames per snippet-ATE window"));
    v(IDVO_FIELD(S, alignment)
          .Flag("--align")
          .Group(metrics)
          .Help("Alignment for APE/RPE/smoothness: none, se3, sim3, scale, or 4dof (yaw about "
                "--up-axis + translation); the unaligned figures are shown beside"));
    v(IDVO_FIELD(S, align).Inline().Group(metrics));
    v(IDVO_FIELD(S, rpe).Group(metrics));
    v(IDVO_FIELD(S, kitti).Group(metrics));
    v(IDVO_FIELD(S, smoothness).Group(metrics));
    v(IDVO_FIELD(S, import).Group(kPoseImportGroup));
  }

  // Throws InputError naming the offending option.
  void Check() const;
  void CheckSettings() const;  // the settings alone (not the inputs)
};

struct InputInfo {
  std::string path;
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  size_t poses = 0;         // poses, or snippets for a snippet folder
  std::string fingerprint;  // FNV-1a 64 of the file's bytes (hex); empty for a folder
};

// FNV-1a 64 of `bytes` as 16 hex digits: tells two ground-truth files apart in reports.
std::string Fingerprint(std::string_view bytes);
std::string FingerprintText(uint64_t fnv1a64);  // the same 16 hex digits of a hash

// Where the time steps of the smoothness curves come from.
IDVO_ENUM(TimeStepSource, (kTimesTxt, "times.txt"), (kTumStamps, "tum-stamps"),
          (kFixedPeriod, "fixed-period"));

struct TimeInfo {
  TimeStepSource source = TimeStepSource::kFixedPeriod;
  std::string path;       // the times.txt used, if any
  double period_s = 0.1;  // only for fixed-period
};

// The results for one sequence. A metric that cannot be computed for this input (for
// example APE on a snippet folder) is absent, with the reason in `not_applicable`.
struct SequenceReport {
  std::string name;
  InputInfo gt;
  InputInfo pred;
  TimeInfo times;
  std::string matching;                 // how poses were paired
  std::vector<int64_t> pair_frame_ids;  // frame id of each pair
  std::vector<double> pair_times_s;     // time of each pair (s)
  // Positions of each pair (m): the ground truth, and the prediction aligned as for the APE
  // (unaligned when the APE could not be computed). Empty for snippet folders.
  std::vector<Eigen::Vector3d> gt_positions;
  std::vector<Eigen::Vector3d> pred_positions;
  std::optional<SnippetAteResult> snippet_ate;
  std::optional<ApeResult> ape;
  std::optional<RpeResult> rpe;
  std::optional<KittiResult> kitti;
  // The same metrics without alignment, beside the aligned ones: APE and RPE whenever an
  // alignment is chosen, the devkit's figures when `kitti.aligned`.
  std::optional<ApeResult> ape_unaligned;
  std::optional<RpeResult> rpe_unaligned;
  std::optional<KittiResult> kitti_unaligned;
  std::optional<SmoothnessResult> smoothness;
  std::map<std::string, std::string> not_applicable;  // metric -> reason
  std::string pred_time_unit;             // the unit of the prediction's stamps (TUM), as used
  std::vector<std::string> import_notes;  // what was done to the prediction, one line each
};

struct PoseReport {
  PoseEvalOptions options;
  std::vector<SequenceReport> sequences;
  // Pooled over all sequences: the windows of every sequence, and the devkit's segments.
  std::optional<SnippetAteResult> pooled_snippet_ate;
  std::optional<KittiResult> pooled_kitti;
  std::optional<KittiResult> pooled_kitti_unaligned;  // with `kitti.aligned`
};

// The names of the sequences `options` evaluates, as the report names them (the ground
// truth's file stem for one pair without --name). Throws InputError as EvaluatePose would
// for inputs it cannot resolve.
std::vector<std::string> SequenceNames(const PoseEvalOptions& options);

// Reads the inputs, pairs them and computes every metric family. Throws InputError for any
// problem with the inputs (before anything is written).
PoseReport EvaluatePose(const PoseEvalOptions& options);

// A prediction file read as `idvo evaluate pose` reads it: relative lines chained (with
// import.relative), the extrinsic applied; `notes` receives a line for each change made.
Trajectory ImportPrediction(const std::string& path, TrajectoryFormat format,
                            const PredictionImport& import, std::vector<std::string>* notes);

// One sequence to score: each side a file (as `idvo evaluate pose` reads it) or a trajectory
// already in memory (the Python module's arrays and trajectory objects).
struct SequenceSource {
  std::string name;
  std::string gt_path;    // read when `gt` is empty; otherwise only names it
  std::string pred_path;  // read (with the import settings) when `pred` is empty
  // The ground truth's times.txt; for a file ground truth left empty, found next to KITTI
  // poses/ as EvaluatePose finds it. A ground truth in memory may carry its times instead
  // (timestamps_s of a kKitti / kKittiIndexed trajectory).
  std::string times_path;
  // In memory: formats kKitti (frame ids 0..N-1), kKittiIndexed or kTum (paired by stamp),
  // checked by CheckTrajectory. A prediction in memory takes the import's extrinsic but not
  // its relative form (that applies to reading a file). Shared, never copied unless changed.
  std::shared_ptr<const Trajectory> gt;
  std::shared_ptr<const Trajectory> pred;
};

// EvaluatePose on `sources` with the settings of `settings` (whose inputs must be empty): the
// same reading, pairing, metrics and pooling. Throws InputError as EvaluatePose does.
PoseReport EvaluatePoseSources(const PoseEvalOptions& settings,
                               const std::vector<SequenceSource>& sources);

// Short names of the protocol variants, as printed next to every number.
std::string SnippetAteProtocol(const SnippetAteResult& result);
std::string ApeProtocol(const ApeResult& result);
std::string RpeProtocol(const RpeResult& result);
std::string KittiProtocol(const KittiOptions& options);
std::string SmoothnessProtocol(const SmoothnessOptions& options);

}  // namespace idvo::evaluate
