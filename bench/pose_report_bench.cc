// Google Benchmark of `idvo evaluate pose` on KITTI odometry 00 (4541 poses): the full
// report (all five metric families, Markdown + JSON + CSV) and each stage alone.
// Data: $IDVO_SHARED_DATA or ../shared/data next to the source tree.
#include "evaluate/evaluate.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

using namespace idvo::evaluate;

std::string DataDir() {
  if (const char* env = std::getenv("IDVO_SHARED_DATA")) return env;
  return std::string(IDVO_SOURCE_DIR) + "/../shared/data";
}
std::string GtPath() { return DataDir() + "/kitti/odometry/poses/00.txt"; }
std::string PredPath() { return DataDir() + "/trajectories/kitti_00/KITTI_00_ORB.txt"; }

struct Inputs {
  Trajectory gt = ReadTrajectory(GtPath());
  Trajectory pred = ReadTrajectory(PredPath());
  PosePairs pairs = MatchByFrame(gt, pred);
};
const Inputs& Data() {
  static const Inputs inputs;
  return inputs;
}

void BM_FullReport(benchmark::State& state) {
  PoseEvalOptions options;
  options.gt_path = GtPath();
  options.pred_path = PredPath();
  for (auto _ : state) {
    const PoseReport report = EvaluatePose(options);
    std::string out = PoseReportMarkdown(report) + PoseReportJson(report);
    for (const auto& [name, csv] : PoseReportCsv(report)) out += csv;
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations() * 4541);
}
BENCHMARK(BM_FullReport)->Unit(benchmark::kMillisecond);

void BM_ReadTwoTrajectories(benchmark::State& state) {
  for (auto _ : state) {
    Trajectory gt = ReadTrajectory(GtPath());
    Trajectory pred = ReadTrajectory(PredPath());
    benchmark::DoNotOptimize(gt);
    benchmark::DoNotOptimize(pred);
  }
}
BENCHMARK(BM_ReadTwoTrajectories)->Unit(benchmark::kMillisecond);

void BM_SnippetAte(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(SnippetAteFromPairs(Data().pairs, Data().gt.frame_ids, 5));
}
BENCHMARK(BM_SnippetAte)->Unit(benchmark::kMillisecond);

void BM_ApeSim3(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(ComputeApe(Data().pairs.gt, Data().pairs.pred, Alignment::kSim3));
}
BENCHMARK(BM_ApeSim3)->Unit(benchmark::kMillisecond);

void BM_Rpe(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(ComputeRpe(Data().pairs.gt, Data().pairs.pred, RpeOptions{}));
}
BENCHMARK(BM_Rpe)->Unit(benchmark::kMillisecond);

void BM_KittiDevkit(benchmark::State& state) {
  KittiOptions options;
  options.precision = state.range(0) == 1 ? idvo::evaluate::KittiPrecision::kFloat32
                                          : idvo::evaluate::KittiPrecision::kFloat64;
  for (auto _ : state) {
    size_t skipped = 0;
    benchmark::DoNotOptimize(
        SummarizeKitti(KittiSegments(Data().gt.world_from_cam, Data().pairs, options, &skipped),
                       skipped, options));
  }
}
BENCHMARK(BM_KittiDevkit)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Smoothness(benchmark::State& state) {
  std::vector<double> times(Data().pairs.size());
  for (size_t i = 0; i < times.size(); ++i) times[i] = 0.1 * static_cast<double>(i);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ComputeSmoothness(Data().pairs.gt, Data().pairs.pred, times, 1.0, SmoothnessOptions{}));
  }
}
BENCHMARK(BM_Smoothness)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (!std::filesystem::exists(GtPath())) {
    std::fprintf(stderr, "bench: %s not found (set IDVO_SHARED_DATA); nothing to measure\n",
                 GtPath().c_str());
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
