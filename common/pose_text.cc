#include "common/pose_text.h"

#include "common/error.h"
#include "common/text_parse.h"

#include <cstdio>

namespace idvo {

void CheckRotation(const Eigen::Matrix3d& rotation, const std::string& path, int line,
                   const std::string& what) {
  const double error = OrthonormalityError(rotation);
  const double determinant = rotation.determinant();
  if (error <= kMaxOrthonormalityError && determinant > 0) return;
  char message[200];
  if (!(error <= kMaxOrthonormalityError)) {
    std::snprintf(message, sizeof(message),
                  " is not a rotation: not orthonormal (max |R^T R - I| = %.3g, expected below "
                  "%.0e)",
                  error, kMaxOrthonormalityError);
  } else {
    std::snprintf(message, sizeof(message),
                  " is not a rotation: determinant %.3g <= 0 (a reflection)", determinant);
  }
  throw InputError(path, line, (what.empty() ? std::string("the 3x3 part") : what) + message);
}

Pose ParseKittiPose(const std::vector<std::string_view>& fields, size_t offset,
                    const std::string& path, int line, const std::string& what) {
  Pose pose = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const size_t k = offset + static_cast<size_t>(r * 4 + c);
      // The message is built only on failure: this loop runs 12 times per line.
      if (!TryParseDouble(fields[k], &pose(r, c))) {
        ParseDouble(fields[k], path, line,
                    what.empty() ? "column " + std::to_string(k + 1)
                                 : what + " number " + std::to_string(k - offset + 1));
      }
    }
  }
  CheckRotation(pose.topLeftCorner<3, 3>(), path, line,
                what.empty() ? std::string() : what + " (rotation part)");
  return pose;
}

}  // namespace idvo
