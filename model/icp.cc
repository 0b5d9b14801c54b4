#include "model/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>

namespace idvo::model {

namespace {

bool Valid(const Eigen::Vector3d& p) { return p.z() > 0.0; }

// Normal of the target surface at pixel (u, v) from central differences; zero when a
// neighbour has no depth.
Eigen::Vector3d NormalAt(const PointGrid& g, int u, int v) {
  if (u < 1 || v < 1 || u >= g.width - 1 || v >= g.height - 1) return Eigen::Vector3d::Zero();
  const auto& at = [&](int x, int y) -> const Eigen::Vector3d& {
    return g.points[y * g.width + x];
  };
  const Eigen::Vector3d& l = at(u - 1, v);
  const Eigen::Vector3d& r = at(u + 1, v);
  const Eigen::Vector3d& t = at(u, v - 1);
  const Eigen::Vector3d& b = at(u, v + 1);
  if (!Valid(l) || !Valid(r) || !Valid(t) || !Valid(b)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d n = (r - l).cross(b - t);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

// The grid index `p` projects to, or -1.
int ProjectToGrid(const PointGrid& g, const Eigen::Vector3d& p) {
  if (p.z() <= 1e-6) return -1;
  const Eigen::Vector3d pixel = g.intrinsics * p;
  const long u = std::lround(pixel.x() / pixel.z());
  const long v = std::lround(pixel.y() / pixel.z());
  if (u < 0 || v < 0 || u >= g.width || v >= g.height) return -1;
  const int index = static_cast<int>(v * g.width + u);
  return Valid(g.points[index]) ? index : -1;
}

int Match(const std::vector<Eigen::Vector3d>& source, const Pose& correction, const PointGrid& g,
          double max_distance_m, std::vector<int>* matches) {
  const Eigen::Matrix3d r = correction.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = correction.topRightCorner<3, 1>();
  matches->assign(source.size(), -1);
  int count = 0;
  for (size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector3d p = r * source[i] + t;
    const int index = ProjectToGrid(g, p);
    if (index < 0 || (p - g.points[index]).norm() > max_distance_m) continue;
    (*matches)[i] = index;
    ++count;
  }
  return count;
}

}  // namespace

IcpResult ProjectiveIcp(const std::vector<Eigen::Vector3d>& source, const PointGrid& target,
                        int iterations, double max_distance_m) {
  IcpResult result;
  for (int step = 0; step < iterations; ++step) {
    if (Match(source, result.correction, target, max_distance_m, &result.matches) < 6) break;
    const Eigen::Matrix3d r = result.correction.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = result.correction.topRightCorner<3, 1>();
    // Linearised point-to-plane: n . (p + w x p + dt - q) = 0 for the update (dt, w).
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (size_t i = 0; i < source.size(); ++i) {
      const int index = result.matches[i];
      if (index < 0) continue;
      const Eigen::Vector3d n = NormalAt(target, index % target.width, index / target.width);
      if (n.isZero()) continue;
      const Eigen::Vector3d p = r * source[i] + t;
      Eigen::Matrix<double, 6, 1> j;
      j << n, p.cross(n);
      const double residual = n.dot(p - target.points[index]);
      normal += j * j.transpose();
      rhs -= j * residual;
      ++used;
    }
    if (used < 6) break;
    normal.diagonal().array() += 1e-9 * (normal.trace() / 6.0 + 1.0);
    const Eigen::Matrix<double, 6, 1> x = normal.ldlt().solve(rhs);
    if (!x.allFinite()) break;
    const Eigen::Vector3d w = x.tail<3>();
    const double angle = w.norm();
    const Eigen::Matrix3d dr = angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
    Pose update = Pose::Identity();
    update.topLeftCorner<3, 3>() = dr;
    update.topRightCorner<3, 1>() = x.head<3>();
    result.correction = update * result.correction;
    result.iterations = step + 1;
  }
  result.matched = Match(source, result.correction, target, max_distance_m, &result.matches);
  return result;
}

}  // namespace idvo::model
