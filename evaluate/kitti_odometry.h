#pragma once

#include "common/fields.h"
#include "evaluate/association.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::evaluate {

// The KITTI odometry devkit's relative errors t_rel / r_rel (protocols §2;
// `evaluate_odometry.cpp`).
// The arithmetic of the devkit's segment errors.
IDVO_ENUM(KittiPrecision, (kFloat32, "float32"), (kFloat64, "float64"));

struct KittiOptions {
  std::vector<double> lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};  // segment lengths
  int step_frames = 10;         // start frames 0, step, 2 step, ...
  double frame_period_s = 0.1;  // the devkit's fixed frame time, for segment speeds only
  // float32 replicates the devkit's float accumulation exactly.
  KittiPrecision precision = KittiPrecision::kFloat64;
  // Score the estimate aligned as for the APE (kitti-odom-eval --align) instead of as given;
  // the unaligned devkit figures are reported beside it.
  bool aligned = false;

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = KittiOptions;
    v(IDVO_FIELD(S, lengths_m).Flag("--lengths").Unit("m").Help("KITTI segment lengths"));
    v(IDVO_FIELD(S, step_frames).Flag("--step").AtLeast(1).Help("KITTI start-frame step"));
    v(IDVO_FIELD(S, frame_period_s).NoFlag());  // the devkit's, fixed
    v(IDVO_FIELD(S, precision)
          .Flag("--kitti-precision")
          .Help("float64, or float32 to reproduce the official devkit's arithmetic"));
    v(IDVO_FIELD(S, aligned)
          .Flag("--kitti-align")
          .YesNo()
          .Help("Score the devkit segments on the estimate aligned as for the APE (yes, as "
                "kitti-odom-eval --align) or as given (no, the devkit)"));
  }
};

struct KittiSegment {
  int64_t first_frame = 0;  // ground-truth frame ids of the two ends
  int64_t last_frame = 0;
  double length_m = 0.0;   // the nominal length (100 ... 800)
  double t_err = 0.0;      // |t(E)| / length (unitless)
  double r_err = 0.0;      // angle(R(E)) / length (rad per m)
  double speed_mps = 0.0;  // length / (frame_period * (last - first + 1))
};

struct KittiBin {
  double key = 0.0;                 // segment length (m) or speed bin centre (m/s)
  size_t segments = 0;              // the devkit plots a bin only with at least 3 segments
  double t_rel_pct = 0.0;           // mean t_err * 100
  double r_rel_deg_per_100m = 0.0;  // mean r_err * 180/pi * 100
};

struct KittiResult {
  std::vector<KittiSegment> segments;
  size_t skipped = 0;      // segments whose start or end frame the prediction lacks
  double t_rel_pct = 0.0;  // plain mean over all segments, in % (NaN when none)
  double r_rel_deg_per_100m = 0.0;
  std::vector<KittiBin> by_length;  // one bin per configured length that has segments
  std::vector<KittiBin> by_speed;   // centres 2, 4, ..., 24 m/s, |speed - c| < 2 (overlapping)
};

// Segments of one sequence. Distances accumulate over the whole ground truth `gt` (every
// frame); each segment needs both end frames in `pairs` (a complete KITTI prediction always
// has them; a partial 13-column one may not, and those segments are counted in `skipped`).
std::vector<KittiSegment> KittiSegments(const std::vector<Pose>& gt, const PosePairs& pairs,
                                        const KittiOptions& options, size_t* skipped);

// Pools segments (of one or several sequences, as the devkit's stats.txt does) into the
// headline and the per-length and per-speed tables.
KittiResult SummarizeKitti(std::vector<KittiSegment> segments, size_t skipped,
                           const KittiOptions& options);

}  // namespace idvo::evaluate
