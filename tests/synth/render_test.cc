#include "synth/render.h"

#include "synth/motion.h"
#include "synth/rig.h"
#include "synth/world.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace idvo::synth {
namespace {

// One drive and scene for the tests below (rendered at a third of KITTI's resolution, the
// size `prepare` trains at, unless a test asks for more).
struct Fixture {
  explicit Fixture(uint64_t seed, bool stops = false) {
    MotionOptions options;
    options.stop_interval_s = stops ? 12.0 : 0.0;  // with stops: some within the 40 s
    motion = DriveMotion::Generate(40.0, seed, options);
    world = World::Build(motion, SceneOptions{}, seed + 100);
  }
  Camera CameraAt(double t, int width, int height, int cam = 2) const {
    const ingest::RawCalibration calib = KittiLikeCalibration(width, height);
    Camera c;
    c.k = calib.Intrinsics(cam);
    c.width = width;
    c.height = height;
    c.world_from_cam = WorldFromCamera(calib, motion.At(t).WorldFromImu(), cam);
    return c;
  }
  DriveMotion motion;
  World world;
};

double Gray(const cv::Mat& bgr, int v, int u) {
  const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
  return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
}

template <typename T>
double Bilinear(const cv::Mat& m, double u, double v, T (*at)(const cv::Mat&, int, int)) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const double fu = u - u0, fv = v - v0;
  return (1 - fu) * (1 - fv) * at(m, v0, u0) + fu * (1 - fv) * at(m, v0, u0 + 1) +
         (1 - fu) * fv * at(m, v0 + 1, u0) + fu * fv * at(m, v0 + 1, u0 + 1);
}
double GrayAt(const cv::Mat& m, int v, int u) { return Gray(m, v, u); }
double DepthAt(const cv::Mat& m, int v, int u) { return m.at<float>(v, u); }

// Mean absolute grey-level difference between view a and view b warped into a with a's depth
// and the relative pose `b_from_a`, over `mask` pixels (computed with the true pose when
// `mask` is empty: in both views, not occluded, not on a moving car, not sky).
double WarpError(const View& a, const View& b, const Eigen::Matrix3d& k, const Pose& b_from_a,
                 cv::Mat* mask) {
  const bool build_mask = mask->empty();
  if (build_mask) *mask = cv::Mat::zeros(a.depth.size(), CV_8U);
  const Eigen::Matrix3d k_inv = k.inverse();
  double sum = 0;
  size_t count = 0;
  for (int v = 0; v < a.depth.rows; ++v) {
    for (int u = 0; u < a.depth.cols; ++u) {
      const float z = a.depth.at<float>(v, u);
      if (build_mask && (z <= 0 || a.moving.at<uint8_t>(v, u))) continue;
      if (!build_mask && !mask->at<uint8_t>(v, u)) continue;
      const Eigen::Vector3d x =
          b_from_a.topLeftCorner<3, 3>() * (z * k_inv * Eigen::Vector3d(u, v, 1)) +
          b_from_a.topRightCorner<3, 1>();
      if (x.z() <= 0.5) continue;
      const Eigen::Vector3d p = k * x / x.z();
      if (p.x() < 0 || p.y() < 0 || p.x() > a.depth.cols - 2 || p.y() > a.depth.rows - 2) continue;
      if (build_mask) {
        const double zb = Bilinear(b.depth, p.x(), p.y(), DepthAt);
        if (std::abs(zb - x.z()) > 0.03 * x.z()) continue;  // occluded in b (or at an edge)
        if (b.moving.at<uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x()))) continue;
        mask->at<uint8_t>(v, u) = 255;
      }
      sum += std::abs(Gray(a.bgr, v, u) - Bilinear(b.bgr, p.x(), p.y(), GrayAt));
      ++count;
    }
  }
  return count == 0 ? 1e9 : sum / static_cast<double>(count);
}

TEST(RenderView, DepthBackProjectsOntoTheSurfacesHit) {
  const Fixture f(3);
  const Camera camera = f.CameraAt(6.0, 414, 125);
  const View view = RenderView(f.world, f.world.CarsAt(6.0), camera);
  const Eigen::Matrix3d k_inv = camera.k.inverse();
  int road = 0;
  for (int v = 0; v < camera.height; v += 3) {
    for (int u = 0; u < camera.width; u += 3) {
      const float z = view.depth.at<float>(v, u);
      if (z <= 0) continue;
      const Eigen::Vector3d world =
          (camera.world_from_cam * (z * k_inv * Eigen::Vector3d(u, v, 1)).homogeneous()).head<3>();
      // Points on the ground are at z = 0 (road) or at kerb height (pavement): nothing under it.
      EXPECT_GT(world.z(), -1e-4);
      double s = 0, l = 0;
      if (world.z() < 1e-3 && f.world.PathCoordinates(world.head<2>(), &s, &l)) ++road;
    }
  }
  EXPECT_GT(road, 300);  // the lower part of the image is road
  // The sky has no depth, and it is at the top.
  EXPECT_EQ(view.depth.at<float>(0, camera.width / 2) == 0.0f ||
                view.depth.at<float>(0, camera.width / 2) > 5.0f,
            true);
}

TEST(RenderView, WarpingWithTheTruePoseMatchesAndAPerturbedPoseDoesNot) {
  for (uint64_t seed : {4, 5}) {
    const Fixture f(seed);
    const double t0 = 8.0, t1 = 8.0 + 0.1036;
    const Camera a = f.CameraAt(t0, 414, 125), b = f.CameraAt(t1, 414, 125);
    const View va = RenderView(f.world, f.world.CarsAt(t0), a);
    const View vb = RenderView(f.world, f.world.CarsAt(t1), b);
    const Pose b_from_a = InverseRigid(b.world_from_cam) * a.world_from_cam;
    cv::Mat mask;
    const double truth = WarpError(va, vb, a.k, b_from_a, &mask);
    EXPECT_GT(cv::countNonZero(mask), 414 * 125 / 3) << "too few static pixels to judge";
    // One degree of yaw, or 30 cm sideways, is what a pose network must tell apart.
    const Pose yawed =
        MakePose(Eigen::AngleAxisd(kDegToRad, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                 Eigen::Vector3d::Zero()) *
        b_from_a;
    Pose shifted = b_from_a;
    shifted(0, 3) += 0.3;
    const double wrong_yaw = WarpError(va, vb, a.k, yawed, &mask);
    const double wrong_shift = WarpError(va, vb, a.k, shifted, &mask);
    RecordProperty("warp_error_true_seed" + std::to_string(seed), std::to_string(truth));
    EXPECT_LT(truth, 3.0) << "grey levels";
    std::printf("warp error, grey levels: true pose %.2f, 1 deg yaw %.2f, 0.3 m shift %.2f\n",
                truth, wrong_yaw, wrong_shift);
    EXPECT_GT(wrong_yaw, 4.0 * truth);
    EXPECT_GT(wrong_shift, 4.0 * truth);
  }
}

// How much gradient the textures carry where photometric learning needs it: the frame is
// reduced to 416x128 (INTER_AREA, as `prepare` does), its Sobel gradient magnitude averaged
// over 8x8-pixel blocks; a block is flat below 1 grey level per pixel. Sky blocks are
// counted apart (the sky is as flat as KITTI's).
TEST(RenderView, TexturesLeaveFewFlatRegionsAtTheWorkingResolution) {
  double flat_total = 0, blocks_total = 0;
  for (uint64_t seed : {6, 7, 8}) {
    const Fixture f(seed);
    const Camera camera = f.CameraAt(10.0, 1242, 375);
    const View view = RenderView(f.world, f.world.CarsAt(10.0), camera);
    cv::Mat small, gray, depth_small, gx, gy, magnitude;
    cv::resize(view.bgr, small, cv::Size(416, 128), 0, 0, cv::INTER_AREA);
    cv::resize(view.depth, depth_small, cv::Size(416, 128), 0, 0, cv::INTER_NEAREST);
    cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
    gray.convertTo(gray, CV_32F);
    cv::Sobel(gray, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(gray, gy, CV_32F, 0, 1, 3, 1.0 / 8.0);
    cv::magnitude(gx, gy, magnitude);
    for (int by = 0; by < 128; by += 8) {
      for (int bx = 0; bx < 416; bx += 8) {
        const cv::Rect block(bx, by, 8, 8);
        if (cv::countNonZero(depth_small(block) > 0) < 32) continue;  // mostly sky
        blocks_total += 1;
        if (cv::mean(magnitude(block))[0] < 1.0) flat_total += 1;
      }
    }
  }
  const double flat_share = flat_total / blocks_total;
  RecordProperty("flat_block_share", std::to_string(flat_share));
  std::printf("flat 8x8 blocks at 416x128 (non-sky): %.1f %% of %.0f\n", 100 * flat_share,
              blocks_total);
  EXPECT_LT(flat_share, 0.08);
}

TEST(RenderView, MovingCarsAreMasked) {
  const Fixture f(9);
  SceneOptions options;
  options.moving_cars = 6;
  const World world = World::Build(f.motion, options, 77);
  bool seen = false;
  for (double t = 2.0; t < 30.0 && !seen; t += 2.0) {
    const View view = RenderView(world, world.CarsAt(t), f.CameraAt(t, 414, 125));
    seen = cv::countNonZero(view.moving) > 20;
  }
  EXPECT_TRUE(seen) << "no moving car came into view";
}

TEST(RenderView, SameInputsSameImage) {
  const Fixture f(10);
  const Camera camera = f.CameraAt(3.0, 207, 63);
  const View a = RenderView(f.world, f.world.CarsAt(3.0), camera);
  const View b = RenderView(f.world, f.world.CarsAt(3.0), camera);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
}

// Two intersections agree: both miss, or both meet the same object at the same parameter and
// surface coordinates.
bool SameHit(bool found_a, const Hit& a, bool found_b, const Hit& b) {
  return found_a == found_b && (!found_a || (a.t == b.t && a.material == b.material &&
                                             a.seed == b.seed && a.u == b.u && a.v == b.v));
}

// The screen bins must be conservative: every primary ray finds exactly the hit the world's
// grid finds (the same object, at the same parameter), at KITTI's resolution, with cars and
// stops, in both cameras, on straight stretches and in bends, and on images larger than the
// screen (a wide-angle camera sees the boxes that straddle the image plane).
TEST(ScreenBins, FindTheHitsOfTheWorldGridForEveryPixel) {
  const Fixture f(26, /*stops=*/true);  // a stop, and moving cars in view at three instants
  int compared = 0, objects_hit = 0, cars_hit = 0;
  for (const double t : {2.0, 9.0, 17.5, 31.0}) {
    const std::vector<Box> cars = f.world.CarsAt(t);
    for (const int cam : {2, 3}) {
      Camera camera = f.CameraAt(t, 1242, 375, cam);
      if (t > 30.0) camera.k(0, 0) = camera.k(1, 1) = 150.0;  // about 150 degrees wide
      const ScreenBins bins(f.world, cars, camera);
      int mismatches = 0;
      for (int v = 0; v < camera.height; ++v) {
        for (int u = 0; u < camera.width; ++u) {
          const Ray ray = bins.PixelRay(u, v);
          Hit a, b;
          const bool found_a = bins.Intersect(ray, u, v, 1e-4, 1e9, &a);
          const bool found_b = f.world.Intersect(ray, 1e-4, 1e9, cars, &b);
          if (!SameHit(found_a, a, found_b, b) && ++mismatches <= 3) {
            ADD_FAILURE() << "t=" << t << " cam " << cam << " pixel (" << u << ", " << v
                          << "): bins " << found_a << " t " << a.t << " material "
                          << static_cast<int>(a.material) << ", grid " << found_b << " t " << b.t
                          << " material " << static_cast<int>(b.material);
          }
          ++compared;
          objects_hit += found_b && b.material != Material::kRoad &&
                         b.material != Material::kPavement && b.material != Material::kLot &&
                         b.material != Material::kKerb;
          for (const Box& car : cars) cars_hit += found_b && car.seed == b.seed;
        }
      }
      EXPECT_EQ(mismatches, 0) << "t=" << t << " cam " << cam;
    }
  }
  EXPECT_EQ(compared, 8 * 1242 * 375);
  // The comparison covered objects and moving cars, not only the terrain.
  EXPECT_GT(objects_hit, compared / 5);
  EXPECT_GT(cars_hit, 100);
}

// The lidar's azimuth bins likewise: every beam of every column finds the grid's hit, also
// with the sensor right beside parked cars and trees (the bends of drive 23 pass close).
TEST(ScanBins, FindTheHitsOfTheWorldGridForEveryBeam) {
  const Fixture f(23, /*stops=*/true);
  const ingest::RawCalibration calib = KittiLikeCalibration(1242, 375);
  const VelodyneModel model;
  const int columns = static_cast<int>(std::lround(360.0 / model.azimuth_step_deg));
  std::vector<double> elevations = VelodyneElevationsDeg();
  int compared = 0, hits = 0, cars_hit = 0;
  for (const double t : {2.0, 9.0, 17.5, 31.0}) {
    const std::vector<Box> cars = f.world.CarsAt(t);
    const Pose world_from_velo = WorldFromVelodyne(calib, f.motion.At(t).WorldFromImu());
    const ScanBins bins(f.world, cars, world_from_velo, columns, model.azimuth_step_deg * kDegToRad,
                        model.max_range_m);
    const Eigen::Matrix3d rotation = world_from_velo.topLeftCorner<3, 3>();
    const Eigen::Vector3d origin = world_from_velo.topRightCorner<3, 1>();
    int mismatches = 0;
    for (int c = 0; c < columns; ++c) {
      const double azimuth = kPi - c * model.azimuth_step_deg * kDegToRad;
      for (const double elevation_deg : elevations) {
        const double e = elevation_deg * kDegToRad;
        const Ray ray{origin,
                      rotation * Eigen::Vector3d(std::cos(e) * std::cos(azimuth),
                                                 std::cos(e) * std::sin(azimuth), std::sin(e))};
        Hit a, b;
        const bool found_a = bins.Intersect(ray, c, model.min_range_m, model.max_range_m, &a);
        const bool found_b = f.world.Intersect(ray, model.min_range_m, model.max_range_m, cars, &b);
        if (!SameHit(found_a, a, found_b, b) && ++mismatches <= 3) {
          ADD_FAILURE() << "t=" << t << " column " << c << " elevation " << elevation_deg
                        << ": bins " << found_a << " t " << a.t << ", grid " << found_b << " t "
                        << b.t;
        }
        ++compared;
        hits += found_b;
        for (const Box& car : cars) cars_hit += found_b && car.seed == b.seed;
      }
    }
    EXPECT_EQ(mismatches, 0) << "t=" << t;
  }
  EXPECT_EQ(compared, 4 * columns * 64);
  EXPECT_GT(hits, compared / 2);
  EXPECT_GT(cars_hit, 20);
}

TEST(ScanVelodyne, SixtyFourBeamsAtTheRealElevationsAndAzimuthStep) {
  const std::vector<double> elevations = VelodyneElevationsDeg();
  ASSERT_EQ(elevations.size(), 64u);
  EXPECT_NEAR(elevations.front(), 2.0, 1e-12);
  EXPECT_NEAR(elevations.back(), -24.33, 1e-9);
  const Fixture f(11);
  const ingest::RawCalibration calib = KittiLikeCalibration(1242, 375);
  VelodyneModel model;
  model.azimuth_step_deg = 0.4;
  const auto scan = ScanVelodyne(f.world, f.world.CarsAt(5.0),
                                 WorldFromVelodyne(calib, f.motion.At(5.0).WorldFromImu()), model);
  // 900 columns x 64 beams; downward beams always return, upward ones only on buildings.
  EXPECT_GT(scan.size(), 900u * 40u);
  EXPECT_LE(scan.size(), 900u * 64u);
  // The road is the plane z = 0 of the world, 0.93 m below the OXTS unit (whose frame
  // pitches and rolls with the body, by up to a degree in turns): the lowest of the returns
  // within 15 m lie on it.
  const Pose world_from_velo = WorldFromVelodyne(calib, f.motion.At(5.0).WorldFromImu());
  double lowest = 1e9;
  for (const auto& p : scan) {
    const double range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    EXPECT_LE(range, 120.0 + 1e-3);
    EXPECT_GE(range, 0.9);
    EXPECT_GE(p.reflectance, 0.0f);
    EXPECT_LE(p.reflectance, 1.0f);
    if (std::hypot(p.x, p.y) < 15.0) {
      const Eigen::Vector4d q = world_from_velo * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      lowest = std::min(lowest, q.z());
    }
  }
  EXPECT_NEAR(lowest, 0.0, 1e-3);
  EXPECT_NEAR(f.motion.At(5.0).position.z(), 0.93, 1e-12);
}

}  // namespace
}  // namespace idvo::synth
