// How to store training frames: raw pixels + deflate (what HDF5 applies transparently, so h5py
// reads frames without any codec), PNG, or JPEG (lossy). Bytes per 416x128 frame against
// decode time, on frames resized from generated 1242x375 images.
#include "synth/motion.h"
#include "synth/render.h"
#include "synth/rig.h"
#include "synth/world.h"

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <zlib.h>

namespace {

using namespace idvo::synth;

const std::vector<cv::Mat>& Frames() {
  static const std::vector<cv::Mat> frames = [] {
    MotionOptions options;
    options.stop_interval_s = 0;
    const DriveMotion motion = DriveMotion::Generate(20.0, 3, options);
    const World world = World::Build(motion, SceneOptions{}, 4);
    const auto calib = KittiLikeCalibration(1242, 375);
    std::vector<cv::Mat> out;
    for (double t = 1.0; t < 9.0; t += 1.0) {
      Camera c;
      c.k = calib.Intrinsics(2);
      c.width = 1242;
      c.height = 375;
      c.world_from_cam = WorldFromCamera(calib, motion.At(t).WorldFromImu(), 2);
      cv::Mat small;
      cv::resize(RenderView(world, world.CarsAt(t), c).bgr, small, cv::Size(416, 128), 0, 0,
                 cv::INTER_AREA);
      out.push_back(small);
    }
    return out;
  }();
  return frames;
}

// Mean encoded size and decode time per frame of `packed`.
template <typename Bytes>
void ReportSizes(const std::vector<Bytes>& packed, benchmark::State& state) {
  double bytes = 0;
  for (const auto& p : packed) bytes += static_cast<double>(p.size());
  state.counters["kB_per_frame"] = bytes / packed.size() / 1000.0;
  state.counters["decode_ms_per_frame"] = benchmark::Counter(
      static_cast<double>(packed.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Deflate(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  std::vector<std::vector<Bytef>> packed;
  for (const cv::Mat& f : Frames()) {
    uLongf size = compressBound(f.total() * 3);
    std::vector<Bytef> out(size);
    compress2(out.data(), &size, f.data, f.total() * 3, level);
    out.resize(size);
    packed.push_back(out);
  }
  std::vector<Bytef> raw(416 * 128 * 3);
  for (auto _ : state) {
    for (const auto& p : packed) {
      uLongf size = raw.size();
      uncompress(raw.data(), &size, p.data(), p.size());
    }
  }
  ReportSizes(packed, state);
}
BENCHMARK(BM_Deflate)->Arg(1)->Arg(3)->Arg(6)->Unit(benchmark::kMillisecond);

void BM_Codec(benchmark::State& state, const std::string& extension, std::vector<int> params) {
  std::vector<std::vector<uchar>> packed;
  for (const cv::Mat& f : Frames()) {
    std::vector<uchar> out;
    cv::imencode(extension, f, out, params);
    packed.push_back(out);
  }
  for (auto _ : state) {
    for (const auto& p : packed) benchmark::DoNotOptimize(cv::imdecode(p, cv::IMREAD_COLOR));
  }
  ReportSizes(packed, state);
}
BENCHMARK_CAPTURE(BM_Codec, png, std::string(".png"),
                  std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 3})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Codec, jpeg95, std::string(".jpg"),
                  std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 95})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
