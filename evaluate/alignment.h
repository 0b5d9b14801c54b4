#pragma once

#include "common/geometry.h"

#include <string>
#include <vector>

namespace idvo::evaluate {

// How an estimate is aligned to the reference before APE and RPE (evo semantics).
enum class Alignment {
  kNone,   // as given
  kSe3,    // Umeyama rotation + translation (evo -a)
  kSim3,   // Umeyama rotation + translation + scale (evo -as)
  kScale,  // the Sim(3) Umeyama scale alone, applied about the origin (evo -s)
};

std::string AlignmentName(Alignment alignment);         // "none" | "se3" | "sim3" | "scale"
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

// The transform `alignment` applies to `est` to fit `ref` (positions of paired poses).
Similarity FitAlignment(const std::vector<Pose>& ref, const std::vector<Pose>& est,
                        Alignment alignment);

// Applies a similarity to poses as evo does: positions p -> s R p + t, rotations R_i -> R R_i.
std::vector<Pose> ApplySimilarity(const Similarity& transform, const std::vector<Pose>& poses);

}  // namespace idvo::evaluate
