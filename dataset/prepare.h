#pragma once

#include "common/fields.h"
#include "flow/static_frames.h"

#include <string>
#include <vector>

namespace idvo::dataset {

// Everything `idvo prepare` needs; the CLI binds flags to these fields.
// Which shots keep ground-truth depth maps.
IDVO_ENUM(DepthMaps,
          (kAuto, "auto"),  // a shot's depth maps when its drive has them (the proj_depth/
                            // groundtruth PNGs idvo synth writes, else, raw only, the Velodyne
                            // scans projected with the day's calibration)
          (kNone, "none")   // never
);

struct PrepareOptions {
  std::string raw_root;       // KITTI raw root (<root>/<date>/<drive>_sync); or
  std::string odometry_root;  // KITTI odometry root (<root>/sequences/NN)
  std::vector<std::string> sequences = {"00", "01", "02", "03", "04", "05", "06", "07", "08"};
  std::vector<std::string> drives;    // raw: only these drives (default: all)
  std::string exclude_scenes_file;    // raw: drives to leave out (default: the Eigen test scenes)
  bool include_test_scenes = false;   // raw: keep the Eigen test scenes (not for training!)
  std::vector<int> cameras = {2, 3};  // colour cameras, each a monocular shot
  std::string output;                 // the .h5 store
  int width = 416;                    // working size (SfMLearner's 416x128)
  int height = 128;
  int crop_top = 0;  // pixels cut from the original image before resizing
  int crop_bottom = 0;
  int window = 3;         // frames per snippet (3 or 5)
  int deflate_level = 3;  // frames: raw pixels + deflate (see README for why)
  bool remove_static = true;
  flow::StaticOptions static_options;
  std::string report_csv;        // every frame's flow and decision (default: <output>.frames.csv)
  std::string static_truth;      // a static_frames.txt to score the decisions against
  bool skip_bad_frames = false;  // drop unreadable frames (cutting the shot) instead of stopping
  bool force = false;            // replace an existing output
  int batch_frames = 32;         // frames decoded in parallel at a time (memory bound)
  // A splits folder (odometry_to_raw.txt, test_scenes_eigen.txt): warn about, and record in
  // the store's `leakage` attribute, the odometry sequences 00-10 and Eigen test drives whose
  // frames the store holds (default "": not checked).
  std::string splits_dir;
  DepthMaps depth = DepthMaps::kAuto;  // ground-truth depth maps

  // The settings recorded in the store's `options` attribute; the paths of this run's outputs
  // and its batch size are not.
  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = PrepareOptions;
    v(IDVO_FIELD(S, raw_root)
          .Flag("--raw")
          .Help("KITTI raw root (<root>/<date>/<date>_drive_NNNN_sync)"));
    v(IDVO_FIELD(S, odometry_root)
          .Flag("--odometry")
          .Help("KITTI odometry root (<root>/sequences/NN, <root>/poses)"));
    v(IDVO_FIELD(S, sequences).Help("Odometry sequences (default: the training split 00-08)"));
    v(IDVO_FIELD(S, drives).Help("Raw: only these drives"));
    v(IDVO_FIELD(S, exclude_scenes_file)
          .Flag("--exclude-scenes")
          .Help("Raw: file of drives to leave out (default: the 28 Eigen test scenes)"));
    v(IDVO_FIELD(S, include_test_scenes)
          .Help("Raw: keep the Eigen test scenes (not for training)"));
    v(IDVO_FIELD(S, cameras).Help("Colour cameras, each a monocular shot"));
    v(IDVO_FIELD(S, output).Flag("--out").Required().NotRecorded().Help("The HDF5 store to write"));
    v(IDVO_FIELD(S, width).Range(16, 4096).Unit("px").Help("Working width"));
    v(IDVO_FIELD(S, height).Range(16, 4096).Unit("px").Help("Working height"));
    v(IDVO_FIELD(S, crop_top).AtLeast(0).Help("Rows cut from the top of the original image"));
    v(IDVO_FIELD(S, crop_bottom).AtLeast(0).Help("Rows cut from the bottom of the original image"));
    v(IDVO_FIELD(S, window).Range(2, 16).Help("Frames per snippet (SfMLearner: 3 or 5)"));
    v(IDVO_FIELD(S, deflate_level)
          .Flag("--deflate")
          .Range(0, 9)
          .Help("Deflate level of the stored frames"));
    v(IDVO_FIELD(S, static_options).Inline());
    v(IDVO_FIELD(S, remove_static).Flag("--keep-static").Negated().Help("Keep static frames"));
    v(IDVO_FIELD(S, report_csv)
          .Flag("--report")
          .NotRecorded()
          .Help("Per-frame CSV (default: <out>.frames.csv)"));
    v(IDVO_FIELD(S, static_truth)
          .NotRecorded()
          .Help("A static_frames.txt to score the decisions against"));
    v(IDVO_FIELD(S, skip_bad_frames)
          .Help("Drop unreadable frames (the shot is cut there) instead of stopping"));
    v(IDVO_FIELD(S, batch_frames)
          .Flag("--batch")
          .AtLeast(1)
          .NotRecorded()
          .Help("Frames decoded in parallel at a time"));
    v(IDVO_FIELD(S, splits_dir)
          .Flag("--splits")
          .NotRecorded()
          .Help("Splits folder (odometry_to_raw.txt, test_scenes_eigen.txt): warn about and "
                "record the odometry sequences and Eigen test drives the store holds"));
    v(IDVO_FIELD(S, depth).Help(
        "Ground-truth depth maps: auto (stored when the drive has proj_depth PNGs or, raw, "
        "Velodyne scans) or none"));
    v(IDVO_FIELD(S, force).NotRecorded().Help("Replace an existing store and report"));
  }

  void Check() const;  // throws InputError
};

struct PrepareSummary {
  size_t sources = 0;  // input shots (drive x camera, or sequence x camera)
  size_t frames_in = 0;
  size_t frames_kept = 0;
  size_t static_removed = 0;
  size_t bad_frames = 0;         // dropped with skip_bad_frames
  size_t short_shot_frames = 0;  // kept frames in shots too short for a window
  size_t shots = 0;
  size_t snippets = 0;
  double seconds = 0.0;
  // With a static truth list: decisions against it (frames of the listed drives only).
  bool scored = false;
  double precision = 0.0;
  double recall = 0.0;
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
};

// Reads the sources, resizes frames, removes static frames by optical flow, cuts shots at the
// removals and writes the store atomically (temporary name, renamed when complete).
PrepareSummary RunPrepare(const PrepareOptions& options);

// Precision and recall of the `static` decisions of a report CSV against a static_frames.txt
// list (only frames of the drives the report covers count).
PrepareSummary ScoreStaticDecisions(const std::string& report_csv, const std::string& truth_list);

}  // namespace idvo::dataset
