#include "synth/world.h"

#include <gtest/gtest.h>

#include <cmath>

namespace idvo::synth {
namespace {

DriveMotion StraightDrive() {
  MotionOptions options;
  options.stop_interval_s = 0;
  return DriveMotion::Simulate(Path::Straight(600.0), 20.0, 1, options);
}

TEST(Primitives, BoxHitsTheNearFaceWithItsNormal) {
  Box box;
  box.center = Eigen::Vector3d(10, 0, 1);
  box.half = Eigen::Vector3d(1, 2, 1);
  box.SetYaw(0.0);
  Hit hit;
  ASSERT_TRUE(IntersectBox(box, Ray{{0, 0.5, 1.2}, {1, 0, 0}}, 0.0, 100.0, &hit));
  EXPECT_NEAR(hit.t, 9.0, 1e-12);
  EXPECT_NEAR((hit.normal - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(hit.u, 2.5, 1e-12);  // across the face from its edge
  EXPECT_NEAR(hit.v, 1.2, 1e-12);  // height above the box's base
  EXPECT_FALSE(IntersectBox(box, Ray{{0, 3.0, 1.0}, {1, 0, 0}}, 0.0, 100.0, &hit));
  EXPECT_FALSE(IntersectBox(box, Ray{{0, 0.5, 1.0}, {1, 0, 0}}, 0.0, 8.0, &hit));  // beyond t_max
}

TEST(Primitives, RotatedBoxMatchesTheRotatedFrame) {
  Box box;
  box.center = Eigen::Vector3d(0, 10, 1);
  box.half = Eigen::Vector3d(3, 1, 1);
  box.SetYaw(kPi / 2);  // long side along y
  Hit hit;
  ASSERT_TRUE(IntersectBox(box, Ray{{0, 0, 1}, {0, 1, 0}}, 0.0, 100.0, &hit));
  EXPECT_NEAR(hit.t, 7.0, 1e-12);
  EXPECT_NEAR((hit.normal - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
}

TEST(Primitives, CylinderSideAndCap) {
  Cylinder c;
  c.xy = Eigen::Vector2d(5, 0);
  c.radius = 0.5;
  c.z0 = 0;
  c.z1 = 3;
  Hit hit;
  ASSERT_TRUE(IntersectCylinder(c, Ray{{0, 0, 1}, {1, 0, 0}}, 0.0, 100.0, &hit));
  EXPECT_NEAR(hit.t, 4.5, 1e-12);
  EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
  ASSERT_TRUE(IntersectCylinder(c, Ray{{5, 0.2, 10}, {0, 0, -1}}, 0.0, 100.0, &hit));
  EXPECT_NEAR(hit.t, 7.0, 1e-12);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
  EXPECT_FALSE(IntersectCylinder(c, Ray{{0, 0, 4}, {1, 0, 0}}, 0.0, 100.0, &hit));  // above it
}

TEST(Primitives, SphereNearSide) {
  Sphere s;
  s.center = Eigen::Vector3d(0, 0, 10);
  s.radius = 2;
  Hit hit;
  ASSERT_TRUE(IntersectSphere(s, Ray{{0, 0, 0}, {0, 0, 2}}, 0.0, 100.0, &hit));
  EXPECT_NEAR(hit.t, 4.0, 1e-12);  // direction of length 2: t = 8 m / 2
  EXPECT_NEAR(hit.normal.z(), -1.0, 1e-12);
}

TEST(World, PathCoordinatesOnAStraightRoad) {
  const DriveMotion drive = StraightDrive();
  const World world = World::Build(drive, SceneOptions{}, 2);
  double s = 0, l = 0;
  ASSERT_TRUE(world.PathCoordinates(Eigen::Vector2d(123.4, 3.2), &s, &l));
  EXPECT_NEAR(s, 123.4, 1e-9);
  EXPECT_NEAR(l, 3.2, 1e-9);  // left of the path is positive
  ASSERT_TRUE(world.PathCoordinates(Eigen::Vector2d(300.0, -7.5), &s, &l));
  EXPECT_NEAR(l, -7.5, 1e-9);
  EXPECT_FALSE(
      world.PathCoordinates(Eigen::Vector2d(300.0, 40.0), &s, &l));  // beyond the query radius
}

TEST(World, PathCoordinatesMatchABruteForceNearestPoint) {
  const DriveMotion drive = DriveMotion::Generate(120.0, 3, MotionOptions{});
  const World world = World::Build(drive, SceneOptions{}, 4);
  const auto& points = drive.path().points();
  Rng rng(5);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const size_t i =
        static_cast<size_t>(rng.Uniform(0.05, 0.95) * static_cast<double>(points.size()));
    const double offset = rng.Uniform(-15.0, 15.0);
    const Eigen::Vector2d q =
        points[i].xy +
        offset * Eigen::Vector2d(-std::sin(points[i].heading_rad), std::cos(points[i].heading_rad));
    // Brute force over every fine segment.
    double best = 1e300, best_s = 0;
    for (size_t a = 0; a + 1 < points.size(); ++a) {
      const Eigen::Vector2d ab = points[a + 1].xy - points[a].xy;
      const double f = std::clamp((q - points[a].xy).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double d = (points[a].xy + f * ab - q).norm();
      if (d < best) {
        best = d;
        best_s = points[a].s_m + f * kPathSpacingM;
      }
    }
    double s = 0, l = 0;
    ASSERT_TRUE(world.PathCoordinates(q, &s, &l));
    EXPECT_NEAR(std::abs(l), best, 1e-6) << "trial " << trial;
    // On the inside of tight turns several arc points are almost equally near; the distance
    // must agree, the arc length where the answer is unique.
    if (std::abs(offset) < 4.0) {
      EXPECT_NEAR(s, best_s, 0.05);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(World, GroundIsRoadKerbAndPavementWhereTheLayoutSaysSo) {
  const DriveMotion drive = StraightDrive();
  const World world = World::Build(drive, SceneOptions{0, 0.0, 0.2}, 2);
  const RoadLayout& layout = world.layout();
  const std::vector<Box> none;
  Hit hit;
  // Straight down in the ego lane: the road surface at z = 0.
  ASSERT_TRUE(world.Intersect(Ray{{100, 0, 1.65}, {0, 0, -1}}, 0.0, 100.0, none, &hit));
  EXPECT_EQ(hit.material, Material::kRoad);
  EXPECT_NEAR(hit.t, 1.65, 1e-12);
  // Straight down on the right pavement: the kerb height.
  ASSERT_TRUE(world.Intersect(Ray{{100, layout.right_kerb_l - 1.0, 1.65}, {0, 0, -1}}, 0.0, 100.0,
                              none, &hit));
  EXPECT_EQ(hit.material, Material::kPavement);
  EXPECT_NEAR(hit.point.z(), layout.kerb_height_m, 1e-12);
  // A ray descending towards the right kerb, 6 cm above the road when it reaches the kerb
  // line, meets the kerb face there (cameras and the Velodyne look down at kerbs).
  ASSERT_TRUE(
      world.Intersect(Ray{{100, 0, 1.0}, {0, layout.right_kerb_l, -0.94}}, 0.0, 100.0, none, &hit));
  EXPECT_EQ(hit.material, Material::kKerb);
  EXPECT_NEAR(hit.point.y(), layout.right_kerb_l, 1e-9);
  EXPECT_NEAR(hit.normal.y(), 1.0, 1e-9);  // facing the road
}

TEST(World, BuildingsAndFurnitureStayOffTheRoad) {
  for (uint64_t seed : {1, 2, 3}) {
    const DriveMotion drive = DriveMotion::Generate(120.0, seed, MotionOptions{});
    const World world = World::Build(drive, SceneOptions{}, seed + 10);
    ASSERT_GT(world.boxes().size(), 20u);
    const RoadLayout& layout = world.layout();
    for (const Box& box : world.boxes()) {
      const Eigen::Vector2d ax(box.cos_yaw, box.sin_yaw), ay(-box.sin_yaw, box.cos_yaw);
      for (double fx : {-1.0, 0.0, 1.0}) {
        for (double fy : {-1.0, 1.0}) {
          const Eigen::Vector2d q =
              box.center.head<2>() + fx * box.half.x() * ax + fy * box.half.y() * ay;
          double s = 0, l = 0;
          if (!world.PathCoordinates(q, &s, &l)) continue;
          if (box.material == Material::kFacade) {
            EXPECT_TRUE(l < layout.right_kerb_l - 2.0 || l > layout.left_kerb_l + 2.0) << l;
          } else {  // parked cars: on the parking strip, never in a lane
            EXPECT_GT(l, layout.right_kerb_l - 0.01);
            EXPECT_LT(l, layout.right_line_l + 0.21);
          }
        }
      }
    }
    for (const Cylinder& c : world.cylinders()) {
      double s = 0, l = 0;
      if (world.PathCoordinates(c.xy, &s, &l)) {
        EXPECT_TRUE(l < layout.right_kerb_l || l > layout.left_kerb_l);
      }
    }
  }
}

TEST(World, MovingCarsMoveAlongTheirLanes) {
  const DriveMotion drive = StraightDrive();
  SceneOptions options;
  options.moving_cars = 2;
  const World world = World::Build(drive, options, 3);
  const auto a = world.CarsAt(1.0);
  const auto b = world.CarsAt(2.0);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_GT(b[0].center.x() - a[0].center.x(), 10.0);  // with the ego vehicle, fast
  EXPECT_LT(b[1].center.x() - a[1].center.x(), -3.0);  // oncoming
  EXPECT_NEAR(a[0].center.y(), 0.0, 1e-9);
  EXPECT_NEAR(a[1].center.y(), 0.5 * (world.layout().centre_line_l + world.layout().left_line_l),
              1e-9);
}

TEST(World, SameSeedSameScene) {
  const DriveMotion drive = DriveMotion::Generate(60.0, 8, MotionOptions{});
  const World a = World::Build(drive, SceneOptions{}, 9);
  const World b = World::Build(drive, SceneOptions{}, 9);
  ASSERT_EQ(a.boxes().size(), b.boxes().size());
  for (size_t i = 0; i < a.boxes().size(); ++i) EXPECT_EQ(a.boxes()[i].center, b.boxes()[i].center);
}

}  // namespace
}  // namespace idvo::synth
