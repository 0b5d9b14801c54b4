#pragma once

#include "common/enum_names.h"
#include "common/fields.h"
#include "evaluate/alignment.h"
#include "evaluate/error_stats.h"

#include <string>
#include <utility>
#include <vector>

namespace idvo::evaluate {

// Absolute pose error on paired poses (evo `evo_ape` semantics, protocols §2).
struct ApeResult {
  Alignment alignment = Alignment::kNone;
  AlignOptions align_options;
  Similarity transform;               // applied to the estimate
  std::vector<double> translation_m;  // |p_est_aligned - p_ref| per pair
  std::vector<double> rotation_deg;   // angle of R_ref^T R_est_aligned per pair
  ErrorStats translation_stats;
  ErrorStats rotation_stats;
};

// `ref` and `est` are paired (equal sizes, >= 3 poses unless alignment is none).
ApeResult ComputeApe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                     Alignment alignment, const AlignOptions& options = {});

IDVO_ENUM(DeltaUnit, (kFrames, "frames"), (kMeters, "m"));
IDVO_ENUM_ALIASES(DeltaUnit, (kFrames, "f"), (kMeters, "meters"), (kMeters, "metres"));

DeltaUnit ParseDeltaUnitName(const std::string& name);  // accepts "frames", "m", "meters"

// The path whose length picks the pairs of an RPE in metres.
IDVO_ENUM(RpePath, (kEstimate, "estimate"), (kReference, "reference"));

struct RpeOptions {
  double delta = 1.0;  // frames (integer) or metres
  DeltaUnit unit = DeltaUnit::kFrames;
  bool all_pairs = false;             // frames only: every (i, i + delta), as evo --all_pairs
  RpePath path = RpePath::kEstimate;  // metres: the path walked (evo: the estimate's)

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = RpeOptions;
    v(IDVO_FIELD(S, delta).Above(0.0).Help("RPE delta, in --delta-unit"));
    v(IDVO_FIELD(S, unit).Key("delta_unit").Help("RPE delta unit: frames or m"));
    v(IDVO_FIELD(S, all_pairs).Help("RPE over all pairs (i, i+delta) instead of consecutive ones"));
    v(IDVO_FIELD(S, path)
          .Key("pairs_from")
          .Flag("--rpe-pairs-from")
          .Help("Path walked for --delta-unit m: estimate (evo) or reference"));
  }
};

// Relative pose error (evo `evo_rpe` semantics): E = inv(inv(Q_i) Q_j) * inv(P_i) P_j for the
// pairs (i, j) chosen by `options`; translation |t(E)| in m, rotation angle of R(E) in deg.
// Pairs in frames: (0, d), (d, 2d), ...; in metres: walk the path, emit an index whenever
// the accumulated path reaches delta, then reset; consecutive emitted indices are the pairs.
struct RpeResult {
  RpeOptions options;
  std::vector<std::pair<size_t, size_t>> pairs;
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;
  ErrorStats translation_stats;
  ErrorStats rotation_stats;
};

// `est` should already be aligned as the APE was (scale matters). Throws InputError when
// the delta produces no pair.
RpeResult ComputeRpe(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                     const RpeOptions& options);

// The index pairs ComputeRpe uses, exposed for tests and plots.
std::vector<std::pair<size_t, size_t>> RpePairs(const std::vector<Pose>& poses,
                                                const RpeOptions& options);

}  // namespace idvo::evaluate
