#include "synth/screen_bins.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace idvo::synth {
namespace {

// Points nearer the image plane than this are clipped away: no ray parameter that small is
// asked for (RenderView casts from 1e-4).
constexpr double kNearM = 1e-6;

// The 12 edges of a box whose corners are numbered by bits (x, y, z).
constexpr std::array<std::pair<int, int>, 12> kEdges = {{{0, 1},
                                                         {2, 3},
                                                         {4, 5},
                                                         {6, 7},
                                                         {0, 2},
                                                         {1, 3},
                                                         {4, 6},
                                                         {5, 7},
                                                         {0, 4},
                                                         {1, 5},
                                                         {2, 6},
                                                         {3, 7}}};

// Nearest first; ties broken by identity so the order never depends on anything else. Moves
// the per-bin lists into one array (CSR).
void Finish(std::vector<std::vector<ScreenBins::Candidate>>* staging, std::vector<uint32_t>* start,
            std::vector<ScreenBins::Candidate>* items) {
  using Candidate = ScreenBins::Candidate;
  start->assign(staging->size() + 1, 0);
  for (size_t t = 0; t < staging->size(); ++t) {
    auto& list = (*staging)[t];
    std::sort(list.begin(), list.end(), [](const Candidate& a, const Candidate& b) {
      if (a.near != b.near) return a.near < b.near;
      if (a.kind != b.kind) return a.kind < b.kind;
      return a.index < b.index;
    });
    (*start)[t + 1] = (*start)[t] + static_cast<uint32_t>(list.size());
  }
  items->clear();
  items->reserve(start->back());
  for (const auto& list : *staging) items->insert(items->end(), list.begin(), list.end());
  staging->clear();
  staging->shrink_to_fit();
}

// The closest hit among candidates sorted by `near`, then the terrain, as World::Intersect:
// nothing counts beyond the road plane.
bool IntersectCandidates(const World& world, const std::vector<Box>& cars,
                         const ScreenBins::Candidate* begin, const ScreenBins::Candidate* end,
                         float a, float b, const Ray& ray, double t_min, double t_max, Hit* hit) {
  using Kind = ScreenBins::Kind;
  bool found = false;
  Hit candidate;
  const double t_plane = ray.direction.z() < 0.0 ? -ray.origin.z() / ray.direction.z() : t_max;
  double bound = std::min(t_max, t_plane + 1e-6);
  for (const ScreenBins::Candidate* c = begin; c != end; ++c) {
    if (c->near >= bound) break;  // this one and all after it lie beyond the best hit
    if (a < c->a_min || a > c->a_max || b < c->b_min || b > c->b_max) continue;
    bool ok = false;
    switch (c->kind) {
      case Kind::kBox:
        ok = IntersectBox(world.boxes()[c->index], ray, t_min, bound, &candidate);
        break;
      case Kind::kCylinder:
        ok = IntersectCylinder(world.cylinders()[c->index], ray, t_min, bound, &candidate);
        break;
      case Kind::kSphere:
        ok = IntersectSphere(world.spheres()[c->index], ray, t_min, bound, &candidate);
        break;
      case Kind::kCar:
        ok = IntersectBox(cars[c->index], ray, t_min, bound, &candidate);
        break;
    }
    if (ok) {
      bound = candidate.t;
      *hit = candidate;
      found = true;
    }
  }
  if (world.IntersectTerrain(ray, t_min, found ? bound : t_max, &candidate)) {
    *hit = candidate;
    found = true;
  }
  return found;
}

// Adds every world object and car to a binning through `add(kind, index, lo, hi)`, with its
// axis-aligned bounding box.
template <typename AddFn>
void ForEachBoundingBox(const World& world, const std::vector<Box>& cars, AddFn add) {
  using Kind = ScreenBins::Kind;
  for (size_t i = 0; i < world.boxes().size(); ++i) {
    const Box& box = world.boxes()[i];
    const Eigen::Vector3d e = box.BoundingHalfExtent();
    add(Kind::kBox, static_cast<uint32_t>(i), box.center - e, box.center + e);
  }
  for (size_t i = 0; i < world.cylinders().size(); ++i) {
    const Cylinder& c = world.cylinders()[i];
    add(Kind::kCylinder, static_cast<uint32_t>(i),
        Eigen::Vector3d(c.xy.x() - c.radius, c.xy.y() - c.radius, c.z0),
        Eigen::Vector3d(c.xy.x() + c.radius, c.xy.y() + c.radius, c.z1));
  }
  for (size_t i = 0; i < world.spheres().size(); ++i) {
    const Sphere& s = world.spheres()[i];
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(s.radius);
    add(Kind::kSphere, static_cast<uint32_t>(i), s.center - r, s.center + r);
  }
  for (size_t i = 0; i < cars.size(); ++i) {
    const Eigen::Vector3d e = cars[i].BoundingHalfExtent();
    add(Kind::kCar, static_cast<uint32_t>(i), cars[i].center - e, cars[i].center + e);
  }
}

}  // namespace

ScreenBins::ScreenBins(const World& world, const std::vector<Box>& cars, const Camera& camera)
    : world_(world), cars_(cars), k_(camera.k), width_(camera.width), height_(camera.height) {
  const Eigen::Matrix3d rotation = camera.world_from_cam.topLeftCorner<3, 3>();
  origin_ = camera.world_from_cam.topRightCorner<3, 1>();
  cam_from_world_ = rotation.transpose();
  const Eigen::Matrix3d k_inv = camera.k.inverse();
  du_ = rotation * k_inv.col(0);
  dv_ = rotation * k_inv.col(1);
  d0_ = rotation * k_inv.col(2);
  tiles_u_ = (width_ + kTile - 1) / kTile;
  tiles_v_ = (height_ + kTile - 1) / kTile;
  staging_.resize(static_cast<size_t>(tiles_u_) * static_cast<size_t>(tiles_v_));

  ForEachBoundingBox(world, cars,
                     [this](Kind kind, uint32_t index, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi) { Add(kind, index, lo, hi); });
  Finish(&staging_, &tile_start_, &items_);
}

void ScreenBins::Add(Kind kind, uint32_t index, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  // A quick rejection first: the bounding sphere of the box against the view frustum, whose
  // side planes pass through the pixel centres one pixel beyond the image.
  const Eigen::Vector3d centre = cam_from_world_ * (0.5 * (lo + hi) - origin_);
  const double radius = 0.5 * (hi - lo).norm();
  if (centre.z() + radius <= kNearM) return;
  const double u_lo = -1.0, u_hi = width_, v_lo = -1.0, v_hi = height_;
  const Eigen::Vector3d planes[4] = {{k_(0, 0), k_(0, 1), k_(0, 2) - u_lo},
                                     {-k_(0, 0), -k_(0, 1), u_hi - k_(0, 2)},
                                     {0.0, k_(1, 1), k_(1, 2) - v_lo},
                                     {0.0, -k_(1, 1), v_hi - k_(1, 2)}};
  for (const Eigen::Vector3d& n : planes) {
    if (n.dot(centre) < -radius * n.norm()) return;
  }

  // The corners in the camera frame, clipped at the near plane: the clipped box is the hull
  // of the corners in front and of the edges' crossings, and so is its image.
  Eigen::Vector3d corners[8];
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                            (c & 4) ? hi.z() : lo.z());
    corners[c] = cam_from_world_ * (p - origin_);
  }
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  double v_min = u_min, v_max = -u_min, z_min = u_min;
  auto take = [&](const Eigen::Vector3d& p) {
    const double u = (k_(0, 0) * p.x() + k_(0, 1) * p.y()) / p.z() + k_(0, 2);
    const double v = k_(1, 1) * p.y() / p.z() + k_(1, 2);
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    z_min = std::min(z_min, p.z());
  };
  for (const Eigen::Vector3d& p : corners) {
    if (p.z() > kNearM) take(p);
  }
  for (const auto& [a, b] : kEdges) {
    const Eigen::Vector3d& p = corners[a];
    const Eigen::Vector3d& q = corners[b];
    if ((p.z() > kNearM) == (q.z() > kNearM)) continue;
    const double f = (kNearM - p.z()) / (q.z() - p.z());
    Eigen::Vector3d x = p + f * (q - p);
    x.z() = kNearM;
    take(x);
  }
  if (!(z_min < std::numeric_limits<double>::infinity())) return;
  if (u_max < u_lo || u_min > u_hi || v_max < v_lo || v_min > v_hi) return;
  // One pixel of margin for rounding; the clamps keep projections of near points finite.
  auto tile_of = [](double x, int tiles) {
    const double t = std::floor(std::clamp(x, -1.0, static_cast<double>(tiles) * kTile) / kTile);
    return std::clamp(static_cast<int>(t), 0, tiles - 1);
  };
  const int tu0 = tile_of(u_min - 1.0, tiles_u_), tu1 = tile_of(u_max + 1.0, tiles_u_);
  const int tv0 = tile_of(v_min - 1.0, tiles_v_), tv1 = tile_of(v_max + 1.0, tiles_v_);
  // The depth bound, lowered by far more than the rounding of a ray parameter.
  // Image bounds, widened by a pixel and rounded outwards to float.
  auto lower = [](double x) { return std::nextafter(static_cast<float>(x - 1.0), -1e30f); };
  auto upper = [](double x) { return std::nextafter(static_cast<float>(x + 1.0), 1e30f); };
  const Candidate candidate{z_min - 1e-9 * (1.0 + std::abs(z_min)),
                            lower(std::max(u_min, u_lo - 1.0)),
                            upper(std::min(u_max, u_hi + 1.0)),
                            lower(std::max(v_min, v_lo - 1.0)),
                            upper(std::min(v_max, v_hi + 1.0)),
                            index,
                            kind};
  for (int tv = tv0; tv <= tv1; ++tv) {
    for (int tu = tu0; tu <= tu1; ++tu) {
      staging_[static_cast<size_t>(tv) * static_cast<size_t>(tiles_u_) + static_cast<size_t>(tu)]
          .push_back(candidate);
    }
  }
}

size_t ScreenBins::CandidateCount(int tile_u, int tile_v) const {
  const size_t t =
      static_cast<size_t>(tile_v) * static_cast<size_t>(tiles_u_) + static_cast<size_t>(tile_u);
  return tile_start_[t + 1] - tile_start_[t];
}

bool ScreenBins::Intersect(const Ray& ray, int u, int v, double t_min, double t_max,
                           Hit* hit) const {
  const size_t t = static_cast<size_t>(v / kTile) * static_cast<size_t>(tiles_u_) +
                   static_cast<size_t>(u / kTile);
  return IntersectCandidates(world_, cars_, items_.data() + tile_start_[t],
                             items_.data() + tile_start_[t + 1], static_cast<float>(u),
                             static_cast<float>(v), ray, t_min, t_max, hit);
}

// ---------------------------------------------------------------- lidar

ScanBins::ScanBins(const World& world, const std::vector<Box>& cars, const Pose& world_from_sensor,
                   int columns, double step_rad, double max_range_m)
    : world_(world),
      cars_(cars),
      columns_(columns),
      step_rad_(step_rad),
      max_range_m_(max_range_m) {
  sensor_from_world_ = world_from_sensor.topLeftCorner<3, 3>().transpose();
  origin_ = world_from_sensor.topRightCorner<3, 1>();
  bins_ = (columns_ + kColumnsPerBin - 1) / kColumnsPerBin;
  staging_.resize(static_cast<size_t>(bins_));
  ForEachBoundingBox(world, cars,
                     [this](ScreenBins::Kind kind, uint32_t index, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi) { Add(kind, index, lo, hi); });
  Finish(&staging_, &bin_start_, &items_);
}

void ScanBins::Add(ScreenBins::Kind kind, uint32_t index, const Eigen::Vector3d& lo,
                   const Eigen::Vector3d& hi) {
  // The distance to the box bounds every hit's ray parameter (unit directions) from below.
  const Eigen::Vector3d nearest = origin_.cwiseMax(lo).cwiseMin(hi);
  const double distance = (nearest - origin_).norm();
  if (distance > max_range_m_) return;
  constexpr float kAll = std::numeric_limits<float>::infinity();
  const Candidate candidate{
      distance - 1e-9 * (1.0 + distance), -kAll, kAll, -kAll, kAll, index, kind};
  // The azimuths the box covers are those of its corners seen in the sensor's xy plane
  // (the box projects to the hull of its corners): the complement of the widest gap between
  // them. No gap of half a turn means the sensor's axis runs through the hull: every column.
  double azimuths[8];
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(),
                            (c & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d q = sensor_from_world_ * (p - origin_);
    azimuths[c] = std::atan2(q.y(), q.x());
  }
  std::sort(azimuths, azimuths + 8);
  double gap = azimuths[0] + 2.0 * kPi - azimuths[7];  // across +-pi
  double gap_end = azimuths[0];                        // where the covered range starts
  for (int c = 1; c < 8; ++c) {
    if (azimuths[c] - azimuths[c - 1] > gap) {
      gap = azimuths[c] - azimuths[c - 1];
      gap_end = azimuths[c];
    }
  }
  int first = 0, count = columns_;
  if (distance > 1e-6 && gap > kPi + 1e-6) {
    // Covered: from gap_end counter-clockwise over 2 pi - gap. Column c looks along
    // pi - c * step, so the columns run clockwise: start at the range's counter-clockwise end.
    const double width = 2.0 * kPi - gap;
    double scan_start = kPi - (gap_end + width);  // scan angle of the first covered column
    scan_start -= 2.0 * kPi * std::floor(scan_start / (2.0 * kPi));
    first = static_cast<int>(std::floor(scan_start / step_rad_)) - 1;  // a column of margin
    count = std::min(columns_, static_cast<int>(std::ceil(width / step_rad_)) + 3);
  }
  if (count >= columns_ - kColumnsPerBin) {  // (nearly) all around: every bin once
    for (auto& bin : staging_) bin.push_back(candidate);
    return;
  }
  int last_bin = -1;
  for (int k = 0; k < count; ++k) {
    const int column = ((first + k) % columns_ + columns_) % columns_;
    const int bin = column / kColumnsPerBin;
    if (bin == last_bin) continue;
    staging_[static_cast<size_t>(bin)].push_back(candidate);
    last_bin = bin;
  }
}

size_t ScanBins::CandidateCount(int column) const {
  const size_t b = static_cast<size_t>(column / kColumnsPerBin);
  return bin_start_[b + 1] - bin_start_[b];
}

bool ScanBins::Intersect(const Ray& ray, int column, double t_min, double t_max, Hit* hit) const {
  const size_t b = static_cast<size_t>(column / kColumnsPerBin);
  return IntersectCandidates(world_, cars_, items_.data() + bin_start_[b],
                             items_.data() + bin_start_[b + 1], 0.0f, 0.0f, ray, t_min,
                             std::min(t_max, max_range_m_), hit);
}

}  // namespace idvo::synth
