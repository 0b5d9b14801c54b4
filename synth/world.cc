#include "synth/world.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace idvo::synth {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kCoarseStride = 20;  // coarse path samples every 20 fine samples (2 m)

Eigen::Vector2d Normal(double heading) { return {-std::sin(heading), std::cos(heading)}; }

}  // namespace

// Ray against an oriented box; on a hit fills the face normal and face coordinates.
bool IntersectBox(const Box& box, const Ray& ray, double t_min, double t_max, Hit* hit) {
  const double c = box.cos_yaw, s = box.sin_yaw;
  const Eigen::Vector3d rel = ray.origin - box.center;
  // Into the box frame: rotate by -yaw about z.
  const Eigen::Vector3d o(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y(), rel.z());
  const Eigen::Vector3d d(c * ray.direction.x() + s * ray.direction.y(),
                          -s * ray.direction.x() + c * ray.direction.y(), ray.direction.z());
  double t_near = -kInf, t_far = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < -box.half[k] || o[k] > box.half[k]) return false;
      continue;
    }
    const double inverse = 1.0 / d[k];
    double t0 = (-box.half[k] - o[k]) * inverse;
    double t1 = (box.half[k] - o[k]) * inverse;
    double face_sign = -1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      face_sign = 1.0;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = k;
      sign = face_sign;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (axis < 0 || t_near <= t_min || t_near >= t_max) return false;
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis] = sign;
  const Eigen::Vector3d p = o + t_near * d;
  hit->t = t_near;
  hit->point = ray.origin + t_near * ray.direction;
  hit->normal = Eigen::Vector3d(c * n_local.x() - s * n_local.y(),
                                s * n_local.x() + c * n_local.y(), n_local.z());
  hit->material = box.material;
  hit->seed = box.seed;
  const double height = p.z() + box.half.z();
  if (axis == 0) {
    hit->u = p.y() + box.half.y();
    hit->v = height;
    hit->extra = 2.0 * box.half.y();
  } else if (axis == 1) {
    hit->u = p.x() + box.half.x();
    hit->v = height;
    hit->extra = 2.0 * box.half.x();
  } else {
    hit->u = p.x() + box.half.x();
    hit->v = p.y() + box.half.y();
    hit->extra = -1.0;  // roof or floor
  }
  return true;
}

bool IntersectCylinder(const Cylinder& cyl, const Ray& ray, double t_min, double t_max, Hit* hit) {
  const double ox = ray.origin.x() - cyl.xy.x();
  const double oy = ray.origin.y() - cyl.xy.y();
  const double dx = ray.direction.x(), dy = ray.direction.y();
  const double a = dx * dx + dy * dy;
  double best = t_max;
  bool found = false;
  if (a > 1e-18) {
    const double b = ox * dx + oy * dy;
    const double c = ox * ox + oy * oy - cyl.radius * cyl.radius;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = ray.origin.z() + t * ray.direction.z();
      if (t > t_min && t < best && z >= cyl.z0 && z <= cyl.z1) {
        best = t;
        found = true;
        const double px = ox + t * dx, py = oy + t * dy;
        hit->normal = Eigen::Vector3d(px / cyl.radius, py / cyl.radius, 0.0);
        hit->u = std::atan2(py, px) * cyl.radius;
        hit->v = z;
      }
    }
  }
  if (std::abs(ray.direction.z()) > 1e-15) {
    const double t = (cyl.z1 - ray.origin.z()) / ray.direction.z();
    const double px = ox + t * dx, py = oy + t * dy;
    if (t > t_min && t < best && px * px + py * py <= cyl.radius * cyl.radius) {
      best = t;
      found = true;
      hit->normal = Eigen::Vector3d::UnitZ();
      hit->u = px;
      hit->v = py;
    }
  }
  if (!found) return false;
  hit->t = best;
  hit->point = ray.origin + best * ray.direction;
  hit->material = cyl.material;
  hit->seed = cyl.seed;
  hit->extra = cyl.radius;
  return true;
}

bool IntersectSphere(const Sphere& sphere, const Ray& ray, double t_min, double t_max, Hit* hit) {
  const Eigen::Vector3d oc = ray.origin - sphere.center;
  const double a = ray.direction.squaredNorm();
  const double b = oc.dot(ray.direction);
  const double c = oc.squaredNorm() - sphere.radius * sphere.radius;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= t_min || t >= t_max) return false;
  hit->t = t;
  hit->point = ray.origin + t * ray.direction;
  hit->normal = (hit->point - sphere.center) / sphere.radius;
  hit->material = sphere.material;
  hit->seed = sphere.seed;
  hit->u = hit->point.x() + 0.7 * hit->point.z();
  hit->v = hit->point.y() - 0.7 * hit->point.z();
  hit->extra = sphere.radius;
  return true;
}

void Box::SetYaw(double angle) {
  yaw = angle;
  cos_yaw = std::cos(angle);
  sin_yaw = std::sin(angle);
}

// ---------------------------------------------------------------- path coordinates

bool World::PathCoordinates(const Eigen::Vector2d& xy, double* s_m, double* lateral_m) const {
  const int cx = static_cast<int>(std::floor((xy.x() - path_origin_.x()) / path_cell_m_));
  const int cy = static_cast<int>(std::floor((xy.y() - path_origin_.y()) / path_cell_m_));
  if (cx < 0 || cy < 0 || cx >= path_w_ || cy >= path_h_) return false;
  const size_t cell =
      static_cast<size_t>(cy) * static_cast<size_t>(path_w_) + static_cast<size_t>(cx);
  if (const int32_t k = path_cell_straight_[cell]; k >= 0) {
    const StraightCell& line = straight_[static_cast<size_t>(k)];
    const Eigen::Vector2d rel = xy - line.origin;
    const double s = line.s0 + rel.dot(line.tangent);
    const double l = line.tangent.x() * rel.y() - line.tangent.y() * rel.x();
    if (s >= line.s_min && s <= line.s_max) {
      if (std::abs(l) > kPathQueryRadiusM) return false;
      *s_m = s;
      *lateral_m = l;
      return true;
    }
  }
  const auto& points = path_->points();
  double best = kInf;
  size_t best_i = 0;
  for (uint32_t k = path_cell_start_[cell]; k < path_cell_start_[cell + 1]; ++k) {
    const size_t i = path_cell_items_[k];
    const double d = (points[i].xy - xy).squaredNorm();
    if (d < best) {  // items are sorted by index, so ties keep the lowest index
      best = d;
      best_i = i;
    }
  }
  if (best == kInf) return false;
  // Refine: project onto the two coarse chords around the nearest coarse sample, jump to the
  // fine sample there and descend to the local minimum. Every step depends only on xy, so
  // the answer is a pure function of the point (textures do not change with the viewpoint).
  const size_t last = points.size() - 1;
  double best_u = static_cast<double>(best_i);
  double chord_best = kInf;
  for (int side = -1; side <= 1; side += 2) {
    const long j = static_cast<long>(best_i) + side * kCoarseStride;
    const size_t a =
        std::min(best_i, static_cast<size_t>(std::clamp(j, 0L, static_cast<long>(last))));
    const size_t b =
        std::max(best_i, static_cast<size_t>(std::clamp(j, 0L, static_cast<long>(last))));
    if (a == b) continue;
    const Eigen::Vector2d ab = points[b].xy - points[a].xy;
    const double f = std::clamp((xy - points[a].xy).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d2 = (points[a].xy + f * ab - xy).squaredNorm();
    if (d2 < chord_best) {
      chord_best = d2;
      best_u = static_cast<double>(a) + f * static_cast<double>(b - a);
    }
  }
  size_t i = std::min(last, static_cast<size_t>(std::lround(best_u)));
  auto dist2 = [&](size_t k) { return (points[k].xy - xy).squaredNorm(); };
  for (int guard = 0; guard < 2 * kCoarseStride; ++guard) {
    const double here = dist2(i);
    if (i < last && dist2(i + 1) < here) {
      ++i;
    } else if (i > 0 && dist2(i - 1) < here) {
      --i;
    } else {
      break;
    }
  }
  // Exact foot point on the better of the two fine segments around sample i.
  double best_d2 = kInf;
  double best_s = points[i].s_m;
  double lateral = 0.0;
  for (size_t a : {i > 0 ? i - 1 : i, i}) {
    if (a >= last) continue;
    const Eigen::Vector2d ab = points[a + 1].xy - points[a].xy;
    const double len2 = ab.squaredNorm();
    const Eigen::Vector2d ap = xy - points[a].xy;
    const double f = std::clamp(ap.dot(ab) / len2, 0.0, 1.0);
    const double d2 = (ap - f * ab).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_s = points[a].s_m + f * kPathSpacingM;
      lateral = (ab.x() * ap.y() - ab.y() * ap.x()) >= 0.0 ? 1.0 : -1.0;  // left positive
    }
  }
  if (best_d2 > kPathQueryRadiusM * kPathQueryRadiusM) return false;
  lateral *= std::sqrt(best_d2);  // the distance to the foot point, also where it is a vertex
  *s_m = best_s;
  *lateral_m = lateral;
  return true;
}

bool World::IsRaised(const Eigen::Vector2d& xy) const {
  double s = 0, l = 0;
  if (!PathCoordinates(xy, &s, &l)) return true;
  return l < layout_.right_kerb_l || l > layout_.left_kerb_l;
}

bool World::ClearOfRoad(const Eigen::Vector2d& xy, double margin_m) const {
  double s = 0, l = 0;
  if (!PathCoordinates(xy, &s, &l)) return true;
  return l < layout_.right_kerb_l - margin_m || l > layout_.left_kerb_l + margin_m;
}

// ---------------------------------------------------------------- ground

bool World::IntersectGround(const Ray& ray, double t_max, Hit* hit) const {
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  const double h = layout_.kerb_height_m;
  if (d.z() >= 0.0 || o.z() <= h) return false;
  const double t_top = (h - o.z()) / d.z();
  if (t_top >= t_max) return false;
  const double t_bottom = -o.z() / d.z();
  const Eigen::Vector3d top = o + t_top * d;
  const Eigen::Vector3d bottom = o + t_bottom * d;
  // The lateral offset is 1-Lipschitz in the plane, so a point deep enough inside (or
  // outside) the road decides for the other end of the ray's descent through the kerb
  // height too; usually one query answers everything.
  const double reach = (top - bottom).head<2>().norm();
  double s = 0, l = 0;
  const bool bottom_near = PathCoordinates(bottom.head<2>(), &s, &l);
  const bool bottom_road = bottom_near && l >= layout_.right_kerb_l && l <= layout_.left_kerb_l;
  bool top_raised;
  if (bottom_road && l - reach >= layout_.right_kerb_l && l + reach <= layout_.left_kerb_l) {
    top_raised = false;
  } else {
    double ts = 0, tl = 0;
    const bool top_near = PathCoordinates(top.head<2>(), &ts, &tl);
    top_raised = !top_near || tl < layout_.right_kerb_l || tl > layout_.left_kerb_l;
    if (top_raised) {
      hit->t = t_top;
      hit->point = top;
      hit->normal = Eigen::Vector3d::UnitZ();
      const double pavement_end_r = layout_.right_kerb_l - layout_.right_pavement_m;
      const double pavement_end_l = layout_.left_kerb_l + layout_.left_pavement_m;
      if (top_near && tl > pavement_end_r && tl < pavement_end_l) {
        hit->material = Material::kPavement;
        hit->u = ts;
        hit->v = tl;
      } else {
        hit->material = Material::kLot;
        hit->u = top.x();
        hit->v = top.y();
      }
      hit->extra = tl;
      return true;
    }
  }
  if (bottom_road) {
    if (t_bottom >= t_max) return false;
    hit->t = t_bottom;
    hit->point = bottom;
    hit->normal = Eigen::Vector3d::UnitZ();
    hit->material = Material::kRoad;
    hit->u = s;
    hit->v = l;
    hit->extra = 0.0;
    return true;
  }
  // Over the road at kerb height, over the raised side at road level: the ray meets the kerb
  // face. Locally the path is straight over this short stretch, so the lateral offset is
  // linear along the ray: solve for the kerb line it crosses.
  double ts = 0, tl = 0;
  PathCoordinates(top.head<2>(), &ts, &tl);
  const double kerb = (bottom_near && l > layout_.left_kerb_l) || (!bottom_near && tl > 0)
                          ? layout_.left_kerb_l
                          : layout_.right_kerb_l;
  const double l_bottom =
      bottom_near ? l : (tl > 0 ? layout_.left_kerb_l + reach : layout_.right_kerb_l - reach);
  const double f = std::clamp((kerb - tl) / (l_bottom - tl), 0.0, 1.0);
  const double t_kerb = t_top + f * (t_bottom - t_top);
  if (t_kerb >= t_max) return false;
  hit->t = t_kerb;
  hit->point = o + t_kerb * d;
  const PathPoint p = path_->At(ts);
  const Eigen::Vector2d n = Normal(p.heading_rad) * (kerb > 0 ? -1.0 : 1.0);  // facing the road
  hit->normal = Eigen::Vector3d(n.x(), n.y(), 0.0);
  hit->material = Material::kKerb;
  hit->u = ts + f * (s - ts);
  hit->v = hit->point.z();
  hit->extra = kerb;
  return true;
}

// ---------------------------------------------------------------- objects

void World::AddToGrid(const ObjectRef& ref, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - grid_origin_.x()) / cell_m_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - grid_origin_.y()) / cell_m_)));
  const int x1 =
      std::min(grid_w_ - 1, static_cast<int>(std::floor((hi.x() - grid_origin_.x()) / cell_m_)));
  const int y1 =
      std::min(grid_h_ - 1, static_cast<int>(std::floor((hi.y() - grid_origin_.y()) / cell_m_)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) staging_[static_cast<size_t>(y) * grid_w_ + x].push_back(ref);
  }
}

void World::FinishGrid() {
  cell_start_.assign(staging_.size() + 1, 0);
  for (size_t c = 0; c < staging_.size(); ++c) {
    cell_start_[c + 1] = cell_start_[c] + static_cast<uint32_t>(staging_[c].size());
  }
  cell_items_.clear();
  cell_items_.reserve(cell_start_.back());
  for (auto& cell : staging_) cell_items_.insert(cell_items_.end(), cell.begin(), cell.end());
  // The highest point of each cell's objects (and of the scene): a ray above it meets none.
  cell_top_.assign(staging_.size(), -kInf);
  ceiling_z_ = -kInf;
  for (size_t c = 0; c < staging_.size(); ++c) {
    for (const ObjectRef& ref : staging_[c]) {
      double top = 0.0;
      switch (ref.kind) {
        case Kind::kBox:
          top = boxes_[ref.index].center.z() + boxes_[ref.index].half.z();
          break;
        case Kind::kCylinder:
          top = cylinders_[ref.index].z1;
          break;
        case Kind::kSphere:
          top = spheres_[ref.index].center.z() + spheres_[ref.index].radius;
          break;
      }
      cell_top_[c] = std::max(cell_top_[c], top);
    }
    ceiling_z_ = std::max(ceiling_z_, cell_top_[c]);
  }
  staging_.clear();
  staging_.shrink_to_fit();
}

bool World::IntersectObjects(const Ray& ray, double t_min, double t_max, Hit* hit) const {
  // 2D DDA over the grid (Amanatides and Woo), stopping once a cell starts beyond the best hit.
  const double ox = (ray.origin.x() - grid_origin_.x()) / cell_m_;
  const double oy = (ray.origin.y() - grid_origin_.y()) / cell_m_;
  const double dx = ray.direction.x() / cell_m_;
  const double dy = ray.direction.y() / cell_m_;
  int cx = static_cast<int>(std::floor(ox));
  int cy = static_cast<int>(std::floor(oy));
  if (cx < 0 || cy < 0 || cx >= grid_w_ || cy >= grid_h_) return false;  // cameras are inside
  // Nothing stands above the ceiling: an upward ray ends there (sky rays would otherwise
  // walk the whole grid).
  const double oz = ray.origin.z(), dz = ray.direction.z();
  if (dz > 0.0) t_max = std::min(t_max, (ceiling_z_ - oz) / dz);
  if (t_max <= t_min) return false;
  const int step_x = dx > 0 ? 1 : -1;
  const int step_y = dy > 0 ? 1 : -1;
  const double t_delta_x = std::abs(dx) > 1e-15 ? 1.0 / std::abs(dx) : kInf;
  const double t_delta_y = std::abs(dy) > 1e-15 ? 1.0 / std::abs(dy) : kInf;
  double t_next_x = std::abs(dx) > 1e-15 ? ((dx > 0 ? cx + 1 - ox : ox - cx) / std::abs(dx)) : kInf;
  double t_next_y = std::abs(dy) > 1e-15 ? ((dy > 0 ? cy + 1 - oy : oy - cy) / std::abs(dy)) : kInf;
  double best = t_max;
  bool found = false;
  double t_cell = 0.0;
  // Objects span several cells: remember the last few tested so each is tested once.
  uint32_t recent[8] = {~0U, ~0U, ~0U, ~0U, ~0U, ~0U, ~0U, ~0U};
  int recent_next = 0;
  while (t_cell < best) {
    const size_t cell =
        static_cast<size_t>(cy) * static_cast<size_t>(grid_w_) + static_cast<size_t>(cx);
    // The ray's lowest point inside the cell: at entry going up, at exit going down.
    const double t_exit = std::min(std::min(t_next_x, t_next_y), best);
    const double z_low = oz + dz * (dz > 0.0 ? t_cell : t_exit);
    const uint32_t first = z_low > cell_top_[cell] ? cell_start_[cell + 1] : cell_start_[cell];
    for (uint32_t k = first; k < cell_start_[cell + 1]; ++k) {
      const ObjectRef& ref = cell_items_[k];
      const uint32_t key = (static_cast<uint32_t>(ref.kind) << 30) | ref.index;
      bool seen = false;
      for (uint32_t r : recent) seen = seen || r == key;
      if (seen) continue;
      recent[recent_next] = key;
      recent_next = (recent_next + 1) & 7;
      Hit candidate;
      bool ok = false;
      switch (ref.kind) {
        case Kind::kBox:
          ok = IntersectBox(boxes_[ref.index], ray, t_min, best, &candidate);
          break;
        case Kind::kCylinder:
          ok = IntersectCylinder(cylinders_[ref.index], ray, t_min, best, &candidate);
          break;
        case Kind::kSphere:
          ok = IntersectSphere(spheres_[ref.index], ray, t_min, best, &candidate);
          break;
      }
      if (ok) {
        best = candidate.t;
        *hit = candidate;
        found = true;
      }
    }
    if (t_next_x < t_next_y) {
      t_cell = t_next_x;
      t_next_x += t_delta_x;
      cx += step_x;
    } else {
      t_cell = t_next_y;
      t_next_y += t_delta_y;
      cy += step_y;
    }
    if (cx < 0 || cy < 0 || cx >= grid_w_ || cy >= grid_h_) break;
  }
  return found;
}

bool World::Intersect(const Ray& ray, double t_min, double t_max, const std::vector<Box>& cars,
                      Hit* hit) const {
  bool found = false;
  double best = t_max;
  Hit candidate;
  // Objects first, up to where the ray reaches the road plane (no farther hit can count);
  // the ground (whose texture lookup costs more) only when nothing stands in front of it.
  const double t_plane = ray.direction.z() < 0.0 ? -ray.origin.z() / ray.direction.z() : t_max;
  if (IntersectObjects(ray, t_min, std::min(best, t_plane + 1e-6), &candidate)) {
    best = candidate.t;
    *hit = candidate;
    found = true;
  }
  if (IntersectTerrain(ray, t_min, best, &candidate)) {
    best = candidate.t;
    *hit = candidate;
    found = true;
  }
  for (const Box& car : cars) {
    // Bounding-sphere rejection first: cars are few but every ray meets the list.
    const Eigen::Vector3d oc = ray.origin - car.center;
    const double r2 = car.half.squaredNorm();
    const double a = ray.direction.squaredNorm();
    const double b = oc.dot(ray.direction);
    if (b * b - a * (oc.squaredNorm() - r2) < 0) continue;
    if (IntersectBox(car, ray, t_min, best, &candidate)) {
      best = candidate.t;
      *hit = candidate;
      found = true;
    }
  }
  return found;
}

bool World::IntersectTerrain(const Ray& ray, double t_min, double t_max, Hit* hit) const {
  // Nothing of the terrain stands above the kerb: rays that stay above it miss.
  const double t_kerb_plane = ray.direction.z() < 0.0
                                  ? (layout_.kerb_height_m - ray.origin.z()) / ray.direction.z()
                                  : t_max;
  if (t_kerb_plane >= t_max) return false;
  Hit candidate;
  if (!IntersectGround(ray, t_max, &candidate) || candidate.t <= t_min) return false;
  *hit = candidate;
  return true;
}

std::vector<Box> World::CarsAt(double time_s) const {
  std::vector<Box> boxes;
  boxes.reserve(moving_.size());
  for (const MovingCar& car : moving_) {
    const double travel = car.speed_mps * time_s +
                          car.wobble_m * std::sin(car.wobble_rate * time_s + car.wobble_phase);
    const double s = car.s0_m + car.direction * travel;
    if (s < 5.0 || s > path_->length_m() - 5.0) continue;
    const PathPoint p = path_->At(s);
    const Eigen::Vector2d xy = p.xy + car.lateral_m * Normal(p.heading_rad);
    Box box;
    box.center = Eigen::Vector3d(xy.x(), xy.y(), car.half.z());
    box.half = car.half;
    box.SetYaw(p.heading_rad + (car.direction < 0 ? 3.14159265358979323846 : 0.0));
    box.material = Material::kCar;
    box.seed = car.seed;
    boxes.push_back(box);
  }
  return boxes;
}

// ---------------------------------------------------------------- building the scene

World World::Build(const DriveMotion& drive, const SceneOptions& options, uint64_t seed) {
  World world;
  world.path_ = &drive.path();
  Rng rng(seed);
  world.seed_ = static_cast<uint32_t>(rng.Next());
  world.layout_.right_pavement_m = rng.Uniform(2.5, 4.5);
  world.layout_.left_pavement_m = rng.Uniform(2.5, 4.5);
  const double elevation = rng.Uniform(30.0, 60.0) * 3.14159265358979323846 / 180.0;
  const double azimuth = rng.Uniform(0.0, 6.283185307179586);
  world.sun_ = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                               std::cos(elevation) * std::sin(azimuth), std::sin(elevation));

  const auto& points = world.path_->points();
  Eigen::Vector2d lo = points.front().xy, hi = points.front().xy;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p.xy);
    hi = hi.cwiseMax(p.xy);
  }
  world.IndexPath(lo, hi);

  // The object grid covers the path and everything placed beside it.
  world.grid_origin_ = lo - Eigen::Vector2d::Constant(80.0);
  world.grid_w_ = static_cast<int>(std::ceil((hi.x() - lo.x() + 160.0) / world.cell_m_));
  world.grid_h_ = static_cast<int>(std::ceil((hi.y() - lo.y() + 160.0) / world.cell_m_));
  world.staging_.assign(static_cast<size_t>(world.grid_w_) * world.grid_h_, {});

  world.PlaceBuildings(options, &rng);
  world.PlaceParkedCars(options, &rng);
  world.PlaceLampsAndTrees(&rng);
  world.AddMovingCars(drive, options, &rng);
  world.FinishGrid();
  return world;
}

// Nearest-path cells: each coarse sample registers in every cell within the query radius plus
// the coarse spacing and the cell's half diagonal.
void World::IndexPath(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const auto& points = path_->points();
  const double reach =
      kPathQueryRadiusM + 0.5 * kCoarseStride * kPathSpacingM + path_cell_m_ * 0.7072 + 0.5;
  path_origin_ = lo - Eigen::Vector2d::Constant(reach + path_cell_m_);
  const Eigen::Vector2d extent = hi - lo + Eigen::Vector2d::Constant(2 * (reach + path_cell_m_));
  path_w_ = static_cast<int>(std::ceil(extent.x() / path_cell_m_));
  path_h_ = static_cast<int>(std::ceil(extent.y() / path_cell_m_));
  std::vector<std::vector<uint32_t>> cells(static_cast<size_t>(path_w_) * path_h_);
  const int r = static_cast<int>(std::ceil(reach / path_cell_m_));
  for (size_t i = 0; i < points.size(); i += kCoarseStride) {
    const Eigen::Vector2d q = (points[i].xy - path_origin_) / path_cell_m_;
    const int qx = static_cast<int>(q.x()), qy = static_cast<int>(q.y());
    for (int y = std::max(0, qy - r); y <= std::min(path_h_ - 1, qy + r); ++y) {
      for (int x = std::max(0, qx - r); x <= std::min(path_w_ - 1, qx + r); ++x) {
        const Eigen::Vector2d centre =
            path_origin_ + path_cell_m_ * Eigen::Vector2d(x + 0.5, y + 0.5);
        if ((centre - points[i].xy).norm() <= reach)
          cells[static_cast<size_t>(y) * path_w_ + x].push_back(static_cast<uint32_t>(i));
      }
    }
  }
  // Prune: a sample can be the nearest to some point of the cell only if its distance to
  // the cell is at most the smallest farthest-corner distance over all samples (the
  // classic bound); on a straight road this leaves a handful of candidates per cell.
  const double half = 0.5 * path_cell_m_;
  for (size_t c = 0; c < cells.size(); ++c) {
    if (cells[c].size() < 2) continue;
    const int x = static_cast<int>(c % static_cast<size_t>(path_w_));
    const int y = static_cast<int>(c / static_cast<size_t>(path_w_));
    const Eigen::Vector2d centre = path_origin_ + path_cell_m_ * Eigen::Vector2d(x + 0.5, y + 0.5);
    double bound = kInf;
    for (uint32_t i : cells[c]) {
      const Eigen::Vector2d d =
          (points[i].xy - centre).cwiseAbs() + Eigen::Vector2d::Constant(half);
      bound = std::min(bound, d.norm());
    }
    std::vector<uint32_t> kept;
    for (uint32_t i : cells[c]) {
      const Eigen::Vector2d d =
          ((points[i].xy - centre).cwiseAbs() - Eigen::Vector2d::Constant(half)).cwiseMax(0.0);
      // Keep the chord neighbours' margin: the exact nearest point may lie up to half a
      // coarse spacing away from its nearest coarse sample.
      if (d.norm() <= bound + 0.5 * kCoarseStride * kPathSpacingM) kept.push_back(i);
    }
    cells[c] = std::move(kept);
  }
  // Straight cells: every candidate (with a coarse step either side) on zero curvature.
  path_cell_straight_.assign(cells.size(), -1);
  for (size_t c = 0; c < cells.size(); ++c) {
    if (cells[c].empty()) continue;
    const size_t lo_i =
        cells[c].front() >= 2 * kCoarseStride ? cells[c].front() - 2 * kCoarseStride : 0;
    const size_t hi_i =
        std::min(points.size() - 1, static_cast<size_t>(cells[c].back()) + 2 * kCoarseStride);
    if (lo_i == 0 || hi_i == points.size() - 1) continue;
    bool straight = true;
    for (size_t i = lo_i; i <= hi_i && straight; ++i) straight = points[i].curvature == 0.0;
    if (!straight) continue;
    StraightCell cell;
    cell.origin = points[lo_i].xy;
    cell.tangent = (points[hi_i].xy - points[lo_i].xy).normalized();
    cell.s0 = points[lo_i].s_m;
    cell.s_min = points[lo_i].s_m + kCoarseStride * kPathSpacingM;
    cell.s_max = points[hi_i].s_m - kCoarseStride * kPathSpacingM;
    path_cell_straight_[c] = static_cast<int32_t>(straight_.size());
    straight_.push_back(cell);
  }
  path_cell_start_.assign(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    path_cell_start_[c + 1] = path_cell_start_[c] + static_cast<uint32_t>(cells[c].size());
  }
  for (auto& cell : cells)
    path_cell_items_.insert(path_cell_items_.end(), cell.begin(), cell.end());
}

// Buildings on both sides, fronts beyond the pavement at a per-building set-back.
void World::PlaceBuildings(const SceneOptions& options, Rng* rng_ptr) {
  Rng& rng = *rng_ptr;
  const RoadLayout& L = layout_;
  const double length = path_->length_m();
  for (double side : {-1.0, 1.0}) {
    const double front =
        side > 0 ? L.left_kerb_l + L.left_pavement_m : L.right_kerb_l - L.right_pavement_m;
    double s = rng.Uniform(0.0, 10.0);
    while (s < length) {
      const double width = rng.Uniform(8.0, 28.0);
      const double setback = rng.Chance(0.5) ? 0.0 : rng.Uniform(0.5, 5.0);
      const double depth = rng.Uniform(8.0, 14.0);
      const double height = rng.Uniform(6.0, 19.0);
      const uint32_t box_seed = static_cast<uint32_t>(rng.Next());
      const double s_mid = s + 0.5 * width;
      if (s_mid < length) {
        const PathPoint p = path_->At(s_mid);
        const double l_centre = front + side * (setback + 0.5 * depth);
        Box box;
        const Eigen::Vector2d xy = p.xy + l_centre * Normal(p.heading_rad);
        box.center = Eigen::Vector3d(xy.x(), xy.y(), 0.5 * height);
        box.half = Eigen::Vector3d(0.5 * width, 0.5 * depth, 0.5 * height);
        box.SetYaw(p.heading_rad);
        box.material = Material::kFacade;
        box.seed = box_seed;
        // Every footprint point must stay behind the pavement (this empties the inside of
        // tight turns, which reads as a junction).
        bool clear = true;
        const Eigen::Vector2d ax(std::cos(box.yaw), std::sin(box.yaw)), ay(-ax.y(), ax.x());
        for (double fx : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
          for (double fy : {-1.0, 1.0}) {
            const Eigen::Vector2d q = xy + fx * box.half.x() * ax + fy * box.half.y() * ay;
            clear = clear &&
                    ClearOfRoad(q, side > 0 ? L.left_pavement_m - 0.05 : L.right_pavement_m - 0.05);
          }
        }
        if (clear) {
          const Eigen::Vector2d extent = box.BoundingHalfExtent().head<2>();
          boxes_.push_back(box);
          AddToGrid({Kind::kBox, static_cast<uint32_t>(boxes_.size() - 1)}, xy - extent,
                    xy + extent);
        }
      }
      s += width +
           (rng.Chance(options.building_gap_share) ? rng.Uniform(2.0, 9.0) : rng.Uniform(0.1, 0.6));
    }
  }
}

// Parked cars on the parking strip (right of the ego lane).
void World::PlaceParkedCars(const SceneOptions& options, Rng* rng_ptr) {
  Rng& rng = *rng_ptr;
  const RoadLayout& L = layout_;
  const double length = path_->length_m();
  {
    const double lateral = 0.5 * (L.right_kerb_l + L.right_line_l);
    double s = rng.Uniform(0.0, 8.0);
    while (s < length) {
      const double car_length = rng.Uniform(4.0, 4.9);
      if (rng.Chance(options.parked_car_share)) {
        const PathPoint p = path_->At(s + 0.5 * car_length);
        Box car;
        const Eigen::Vector2d xy = p.xy + lateral * Normal(p.heading_rad);
        car.half =
            Eigen::Vector3d(0.5 * car_length, rng.Uniform(0.85, 0.95), rng.Uniform(0.7, 0.8));
        car.center = Eigen::Vector3d(xy.x(), xy.y(), car.half.z());
        car.SetYaw(p.heading_rad);
        car.material = Material::kCar;
        car.seed = static_cast<uint32_t>(rng.Next());
        bool inside = std::abs(p.curvature) < 1.0 / 40.0;
        const Eigen::Vector2d ax(std::cos(car.yaw), std::sin(car.yaw)), ay(-ax.y(), ax.x());
        for (double fx : {-1.0, 1.0}) {
          for (double fy : {-1.0, 1.0}) {
            double qs = 0, ql = 0;
            const Eigen::Vector2d q = xy + fx * car.half.x() * ax + fy * car.half.y() * ay;
            inside = inside && PathCoordinates(q, &qs, &ql) && ql > L.right_kerb_l + 0.05 &&
                     ql < L.right_line_l + 0.2;
          }
        }
        if (inside) {
          const Eigen::Vector2d extent = car.BoundingHalfExtent().head<2>();
          boxes_.push_back(car);
          AddToGrid({Kind::kBox, static_cast<uint32_t>(boxes_.size() - 1)}, xy - extent,
                    xy + extent);
        }
        s += car_length + rng.Uniform(0.8, 3.0);
      } else {
        s += rng.Uniform(4.0, 14.0);
      }
    }
  }
}

// Street lamps at the kerbs and trees on wide pavements.
void World::PlaceLampsAndTrees(Rng* rng_ptr) {
  Rng& rng = *rng_ptr;
  const RoadLayout& L = layout_;
  auto place = [&](double s, double lateral) {
    const PathPoint p = path_->At(s);
    return Eigen::Vector2d(p.xy + lateral * Normal(p.heading_rad));
  };
  const double length = path_->length_m();
  for (double side : {-1.0, 1.0}) {
    const double kerb = side > 0 ? L.left_kerb_l : L.right_kerb_l;
    const double pavement = side > 0 ? L.left_pavement_m : L.right_pavement_m;
    for (double s = rng.Uniform(0.0, 20.0); s < length; s += rng.Uniform(22.0, 36.0)) {
      const Eigen::Vector2d xy = place(s, kerb + side * 0.5);
      if (!ClearOfRoad(xy, 0.3)) continue;
      Cylinder pole;
      pole.xy = xy;
      pole.radius = 0.09;
      pole.z0 = 0.0;
      pole.z1 = rng.Uniform(5.5, 7.5);
      pole.material = Material::kPole;
      pole.seed = static_cast<uint32_t>(rng.Next());
      cylinders_.push_back(pole);
      AddToGrid({Kind::kCylinder, static_cast<uint32_t>(cylinders_.size() - 1)},
                xy - Eigen::Vector2d::Constant(0.1), xy + Eigen::Vector2d::Constant(0.1));
    }
    if (pavement < 2.6) continue;
    for (double s = rng.Uniform(0.0, 15.0); s < length; s += rng.Uniform(9.0, 26.0)) {
      const Eigen::Vector2d xy = place(s, kerb + side * (pavement - 0.9));
      if (!ClearOfRoad(xy, 0.5)) continue;
      Cylinder trunk;
      trunk.xy = xy;
      trunk.radius = rng.Uniform(0.12, 0.2);
      trunk.z0 = 0.0;
      trunk.z1 = rng.Uniform(2.4, 3.0);
      trunk.material = Material::kTrunk;
      trunk.seed = static_cast<uint32_t>(rng.Next());
      Sphere crown;
      crown.radius = rng.Uniform(1.2, 2.0);
      crown.center = Eigen::Vector3d(xy.x(), xy.y(), trunk.z1 + 0.6 * crown.radius);
      crown.material = Material::kCrown;
      crown.seed = static_cast<uint32_t>(rng.Next());
      cylinders_.push_back(trunk);
      spheres_.push_back(crown);
      AddToGrid({Kind::kCylinder, static_cast<uint32_t>(cylinders_.size() - 1)},
                xy - Eigen::Vector2d::Constant(0.2), xy + Eigen::Vector2d::Constant(0.2));
      AddToGrid({Kind::kSphere, static_cast<uint32_t>(spheres_.size() - 1)},
                xy - Eigen::Vector2d::Constant(crown.radius),
                xy + Eigen::Vector2d::Constant(crown.radius));
    }
  }
}

// Moving cars: faster ones in the ego lane ahead (they pull away), oncoming ones in the other
// lane.
void World::AddMovingCars(const DriveMotion& drive, const SceneOptions& options, Rng* rng_ptr) {
  Rng& rng = *rng_ptr;
  const RoadLayout& L = layout_;
  for (int k = 0; k < options.moving_cars; ++k) {
    MovingCar car;
    car.seed = static_cast<uint32_t>(rng.Next());
    car.half =
        Eigen::Vector3d(rng.Uniform(2.0, 2.4), rng.Uniform(0.85, 0.95), rng.Uniform(0.7, 0.8));
    car.wobble_m = rng.Uniform(0.0, 3.0);
    car.wobble_rate = rng.Uniform(0.05, 0.2);
    car.wobble_phase = rng.Uniform(0.0, 6.283185307179586);
    const double start = drive.options().start_s_m;
    if (k % 2 == 0) {
      car.direction = 1.0;
      car.lateral_m = 0.0;
      // Faster than the ego vehicle can ever drive, so that it never runs into them.
      car.speed_mps = drive.options().max_speed_mps + rng.Uniform(1.5, 4.0);
      car.s0_m = start + rng.Uniform(18.0, 70.0) + 30.0 * k;
    } else {
      car.direction = -1.0;
      car.lateral_m = 0.5 * (L.centre_line_l + L.left_line_l);
      car.speed_mps = rng.Uniform(8.0, 14.0);
      car.s0_m = start + rng.Uniform(60.0, 400.0) + 150.0 * k;
    }
    moving_.push_back(car);
  }
}
}  // namespace idvo::synth
