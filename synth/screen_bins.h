#pragma once

#include "common/geometry.h"
#include "synth/world.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace idvo::synth {

// A pinhole camera: pixel (u, v) with integer values at pixel centres (OpenCV's convention),
// u ~ K * x_cam; world_from_cam as in common/geometry.h.
struct Camera {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  int width = 0;
  int height = 0;
  Pose world_from_cam = Pose::Identity();
};

// The scene sorted into screen tiles for one camera, so that a primary ray tests only what
// can stand in its pixel instead of walking the world's grid: for every tile of kTile x kTile
// pixels, the static objects and moving cars whose projection (of their bounding box, clipped
// at the image plane) covers it, nearest first by a lower bound of their depth. A ray stops
// testing once that bound passes its best hit, and the hit it finds is the one
// World::Intersect finds (the bins are conservative by a pixel).
class ScreenBins {
 public:
  static constexpr int kTile = 16;

  // `cars` (the moving cars at the image's time) must outlive the bins.
  ScreenBins(const World& world, const std::vector<Box>& cars, const Camera& camera);

  // The ray through pixel (u, v), its direction scaled so that the ray parameter is the
  // depth (z in the camera frame).
  Ray PixelRay(int u, int v) const {
    return Ray{origin_, (d0_ + static_cast<double>(v) * dv_) + static_cast<double>(u) * du_};
  }

  // Closest hit of `ray`, the PixelRay of pixel (u, v), within (t_min, t_max): objects,
  // cars and the terrain, as World::Intersect.
  bool Intersect(const Ray& ray, int u, int v, double t_min, double t_max, Hit* hit) const;

  // Candidates in a tile (for tests and the benchmark).
  size_t CandidateCount(int tile_u, int tile_v) const;

  // An object of a bin: the world's static boxes, cylinders and spheres, and the moving cars.
  enum class Kind : uint8_t { kBox, kCylinder, kSphere, kCar };
  struct Candidate {
    double near;  // a lower bound of the ray parameter of any hit on the object
    // The object's image (with a pixel of margin) in the coordinates of the bins, when
    // tighter than the bin: rays outside it miss.
    float a_min, a_max, b_min, b_max;
    uint32_t index;
    Kind kind;
  };

 private:
  void Add(Kind kind, uint32_t index, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

  const World& world_;
  const std::vector<Box>& cars_;
  Eigen::Matrix3d k_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d cam_from_world_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d du_ = Eigen::Vector3d::Zero(), dv_ = Eigen::Vector3d::Zero(),
                  d0_ = Eigen::Vector3d::Zero();
  int width_ = 0, height_ = 0;
  int tiles_u_ = 0, tiles_v_ = 0;
  std::vector<std::vector<Candidate>> staging_;  // per tile, while building
  std::vector<uint32_t> tile_start_;             // CSR layout of the sorted lists
  std::vector<Candidate> items_;
};

// The same for a spinning lidar: objects and cars binned by the azimuth columns they can
// cover (every beam of a column tests its bin's list), nearest first by their distance,
// those beyond the maximum range left out. The hits are those of World::Intersect.
class ScanBins {
 public:
  static constexpr int kColumnsPerBin = 8;

  // Column c looks along azimuth pi - c * step (radians, in the sensor frame: x forward,
  // y left), as ScanVelodyne scans; rays from the sensor's origin with unit directions.
  ScanBins(const World& world, const std::vector<Box>& cars, const Pose& world_from_sensor,
           int columns, double step_rad, double max_range_m);

  // Closest hit of `ray` (a unit ray from the sensor in column `column`) in (t_min, t_max),
  // t_max at most the maximum range.
  bool Intersect(const Ray& ray, int column, double t_min, double t_max, Hit* hit) const;

  size_t CandidateCount(int column) const;

 private:
  using Candidate = ScreenBins::Candidate;
  void Add(ScreenBins::Kind kind, uint32_t index, const Eigen::Vector3d& lo,
           const Eigen::Vector3d& hi);

  const World& world_;
  const std::vector<Box>& cars_;
  Eigen::Matrix3d sensor_from_world_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  int columns_ = 0;
  double step_rad_ = 0.0;
  double max_range_m_ = 0.0;
  int bins_ = 0;
  std::vector<std::vector<Candidate>> staging_;
  std::vector<uint32_t> bin_start_;
  std::vector<Candidate> items_;
};

}  // namespace idvo::synth
