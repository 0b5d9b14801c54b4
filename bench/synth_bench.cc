// Google Benchmark of `idvo synth`'s per-frame work at KITTI's 1242x375: one camera image
// (colour + depth), its ray casting alone (through the screen bins and through the world's
// grid, the same hits), the Velodyne scan (64 beams x 2118 columns), the PNG encodings, and
// the whole frame as RunSynth does it (two cameras, scan and depth in parallel; then also
// noised and encoded).
#include "synth/motion.h"
#include "synth/render.h"
#include "synth/rig.h"
#include "synth/screen_bins.h"
#include "synth/synth.h"
#include "synth/world.h"

#include <benchmark/benchmark.h>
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
  View view;  // reused, as idvo synth does
  for (auto _ : state) {
    RenderView(s.world, s.cars, camera, &view);
    benchmark::DoNotOptimize(view.bgr.data);
  }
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

// The encodings idvo synth writes: the camera PNG (sensor noise added first) and the KITTI
// depth PNG.
void BM_EncodeCameraPng(benchmark::State& state) {
  const Scene& s = TheScene();
  View view = RenderView(s.world, s.cars, s.CameraFor(2));
  AddSensorNoise(&view.bgr, 1.0, 3);
  for (auto _ : state) benchmark::DoNotOptimize(EncodeCameraPng(view.bgr));
}
BENCHMARK(BM_EncodeCameraPng)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodeDepthPng(benchmark::State& state) {
  const Scene& s = TheScene();
  const View view = RenderView(s.world, s.cars, s.CameraFor(2));
  for (auto _ : state) benchmark::DoNotOptimize(EncodeDepthPng(view.depth));
}
BENCHMARK(BM_EncodeDepthPng)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StereoFrameWithScanAndDepth(benchmark::State& state) {
  const Scene& s = TheScene();
  VelodyneModel model;
  View a, b;  // reused, as idvo synth does
  for (auto _ : state) {
    std::vector<idvo::ingest::VelodynePoint> scan;
    tbb::parallel_invoke(
        [&] { RenderView(s.world, s.cars, s.CameraFor(2), &a); },
        [&] { RenderView(s.world, s.cars, s.CameraFor(3), &b); },
        [&] { scan = ScanVelodyne(s.world, s.cars, WorldFromVelodyne(s.calib, s.imu), model); });
    benchmark::DoNotOptimize(scan);
  }
}
BENCHMARK(BM_StereoFrameWithScanAndDepth)->Unit(benchmark::kMillisecond)->UseRealTime();

// Everything RunSynth computes for a frame before writing it: both cameras rendered, noised
// and encoded with their depth PNGs, and the scan rendered and formatted.
void BM_StereoFrameEncoded(benchmark::State& state) {
  const Scene& s = TheScene();
  VelodyneModel model;
  for (auto _ : state) {
    std::string png[2], depth[2], scan;
    auto camera = [&](int c) {
      View view = RenderView(s.world, s.cars, s.CameraFor(2 + c));
      AddSensorNoise(&view.bgr, 1.0, static_cast<uint64_t>(c));
      png[c] = EncodeCameraPng(view.bgr);
      depth[c] = EncodeDepthPng(view.depth);
    };
    tbb::parallel_invoke([&] { camera(0); }, [&] { camera(1); },
                         [&] {
                           scan = idvo::ingest::FormatVelodyneScan(ScanVelodyne(
                               s.world, s.cars, WorldFromVelodyne(s.calib, s.imu), model));
                         });
    benchmark::DoNotOptimize(png);
    benchmark::DoNotOptimize(scan);
  }
}
BENCHMARK(BM_StereoFrameEncoded)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
