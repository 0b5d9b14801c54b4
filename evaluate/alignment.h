#pragma once

#include "common/enum_names.h"
#include "common/fields.h"
#include "common/geometry.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// How an estimate is aligned to the reference before APE and RPE (evo semantics).
IDVO_ENUM(Alignment, (kNone, "none"),  // as given
          (kSe3, "se3"),               // Umeyama rotation + translation (evo -a)
          (kSim3, "sim3"),             // Umeyama rotation + translation + scale (evo -as)
          (kScale, "scale"),  // the Sim(3) Umeyama scale alone, applied about the origin (evo -s)
          (kYaw, "4dof")  // 4-DoF: rotation about the world's vertical axis + translation, no scale
                          // (the unobservable directions of visual-inertial odometry;
                          // rpg_trajectory_evaluation's "posyaw")
);
IDVO_ENUM_ALIASES(Alignment, (kYaw, "posyaw"));  // rpg_trajectory_evaluation's name

// Refinements of an alignment.
struct AlignOptions {
  size_t first_n = 0;       // fit on the first n pairs only (0: all of them), as evo --n_to_align
  Axis up_axis = Axis::kY;  // the world's vertical axis for kYaw: y (KITTI), z (TUM, ENU)

  template <typename Visit>
  static void Fields(Visit&& v) {
    using S = AlignOptions;
    v(IDVO_FIELD(S, first_n)
          .Key("align_first")
          .Flag("--align-first")
          .Help("Fit the alignment on the first N pairs only (0: all), as evo --n_to_align"));
    v(IDVO_FIELD(S, up_axis)
          .Help("The world's vertical axis for --align 4dof (KITTI: y; TUM, ENU: z)"));
  }
};
std::string AlignOptionsText(Alignment alignment, const AlignOptions& options);  // for protocols

Alignment ParseAlignmentName(const std::string& name);  // throws InputError

// y = scale * rotation * x + translation.
struct Similarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
};

// Least-squares similarity mapping `src` onto `dst` (Umeyama 1991, as evo's
// `umeyama_alignment`: covariances over n, reflection fixed by the sign of det(U) det(V)).
// Preconditions: equal sizes, at least 2 points. `with_scale=false` fixes scale to 1.
Similarity Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                   bool with_scale);

// The rotation about `axis` (unit) and translation that best map `src` onto `dst` in least
// squares (closed form: the angle from the summed planar dot and cross products of the
// centred points). Preconditions: equal sizes, at least 2 points.
Similarity YawAlignment(const std::vector<Eigen::Vector3d>& src,
                        const std::vector<Eigen::Vector3d>& dst, const Eigen::Vector3d& axis);

// The transform `alignment` applies to `est` to fit `ref` (positions of paired poses),
// fitted on the first `options.first_n` pairs when given.
Similarity FitAlignment(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                        Alignment alignment, const AlignOptions& options = {});

// Applies a similarity to poses as evo does: positions p -> s R p + t, rotations R_i -> R R_i.
std::vector<Pose> ApplySimilarity(const Similarity& transform, const std::vector<Pose>& poses);

}  // namespace idvo::evaluate
