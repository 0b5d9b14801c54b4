// One training iteration (forward, backward, Adam step) of a configuration on random frames,
// and the data loader's throughput on a store; prints one JSON line per measurement.
//   idvo_bench_train_step step --preset idvo|sfmlearner --size full|cpu|tiny --batch 4
//                              --width 416 --height 128 [--frames F] [--iterations 3]
//   idvo_bench_train_step loader --store S.h5 --batch 4 [--batches 50]
// Peak memory is the process's maximum RSS (run one measurement per process).
#include "common/heap.h"
#include "dataset/sampler.h"
#include "dataset/store.h"
#include "model/batch.h"
#include "model/networks.h"
#include "model/objective.h"
#include "model/options.h"
#include "model/readout.h"

#include <torch/csrc/autograd/profiler.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <vector>

namespace {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

std::string Arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

// What every mode reads from the command line: the preset and size (and their options), the
// batch, the frame size and the window.
struct Setup {
  idvo::model::TrainOptions options;
  int batch = 4, width = 416, height = 128, frames = 5;
};

Setup ReadSetup(int argc, char** argv) {
  Setup s;
  idvo::model::TrainOptions& o = s.options;
  o.preset =
      idvo::ParseEnum<idvo::model::TrainPreset>(Arg(argc, argv, "--preset", "idvo"), "--preset");
  o.size = idvo::ParseEnum<idvo::model::ModelSize>(Arg(argc, argv, "--size", "full"), "--size");
  o.ApplyPresets();
  s.batch = std::stoi(Arg(argc, argv, "--batch", "4"));
  s.width = std::stoi(Arg(argc, argv, "--width", "416"));
  s.height = std::stoi(Arg(argc, argv, "--height", "128"));
  s.frames = std::stoi(
      Arg(argc, argv, "--frames", o.preset == idvo::model::TrainPreset::kSfmLearner ? "3" : "5"));
  torch::set_num_threads(static_cast<int>(std::thread::hardware_concurrency()));
  torch::manual_seed(1);
  return s;
}

// Random frames in [-1, 1] with KITTI-like intrinsics at the frame size, 0.1 s apart.
idvo::model::Batch RandomBatch(const Setup& s) {
  idvo::model::Batch b;
  b.frames = torch::rand({s.batch, s.frames, 3, s.height, s.width}) * 2 - 1;
  b.intrinsics = torch::tensor({{0.58 * s.width, 0.0, 0.5 * s.width},
                                {0.0, 1.92 * s.height, 0.5 * s.height},
                                {0.0, 0.0, 1.0}})
                     .to(torch::kFloat)
                     .unsqueeze(0)
                     .expand({s.batch, 3, 3})
                     .contiguous();
  b.dt_s = torch::full({s.batch, s.frames - 1}, 0.1);
  return b;
}

// The loss terms a bench can turn off, and what turning one off means.
const std::vector<std::string> kTerms = {"ssim", "3d", "dhem", "inertia", "smooth"};

void TurnOff(const std::string& term, idvo::model::LossOptions* l) {
  if (term == "ssim") l->w_ssim = 0.0;
  if (term == "3d") l->w_3d = 0.0;
  if (term == "dhem") l->dhem = false;
  if (term == "inertia") l->inertia = false;
  if (term == "smooth") l->w_smooth = l->w_edge_smooth = l->w_edge_smooth_after = 0.0;
}

int Step(int argc, char** argv) {
  Setup setup = ReadSetup(argc, argv);
  idvo::model::TrainOptions& o = setup.options;
  // --without a,b,...: the step with those terms off, so that the difference to the whole step
  // is what a term costs, forward and backward (ssim, 3d, dhem, inertia, smooth).
  const std::string without = Arg(argc, argv, "--without", "");
  for (const std::string& term : kTerms)
    if (("," + without + ",").find("," + term + ",") != std::string::npos) TurnOff(term, &o.loss);
  const int batch = setup.batch, width = setup.width, height = setup.height, frames = setup.frames;
  const int iterations = std::stoi(Arg(argc, argv, "--iterations", "3"));
  idvo::model::Model model(o.network, frames);
  model.train(true);
  torch::optim::Adam optimizer(model.parameters(), torch::optim::AdamOptions(2e-4));
  const idvo::model::Batch b = RandomBatch(setup);
  // Where the time goes: the depth network alone (forward + backward) on as many frames per
  // window as the objective runs it on (all for iDVO, the target for SfMLearner).
  const int64_t depth_frames =
      idvo::model::ComputeObjective(model, b, o.loss, idvo::model::ObjectiveMode{})
          .disparities[0]
          .size(1);
  const torch::Tensor depth_input = b.frames.slice(1, 0, depth_frames).flatten(0, 1);
  double depth_total = 0;
  for (int i = 0; i <= iterations; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const auto disparities = model.depth->forward(depth_input);
    torch::Tensor sum = disparities[0].sum();
    for (size_t s = 1; s < disparities.size(); ++s) sum = sum + disparities[s].sum();
    optimizer.zero_grad();
    sum.backward();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (i > 0) depth_total += s;
  }
  // And the pose network alone (encoder, LSTM and head, forward + backward).
  double pose_total = 0;
  for (int i = 0; i <= iterations; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const idvo::model::PoseOutput pose = model.pose->forward(b.frames);
    torch::Tensor sum = pose.poses.sum();
    for (const torch::Tensor& m : pose.masks) sum = sum + m.sum();
    optimizer.zero_grad();
    sum.backward();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (i > 0) pose_total += s;
  }
  if (const char* trace = std::getenv("IDVO_TRACE")) {  // a Chrome trace of one step
    torch::autograd::profiler::RecordProfile guard(trace);
    idvo::model::Objective obj =
        idvo::model::ComputeObjective(model, b, o.loss, idvo::model::ObjectiveMode{});
    optimizer.zero_grad();
    obj.total.backward();
  }
  double total = 0;
  for (int i = 0; i <= iterations; ++i) {  // iteration 0 warms up
    const auto start = std::chrono::steady_clock::now();
    idvo::model::Objective obj =
        idvo::model::ComputeObjective(model, b, o.loss, idvo::model::ObjectiveMode{});
    optimizer.zero_grad();
    obj.total.backward();
    optimizer.step();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (i > 0) total += s;
  }
  std::printf(
      "{\"measure\": \"train_step\", \"preset\": \"%s\", \"size\": \"%s\", \"batch\": %d, "
      "\"frames\": %d, "
      "\"width\": %d, \"height\": %d, \"parameters_m\": %.2f, \"seconds_per_iteration\": %.3f, "
      "\"depth_frames\": %lld, \"depth_net_seconds\": %.3f, \"pose_net_seconds\": %.3f, "
      "\"threads\": %d, \"peak_rss_mb\": %.0f, \"without\": "
      "\"%s\"}\n",
      idvo::EnumName(o.preset).c_str(), idvo::EnumName(o.size).c_str(), batch, frames, width,
      height,
      (idvo::model::CountParameters(*model.depth) + idvo::model::CountParameters(*model.pose)) /
          1e6,
      total / iterations, static_cast<long long>(depth_frames), depth_total / iterations,
      pose_total / iterations, torch::get_num_threads(), PeakRssMb(), without.c_str());
  return 0;
}

int Loader(int argc, char** argv) {
  const idvo::dataset::SnippetStore store(Arg(argc, argv, "--store", ""));
  idvo::dataset::SamplerOptions so;
  so.batch = std::stoi(Arg(argc, argv, "--batch", "4"));
  const int batches = std::stoi(Arg(argc, argv, "--batches", "50"));
  idvo::dataset::ShotSampler sampler(store, so);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < batches; ++i) idvo::model::ToBatch(sampler.NextBatch(), torch::kCPU);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "{\"measure\": \"loader\", \"batch\": %d, \"window\": %d, \"width\": %d, \"height\": %d, "
      "\"seconds_per_batch\": %.4f, \"windows_per_s\": %.1f, \"peak_rss_mb\": %.0f}\n",
      so.batch, store.window(), store.width(), store.height(), s / batches, batches * so.batch / s,
      PeakRssMb());
  return 0;
}

// Where the iDVO step's time goes, term by term: the whole step and the step without each term
// (forward + backward + Adam), and the two networks alone, interleaved in one process for
// --rounds rounds so that the machine's drift falls on all alike (each configuration runs one
// untimed step before its timed one); prints the median of each and
// the differences (what a term costs). Terms: ssim, 3d (with its ICP), dhem, inertia, smooth.
int Terms(int argc, char** argv) {
  const Setup setup = ReadSetup(argc, argv);
  const idvo::model::TrainOptions& o = setup.options;
  const int batch = setup.batch, width = setup.width, height = setup.height, frames = setup.frames;
  const int rounds = std::stoi(Arg(argc, argv, "--rounds", "3"));
  idvo::model::Model model(o.network, frames);
  model.train(true);
  torch::optim::Adam optimizer(model.parameters(), torch::optim::AdamOptions(2e-4));
  const idvo::model::Batch b = RandomBatch(setup);
  struct Config {
    std::string name;
    idvo::model::LossOptions loss;
  };
  std::vector<Config> configs = {{"whole step", o.loss}};
  Config all{"without all five", o.loss};
  for (const std::string& term : kTerms) {
    Config c{"without " + term, o.loss};
    TurnOff(term, &c.loss);
    configs.push_back(c);
    TurnOff(term, &all.loss);
  }
  configs.push_back(all);
  auto timed = [](auto&& work) {
    const auto start = std::chrono::steady_clock::now();
    work();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::vector<std::vector<double>> seconds(configs.size() + 2);
  // DispNet alone on as many frames per window as the objective runs it on.
  const torch::Tensor depth_input =
      b.frames
          .slice(1, 0,
                 idvo::model::ComputeObjective(model, b, o.loss, idvo::model::ObjectiveMode{})
                     .disparities[0]
                     .size(1))
          .flatten(0, 1);
  // The first step's terms, before any update: a speed-up must leave them as they were.
  {
    const idvo::model::Objective first =
        idvo::model::ComputeObjective(model, b, o.loss, idvo::model::ObjectiveMode{});
    std::printf("first step's terms:");
    for (size_t t = 0; t < first.terms.size(); ++t)
      std::printf(" %s %.9g", idvo::model::LossTermNames()[t].c_str(),
                  first.terms[t].item<double>());
    std::printf("\n");
  }
  for (int r = 0; r <= rounds; ++r) {  // round 0 warms up
    for (size_t c = 0; c < configs.size(); ++c) {
      auto step = [&] {
        idvo::model::Objective obj =
            idvo::model::ComputeObjective(model, b, configs[c].loss, idvo::model::ObjectiveMode{});
        optimizer.zero_grad();
        obj.total.backward();
        optimizer.step();
      };
      step();  // untimed: the allocator settles on this configuration's tensors first
      const double s = timed(step);
      if (r > 0) seconds[c].push_back(s);
    }
    const double depth = timed([&] {
      const auto d = model.depth->forward(depth_input);
      torch::Tensor sum = d[0].sum();
      for (size_t s = 1; s < d.size(); ++s) sum = sum + d[s].sum();
      optimizer.zero_grad();
      sum.backward();
    });
    const double pose = timed([&] {
      const idvo::model::PoseOutput p = model.pose->forward(b.frames);
      optimizer.zero_grad();
      p.poses.sum().backward();
    });
    if (r > 0) {
      seconds[configs.size()].push_back(depth);
      seconds[configs.size() + 1].push_back(pose);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const double whole = median(seconds[0]);
  std::printf(
      "| part of the %s step (batch %d, %d frames, %dx%d, median of %d rounds) | s | share |\n",
      idvo::EnumName(o.preset).c_str(), batch, frames, width, height, rounds);
  std::printf("|---|---:|---:|\n");
  std::printf("| whole step (forward, backward, Adam) | %.3f | 100 %% |\n", whole);
  const double depth = median(seconds[configs.size()]), pose = median(seconds[configs.size() + 1]);
  std::printf("| DispNet alone, %lld images, forward + backward | %.3f | %.0f %% |\n",
              static_cast<long long>(depth_input.size(0)), depth, 100 * depth / whole);
  std::printf(
      "| pose network alone (encoder + LSTM + head), forward + backward | %.3f | %.0f %% |\n", pose,
      100 * pose / whole);
  for (size_t c = 1; c < configs.size(); ++c) {
    const double cost = whole - median(seconds[c]);
    std::printf("| %s: the step takes %.3f s, so the term costs | %.3f | %.0f %% |\n",
                configs[c].name.c_str(), median(seconds[c]), cost, 100 * cost / whole);
  }
  std::printf("peak RSS %.0f MB\n", PeakRssMb());
  return 0;
}

// Inference at the network's size on random frames, eval mode, no gradients: DispNet images/s
// (batches of --batch), and the pose network's two readings of an N-frame sequence (--frames-n):
// the carried pass (the full trajectory) and every cold snippet of --window frames.
int Infer(int argc, char** argv) {
  const Setup setup = ReadSetup(argc, argv);
  const idvo::model::TrainOptions& o = setup.options;
  const int batch = setup.batch, width = setup.width, height = setup.height, frames = setup.frames;
  const int n = std::stoi(Arg(argc, argv, "--frames-n", "101"));
  const int window = std::stoi(Arg(argc, argv, "--window", "5"));
  idvo::model::Model model(o.network, frames);
  model.train(false);
  torch::NoGradGuard no_grad;
  const torch::Tensor images = torch::rand({batch, 3, height, width}) * 2 - 1;
  auto seconds = [](auto&& work, int repeats) {
    work();  // warm-up
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) work();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
           repeats;
  };
  const double depth_s = seconds([&] { model.depth->forward(images); }, 3);
  const torch::Tensor sequence = torch::rand({n, 3, height, width}) * 2 - 1;
  double carried_s = 0, cold_s = 0;
  std::vector<idvo::Pose> steps;
  std::vector<std::vector<idvo::Pose>> snippets;
  if (o.preset != idvo::model::TrainPreset::kSfmLearner) {
    carried_s =
        seconds([&] { steps = idvo::model::CarriedSteps(model, sequence, torch::kCPU); }, 1);
    cold_s = seconds(
        [&] { snippets = idvo::model::ColdSnippets(model, sequence, window, 16, torch::kCPU); }, 1);
  }
  const torch::Tensor windows = torch::rand({batch, frames, 3, height, width}) * 2 - 1;
  const double pose_s = seconds([&] { model.pose->forward(windows); }, 3);
  // A checksum of the readings, so that a change of the readout shows as a change of numbers.
  double checksum = 0;
  for (const idvo::Pose& p : steps) checksum += p.matrix().sum();
  for (const auto& snippet : snippets)
    for (const idvo::Pose& p : snippet) checksum += p.matrix().sum();
  std::printf(
      "{\"measure\": \"infer\", \"preset\": \"%s\", \"size\": \"%s\", \"width\": %d, "
      "\"height\": %d, \"depth_images_per_s\": %.2f, \"pose_windows_per_s\": %.2f, "
      "\"carried_frames_per_s\": %.2f, \"cold_snippets_per_s\": %.2f, \"sequence\": %d, "
      "\"checksum\": %.12g, \"peak_rss_mb\": %.0f}\n",
      idvo::EnumName(o.preset).c_str(), idvo::EnumName(o.size).c_str(), width, height,
      batch / depth_s, batch / pose_s, carried_s > 0 ? n / carried_s : 0.0,
      cold_s > 0 ? (n - window + 1) / cold_s : 0.0, n, checksum, PeakRssMb());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  idvo::PrepareHeap();  // as idvo-model does (run it with GLIBC_TUNABLES as idvo hands over)
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "step") return Step(argc, argv);
  if (what == "loader") return Loader(argc, argv);
  if (what == "infer") return Infer(argc, argv);
  if (what == "terms") return Terms(argc, argv);
  std::fprintf(stderr,
               "usage: idvo_bench_train_step step|loader|infer|terms [options] (see the source)\n");
  return 2;
}
