#pragma once

#include "common/random.h"
#include "synth/motion.h"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <vector>

namespace idvo::synth {

// A procedural street around a drive's path, made of analytic primitives that are ray cast
// exactly: the road (asphalt with lane markings, a parking strip), kerbs, pavements,
// open lots, buildings (boxes with window and door facades) at varying set-backs, parked
// and moving cars, street lamps and trees. Lateral positions `l` are metres left of the
// vehicle's path (the ego lane is centred on l = 0).

enum class Material : uint8_t {
  kSky = 0,
  kRoad,
  kKerb,
  kPavement,
  kLot,
  kFacade,
  kCar,
  kPole,
  kTrunk,
  kCrown,
};

struct SceneOptions {
  int moving_cars = 4;              // cars driving in both lanes, for the explainability mask
  double parked_car_share = 0.5;    // share of the parking strip occupied
  double building_gap_share = 0.2;  // chance of an alley between two buildings
};

// Layout across the road (metres left of the ego path).
struct RoadLayout {
  double right_kerb_l = -4.2;   // parking strip between -4.2 and -1.75
  double right_line_l = -1.75;  // solid edge line of the ego lane
  double centre_line_l = 1.75;  // dashed centre line
  double left_line_l = 5.25;    // solid edge line of the opposite lane
  double left_kerb_l = 5.5;
  double kerb_height_m = 0.12;
  double right_pavement_m = 3.0;  // widths, chosen per drive
  double left_pavement_m = 3.0;
};

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // need not be unit length
};

struct Hit {
  double t = 0.0;  // ray parameter: point = origin + t * direction
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Material material = Material::kSky;
  uint32_t seed = 0;        // per object: colours and patterns
  double u = 0.0, v = 0.0;  // surface coordinates in metres (face-local, or s and l)
  double extra = 0.0;       // material-specific (facade: face width; car: box height)
};

// An oriented box standing on the ground (buildings, cars).
struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Ones();  // half extents along the box's x, y, z
  double yaw = 0.0;
  double cos_yaw = 1.0;  // cached by SetYaw (ray casting needs them for every test)
  double sin_yaw = 0.0;
  Material material = Material::kFacade;
  uint32_t seed = 0;

  void SetYaw(double angle);
  // Half extents of the axis-aligned box around this one (its bounding box).
  Eigen::Vector3d BoundingHalfExtent() const {
    const double c = std::abs(cos_yaw), s = std::abs(sin_yaw);
    return {c * half.x() + s * half.y(), s * half.x() + c * half.y(), half.z()};
  }
};

struct Cylinder {  // vertical
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  double radius = 0.1, z0 = 0.0, z1 = 1.0;
  Material material = Material::kPole;
  uint32_t seed = 0;
};

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;
  Material material = Material::kCrown;
  uint32_t seed = 0;
};

struct MovingCar {
  double s0_m = 0.0;  // arc length at t = 0
  double speed_mps = 10.0;
  double direction = 1.0;  // +1 with the ego vehicle, -1 oncoming
  double lateral_m = 0.0;
  double wobble_m = 0.0, wobble_rate = 0.0, wobble_phase = 0.0;  // speed variation
  Eigen::Vector3d half = Eigen::Vector3d(2.2, 0.9, 0.75);
  uint32_t seed = 0;
};

// Ray-primitive intersections (exposed for tests): on a hit within (t_min, t_max) they fill
// `hit` (t, point, normal, material, face coordinates) and return true.
bool IntersectBox(const Box& box, const Ray& ray, double t_min, double t_max, Hit* hit);
bool IntersectCylinder(const Cylinder& cylinder, const Ray& ray, double t_min, double t_max,
                       Hit* hit);
bool IntersectSphere(const Sphere& sphere, const Ray& ray, double t_min, double t_max, Hit* hit);

// The scene keeps a pointer to the drive's path: the DriveMotion must outlive the World.
class World {
 public:
  static World Build(const DriveMotion& drive, const SceneOptions& options, uint64_t seed);

  // Closest ray intersection within (t_min, t_max); `cars` are the moving cars at the
  // instant of the ray (CarsAt(time)). The reference: it walks the world's grid for any ray.
  // RenderView and ScanVelodyne bin the scene per image and scan instead (ScreenBins,
  // ScanBins), which find the same hits faster.
  bool Intersect(const Ray& ray, double t_min, double t_max, const std::vector<Box>& cars,
                 Hit* hit) const;

  // The road, kerbs, pavements and lots alone (no objects), with the conventions of Intersect.
  bool IntersectTerrain(const Ray& ray, double t_min, double t_max, Hit* hit) const;

  // The nearest point of the path to `xy`: arc length and signed lateral offset (m, left
  // positive). False when the path is farther than kPathQueryRadiusM.
  bool PathCoordinates(const Eigen::Vector2d& xy, double* s_m, double* lateral_m) const;

  // The moving cars' boxes at time t (also used to tell static from moving pixels).
  std::vector<Box> CarsAt(double time_s) const;

  const RoadLayout& layout() const { return layout_; }
  const Eigen::Vector3d& sun() const { return sun_; }
  uint32_t seed() const { return seed_; }
  size_t object_count() const { return boxes_.size() + cylinders_.size() + spheres_.size(); }
  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Cylinder>& cylinders() const { return cylinders_; }
  const std::vector<Sphere>& spheres() const { return spheres_; }

  static constexpr double kPathQueryRadiusM = 24.0;

 private:
  enum class Kind : uint8_t { kBox, kCylinder, kSphere };
  struct ObjectRef {
    Kind kind;
    uint32_t index;
  };

  bool IsRaised(const Eigen::Vector2d& xy) const;
  bool IntersectGround(const Ray& ray, double t_max, Hit* hit) const;
  bool IntersectObjects(const Ray& ray, double t_min, double t_max, Hit* hit) const;
  // The steps of Build, in its order (each draws from `rng` in turn).
  void IndexPath(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  void PlaceBuildings(const SceneOptions& options, Rng* rng);
  void PlaceParkedCars(const SceneOptions& options, Rng* rng);
  void PlaceLampsAndTrees(Rng* rng);
  void AddMovingCars(const DriveMotion& drive, const SceneOptions& options, Rng* rng);
  void AddToGrid(const ObjectRef& ref, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
  void FinishGrid();
  // True when a footprint point is clear of the road (beyond the kerb plus `margin_m`).
  bool ClearOfRoad(const Eigen::Vector2d& xy, double margin_m) const;

  const Path* path_ = nullptr;
  RoadLayout layout_;
  Eigen::Vector3d sun_ = Eigen::Vector3d(0.3, 0.4, 0.8).normalized();
  uint32_t seed_ = 0;

  std::vector<Box> boxes_;
  std::vector<Cylinder> cylinders_;
  std::vector<Sphere> spheres_;
  std::vector<MovingCar> moving_;

  // Uniform 2D grid over the scene for the static objects (CSR layout).
  Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
  double cell_m_ = 6.0;
  int grid_w_ = 0, grid_h_ = 0;
  std::vector<std::vector<ObjectRef>> staging_;  // during Build
  std::vector<uint32_t> cell_start_;
  std::vector<ObjectRef> cell_items_;
  std::vector<double> cell_top_;  // highest object point per cell (-inf when empty)
  double ceiling_z_ = 0.0;        // highest object point of the scene

  // Nearest-path acceleration: coarse path samples (every 2 m) per 4 m cell.
  Eigen::Vector2d path_origin_ = Eigen::Vector2d::Zero();
  double path_cell_m_ = 4.0;
  int path_w_ = 0, path_h_ = 0;
  std::vector<uint32_t> path_cell_start_;
  std::vector<uint32_t> path_cell_items_;  // fine sample indices (multiples of 20)
  // Cells whose nearest path points all lie on one straight stretch answer in closed form:
  // s = s0 + (xy - p0) . tangent, l = cross(tangent, xy - p0). Index into straight_ or -1.
  struct StraightCell {
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    Eigen::Vector2d tangent = Eigen::Vector2d::UnitX();
    double s0 = 0.0;
    double s_min = 0.0, s_max = 0.0;  // valid range of s (inside the stretch)
  };
  std::vector<int32_t> path_cell_straight_;
  std::vector<StraightCell> straight_;
};

}  // namespace idvo::synth
