// Google Benchmark of `idvo synth`'s per-frame work at KITTI's 1242x375: one camera image
// (colour + depth), the Velodyne scan (64 beams x 2118 columns), PNG encoding, and the whole
// frame as RunSynth does it (two cameras, scan and depth, rendered in parallel).
#include "synth/motion.h"
#include "synth/render.h"
#include "synth/rig.h"
#include "synth/screen_bins.h"
#include "synth/world.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <tbb/parallel_invoke.h>

namespace {

using namespace idvo::synth;

struct Scene {
  DriveMotion motion = DriveMotion::Generate(30.0, 7, MotionOptions{});
  World world = World::Build(motion, SceneOptions{}, 8);
  idvo::ingest::RawCalibration calib = KittiLikeCalibration(1242, 375);
  double t = 5.0;
  idvo::Pose imu = motion.At(t).WorldFromImu();
  std::vector<Box> cars = world.CarsAt(t);
  Camera CameraFor(int cam) const {
    Camera c;
    c.k = calib.Intrinsics(cam);
    c.width = 1242;
    c.height = 375;
    c.world_from_cam = WorldFromCamera(calib, imu, cam);
    return c;
  }
};
const Scene& TheScene() {
  static const Scene scene;
  return scene;
}

void BM_RenderOneCamera(benchmark::State& state) {
  const Scene& s = TheScene();
  const Camera camera = s.CameraFor(2);
  for (auto _ : state) benchmark::DoNotOptimize(RenderView(s.world, s.cars, camera));
}
BENCHMARK(BM_RenderOneCamera)->Unit(benchmark::kMillisecond)->UseRealTime();

// Ray casting alone (no shading): the share of RenderView spent finding the hits, through
// the screen bins RenderView uses (building them included) and through the world's grid.
void BM_CastOneCameraBinned(benchmark::State& state) {
  const Scene& s = TheScene();
  const Camera camera = s.CameraFor(2);
  for (auto _ : state) {
    const ScreenBins bins(s.world, s.cars, camera);
    double sum = 0.0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        Hit hit;
        if (bins.Intersect(bins.PixelRay(u, v), u, v, 1e-4, 1e9, &hit)) {
          sum += hit.t;
        }
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_CastOneCameraBinned)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CastOneCameraGrid(benchmark::State& state) {
  const Scene& s = TheScene();
  const Camera camera = s.CameraFor(2);
  const Eigen::Matrix3d k_inv = camera.k.inverse();
  const Eigen::Matrix3d rotation = camera.world_from_cam.topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = camera.world_from_cam.topRightCorner<3, 1>();
  for (auto _ : state) {
    double sum = 0.0;
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        Ray ray{origin, rotation * (k_inv * Eigen::Vector3d(u, v, 1.0))};
        Hit hit;
        if (s.world.Intersect(ray, 1e-4, 1e9, s.cars, &hit)) sum += hit.t;
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_CastOneCameraGrid)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VelodyneScan(benchmark::State& state) {
  const Scene& s = TheScene();
  VelodyneModel model;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        ScanVelodyne(s.world, s.cars, WorldFromVelodyne(s.calib, s.imu), model));
}
BENCHMARK(BM_VelodyneScan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  const Scene& s = TheScene();
  const View view = RenderView(s.world, s.cars, s.CameraFor(2));
  for (auto _ : state) {
    std::vector<uchar> buffer;
    cv::imencode(".png", view.bgr, buffer, {cv::IMWRITE_PNG_COMPRESSION, 1});
    benchmark::DoNotOptimize(buffer);
  }
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoFrameWithScanAndDepth(benchmark::State& state) {
  const Scene& s = TheScene();
  VelodyneModel model;
  for (auto _ : state) {
    View a, b;
    std::vector<idvo::ingest::VelodynePoint> scan;
    tbb::parallel_invoke(
        [&] { a = RenderView(s.world, s.cars, s.CameraFor(2)); },
        [&] { b = RenderView(s.world, s.cars, s.CameraFor(3)); },
        [&] { scan = ScanVelodyne(s.world, s.cars, WorldFromVelodyne(s.calib, s.imu), model); });
    benchmark::DoNotOptimize(scan);
  }
}
BENCHMARK(BM_StereoFrameWithScanAndDepth)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
