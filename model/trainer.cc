#include "model/trainer.h"

#include "common/json_schema.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "dataset/sampler.h"
#include "dataset/store.h"
#include "evaluate/depth_metrics.h"
#include "evaluate/error_stats.h"
#include "evaluate/snippet_ate.h"
#include "flow/travel_direction.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/objective.h"
#include "model/odometry.h"
#include "model/readout.h"

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <optional>
#include <sstream>

namespace idvo::model {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};

extern "C" void OnStopSignal(int signal) { g_stop_signal = signal; }

// SIGINT/SIGTERM ask the loop to write a checkpoint and stop; the previous handlers come back
// when training ends.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    previous_int_ = std::signal(SIGINT, OnStopSignal);
    previous_term_ = std::signal(SIGTERM, OnStopSignal);
  }
  ~StopSignals() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  bool requested() const { return g_stop_signal != 0; }

 private:
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

// --lanes 0: this many lanes per batch slot (consecutive batches share ~1/8 of their lanes).
constexpr int kLanesPerBatchSlot = 8;

// A uniform number in [0, 1) from (seed, iteration, lane): SplitMix64's finaliser.
double UnitHash(uint64_t seed, uint64_t iteration, uint64_t lane) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + iteration * 0xBF58476D1CE4E5B9ULL + lane + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

struct WindowRef {
  uint32_t shot = 0;
  uint32_t start = 0;
};

// Held-out shots spread evenly over the store (deterministic).
std::vector<uint32_t> SpreadShots(size_t count, size_t held) {
  std::vector<uint32_t> out;
  for (size_t j = 0; j < held; ++j) {
    const auto index = static_cast<uint32_t>((j * count) / held + count / (2 * held));
    if (out.empty() || out.back() != index) out.push_back(std::min<uint32_t>(index, count - 1));
  }
  return out;
}

// Windows of the validation shots whose loss is computed (each frame starts one), spread
// evenly when there are more than `limit` (0: all).
std::vector<WindowRef> LossWindows(const dataset::SnippetStore& store,
                                   const std::vector<uint32_t>& shots, int window, int limit) {
  std::vector<WindowRef> all;
  for (uint32_t s : shots) {
    const size_t n = store.shots()[s].size();
    for (size_t start = 0; start + window <= n; ++start)
      all.push_back({s, static_cast<uint32_t>(start)});
  }
  if (limit == 0 || all.size() <= static_cast<size_t>(limit)) return all;
  std::vector<WindowRef> chosen;
  for (int i = 0; i < limit; ++i)
    chosen.push_back(all[(static_cast<size_t>(i) * all.size()) / limit]);
  return chosen;
}

dataset::Sample LoadWindow(const dataset::SnippetStore& store, const WindowRef& ref, int window) {
  const dataset::ShotInfo& info = store.shots()[ref.shot];
  dataset::Sample s;
  s.shot = ref.shot;
  s.start = ref.start;
  s.intrinsics = info.meta.intrinsics;
  for (int i = 0; i < window; ++i) {
    s.frames.push_back(store.ReadFrame(ref.shot, ref.start + i));
    s.timestamps_s.push_back(info.timestamps_s[ref.start + i]);
    if (!info.poses.empty()) s.poses.push_back(info.poses[ref.start + i]);
    if (store.has_depth(ref.shot)) s.depths.push_back(store.ReadDepth(ref.shot, ref.start + i));
  }
  return s;
}

std::vector<Eigen::Vector3d> Positions(const std::vector<Pose>& first_from_cam) {
  std::vector<Eigen::Vector3d> out;
  for (const Pose& p : first_from_cam) out.push_back(p.topRightCorner<3, 1>());
  return out;
}

// Bins of disparity / its image's mean in disparity.csv (the last is open).
const std::vector<double>& DisparityBinEdges() {
  static const std::vector<double> edges = {0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0};
  return edges;
}

struct DisparityStats {
  std::vector<double> saturated;            // per scale: count of disparity > 9.9 (depth < 0.1)
  std::vector<std::vector<double>> counts;  // per scale and bin
  std::vector<double> pixels;               // per scale
  void Add(const std::vector<torch::Tensor>& disparities) {
    const size_t bins = DisparityBinEdges().size();
    for (size_t s = 0; s < disparities.size(); ++s) {
      if (counts.size() <= s) {
        counts.emplace_back(bins, 0.0);
        saturated.push_back(0.0);
        pixels.push_back(0.0);
      }
      const torch::Tensor d = disparities[s].detach().to(torch::kCPU, torch::kFloat).flatten(0, 1);
      const torch::Tensor relative = d / d.mean({1, 2, 3}, /*keepdim=*/true);
      saturated[s] += (d > 9.9).sum().item<double>();
      pixels[s] += static_cast<double>(d.numel());
      const std::vector<double>& edges = DisparityBinEdges();
      for (size_t b = 0; b < bins; ++b) {
        torch::Tensor in = relative >= edges[b];
        if (b + 1 < bins) in = in.logical_and(relative < edges[b + 1]);
        counts[s][b] += in.sum().item<double>();
      }
    }
  }
};

// The depth protocol of validation: the evaluator's metrics (evaluate/depth_metrics.h) over the
// whole image (the stored frames are already cropped), median scaling, 1e-3 to 80 m.
evaluate::DepthMetricOptions ValidationDepthMetric() {
  evaluate::DepthMetricOptions o;
  o.crop = evaluate::DepthCrop::kNone;
  return o;
}

ValidationRecord ValidateModel(Model& model, const dataset::SnippetStore& store,
                               const std::vector<uint32_t>& shots,
                               const std::vector<WindowRef>& loss_windows, int window,
                               const LossOptions& loss, const ObjectiveMode& training_mode,
                               int batch, const torch::Device& device, const Pose* mean_motion,
                               DisparityStats* disparity, bool mirror) {
  ValidationRecord record;
  model.train(false);
  torch::NoGradGuard no_grad;
  ObjectiveMode mode = training_mode;
  mode.warmup = false;
  double loss_sum = 0.0, ratio_sum = 0.0;
  for (size_t first = 0; first < loss_windows.size(); first += static_cast<size_t>(batch)) {
    std::vector<dataset::Sample> samples;
    for (size_t i = first; i < std::min(loss_windows.size(), first + batch); ++i)
      samples.push_back(LoadWindow(store, loss_windows[i], window));
    const Batch b = ToBatch(samples, device);
    const Objective obj = ComputeObjective(model, b, loss, mode);
    loss_sum += obj.total.item<double>() * static_cast<double>(samples.size());
    ratio_sum += obj.translation_over_depth * static_cast<double>(samples.size());
    if (disparity != nullptr) disparity->Add(obj.disparities);
  }
  record.loss_windows = loss_windows.size();
  record.loss = loss_windows.empty() ? std::numeric_limits<double>::quiet_NaN()
                                     : loss_sum / static_cast<double>(loss_windows.size());
  record.translation_over_depth = loss_windows.empty()
                                      ? std::numeric_limits<double>::quiet_NaN()
                                      : ratio_sum / static_cast<double>(loss_windows.size());

  // The pose metrics on every window of every validation shot, read both ways.
  const bool stateful = model.options.pose_net != PoseNetMode::kSfmLearner;
  const evaluate::DepthMetricOptions metric = ValidationDepthMetric();
  std::vector<Pose> constant(1, Pose::Identity());  // the mean-odometry snippet
  if (mean_motion != nullptr) {
    for (int k = 1; k < window; ++k) constant.push_back(constant.back() * *mean_motion);
  }
  std::vector<double> carried, cold, baseline, abs_rel, abs_rel_constant;
  for (uint32_t shot : shots) {
    const dataset::ShotInfo& info = store.shots()[shot];
    if (info.size() < static_cast<size_t>(window)) continue;
    std::vector<torch::Tensor> images;
    for (size_t i = 0; i < info.size(); ++i)
      images.push_back(ImageToTensor(store.ReadFrame(shot, i)));
    const torch::Tensor frames = torch::stack(images);
    // Depth of every frame against the truth, when the store has it.
    if (store.has_depth(shot) && !training_mode.oracle_depth) {
      for (int64_t first = 0; first < frames.size(0); first += 4 * batch) {
        const torch::Tensor chunk =
            frames.slice(0, first, std::min<int64_t>(frames.size(0), first + 4 * batch));
        const torch::Tensor depth =
            (1.0 / model.depth->forward(chunk.to(device))[0]).to(torch::kCPU).contiguous();
        for (int64_t i = 0; i < chunk.size(0); ++i) {
          const cv::Mat truth = store.ReadDepth(shot, static_cast<size_t>(first + i));
          const cv::Mat predicted(truth.rows, truth.cols, CV_32F, depth[i][0].data_ptr<float>());
          const evaluate::DepthErrors e = evaluate::ScoreDepth(predicted, truth, metric);
          if (e.pixels == 0) continue;
          abs_rel.push_back(e.abs_rel);
          abs_rel_constant.push_back(
              evaluate::ScoreDepth(cv::Mat(truth.size(), CV_32F, cv::Scalar(1.0f)), truth, metric)
                  .abs_rel);
        }
      }
    }
    if (info.poses.empty()) continue;
    // The mirror about the principal point's column (the store's intrinsics are at its size).
    const double cx =
        mirror ? info.meta.intrinsics(0, 2) : std::numeric_limits<double>::quiet_NaN();
    const std::vector<std::vector<Pose>> cold_snippets =
        ColdSnippets(model, frames, window, batch, device, cx);
    const std::vector<Pose> steps =
        stateful ? CarriedSteps(model, frames, device, cx) : std::vector<Pose>{};
    for (size_t f = 0; f < cold_snippets.size(); ++f) {
      std::vector<Pose> gt;
      for (int k = 0; k < window; ++k)
        gt.push_back(InverseRigid(info.poses[f]) * info.poses[f + k]);
      const double cold_ate = evaluate::SnippetAte(Positions(gt), Positions(cold_snippets[f]));
      cold.push_back(cold_ate);
      carried.push_back(stateful ? evaluate::SnippetAte(
                                       Positions(gt), Positions(SnippetFromSteps(steps, f, window)))
                                 : cold_ate);
      if (mean_motion != nullptr)
        baseline.push_back(evaluate::SnippetAte(Positions(gt), Positions(constant)));
    }
  }
  model.train(true);
  record.windows = carried.size();
  double unused = 0;
  evaluate::MeanAndStd(carried, &record.ate, &record.ate_std);
  evaluate::MeanAndStd(cold, &record.ate_cold, &record.ate_cold_std);
  evaluate::MeanAndStd(baseline, &record.baseline_ate, &unused);
  record.depth_images = abs_rel.size();
  evaluate::MeanAndStd(abs_rel, &record.abs_rel, &unused);
  evaluate::MeanAndStd(abs_rel_constant, &record.abs_rel_constant, &unused);
  return record;
}

std::string CsvNumber(double v) {
  std::string s;
  AppendCsv(&s, v, ',');
  s.pop_back();
  return s;
}

// Keeps the header and the rows of iterations <= `iteration` (a resumed run rewrites what
// came after its checkpoint).
// A row cut short by a kill (no newline, fewer fields than the header) is dropped too.
void TruncateLog(const std::string& path, int64_t iteration) {
  if (!fs::exists(path)) return;
  const std::string content = ReadTextFile(path);
  std::string kept;
  size_t fields = 0;
  size_t start = 0;
  for (size_t end; (end = content.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = content.substr(start, end - start);
    const size_t commas = static_cast<size_t>(std::count(line.begin(), line.end(), ','));
    if (start == 0) {
      fields = commas;
    } else {
      int64_t row = 0;
      const char* first = line.data();
      const char* comma = first + line.find(',');
      if (commas != fields || std::from_chars(first, comma, row).ptr != comma || row > iteration)
        continue;
    }
    kept += line + "\n";
  }
  WriteFileAtomic(path, kept, Replace::kOwnState);
}

// The direction of travel in the camera from the images of `shots` (flow/travel_direction.h):
// up to `max_pairs` consecutive pairs, evenly spread. With ground-truth poses in the store, the
// truth's median over the same pairs goes into `truth` (for the log; the estimate never sees it).
flow::TravelDirection EstimateTravelDirection(const dataset::SnippetStore& store,
                                              const std::vector<uint32_t>& shots, int max_pairs,
                                              std::optional<flow::TravelDirection>* truth) {
  std::vector<std::pair<uint32_t, size_t>> pairs;
  for (uint32_t s : shots)
    for (size_t i = 0; i + 1 < store.shots()[s].size(); ++i) pairs.emplace_back(s, i);
  const size_t stride = std::max<size_t>(
      1, (pairs.size() + static_cast<size_t>(max_pairs) - 1) / static_cast<size_t>(max_pairs));
  std::vector<std::array<double, 3>> found, true_directions;
  bool all_truth = true;
  for (size_t p = 0; p < pairs.size(); p += stride) {
    const auto [s, i] = pairs[p];
    const dataset::ShotInfo& info = store.shots()[s];
    cv::Mat a, b;
    cv::cvtColor(store.ReadFrame(s, i), a, cv::COLOR_RGB2GRAY);
    cv::cvtColor(store.ReadFrame(s, i + 1), b, cv::COLOR_RGB2GRAY);
    cv::Matx33d k;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) k(r, c) = info.meta.intrinsics(r, c);
    const auto d = flow::PairTravelDirection(a, b, k, flow::TravelDirectionOptions{});
    if (!d) continue;
    found.push_back(*d);
    if (info.poses.empty()) {
      all_truth = false;
    } else {
      const Pose rel = InverseRigid(info.poses[i]) * info.poses[i + 1];
      if (rel(2, 3) > 0) true_directions.push_back({rel(0, 3), rel(1, 3), rel(2, 3)});
    }
  }
  if (all_truth && !true_directions.empty()) *truth = flow::MedianTravelDirection(true_directions);
  return flow::MedianTravelDirection(found);
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<int64_t>(std::lround(seconds));
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h";
  if (s >= 60) out << (s / 60) % 60 << "m";
  out << s % 60 << "s";
  return out.str();
}

// The run's three CSV files (trainer.h), appended to (a resumed run first truncates them to
// its checkpoint's iteration).
class TrainLogs {
 public:
  explicit TrainLogs(const fs::path& run)
      : run_(run),
        log_(Open((run / "log.csv").string(), LogHeader())),
        validation_(Open((run / "validation.csv").string(),
                         "iteration,loss,snippet_ate,snippet_ate_std,mean_odometry_ate,windows,"
                         "snippet_ate_cold,snippet_ate_cold_std,loss_windows,abs_rel,"
                         "abs_rel_constant,depth_images,t_over_depth\n")),
        disparity_(Open((run / "disparity.csv").string(), DisparityHeader())) {}

  void Iteration(int64_t iteration, double elapsed_s, double total,
                 const std::vector<double>& terms, double t_over_depth, double rate) {
    log_ << iteration << "," << CsvNumber(elapsed_s) << "," << CsvNumber(total);
    for (double t : terms) log_ << "," << CsvNumber(t);
    log_ << "," << CsvNumber(t_over_depth) << "," << CsvNumber(rate) << "\n";
  }
  // Throws when a write failed (a full disk): the log must not silently lose rows.
  void Flush() {
    log_.flush();
    Check(log_, "log.csv");
    disparity_.flush();
    Check(disparity_, "disparity.csv");
  }

  void Validation(const ValidationRecord& v, const DisparityStats& disparity) {
    validation_ << v.iteration << "," << CsvNumber(v.loss) << "," << CsvNumber(v.ate) << ","
                << CsvNumber(v.ate_std) << "," << CsvNumber(v.baseline_ate) << "," << v.windows
                << "," << CsvNumber(v.ate_cold) << "," << CsvNumber(v.ate_cold_std) << ","
                << v.loss_windows << "," << CsvNumber(v.abs_rel) << ","
                << CsvNumber(v.abs_rel_constant) << "," << v.depth_images << ","
                << CsvNumber(v.translation_over_depth) << "\n";
    validation_.flush();
    Check(validation_, "validation.csv");
    for (size_t sc = 0; sc < disparity.counts.size(); ++sc) {
      disparity_ << v.iteration << "," << sc << "," << disparity.pixels[sc] << ","
                 << CsvNumber(disparity.saturated[sc] / disparity.pixels[sc]);
      for (double c : disparity.counts[sc])
        disparity_ << "," << CsvNumber(c / disparity.pixels[sc]);
      disparity_ << "\n";
    }
    disparity_.flush();
    Check(disparity_, "disparity.csv");
  }

 private:
  void Check(const std::ofstream& out, const std::string& name) const {
    if (!out) throw InputError((run_ / name).string(), 0, "write failed (is the disk full?)");
  }
  // A missing or empty file gets the header (a run killed before its first flush leaves an
  // empty one), written through at once.
  static std::ofstream Open(const std::string& path, const std::string& header) {
    std::error_code ec;
    const bool fresh = !fs::exists(path) || fs::file_size(path, ec) == 0;
    std::ofstream out(path, std::ios::app);
    if (fresh) out << header << std::flush;
    if (!out) throw InputError(path, 0, "cannot write (is the folder writable?)");
    return out;
  }
  static std::string LogHeader() {
    std::string h = "iteration,elapsed_s,total";
    for (const auto& n : LossTermNames()) h += "," + n;
    return h + ",t_over_depth,iterations_per_s\n";
  }
  static std::string DisparityHeader() {
    std::string h = "iteration,scale,pixels,saturated_share";
    const std::vector<double>& edges = DisparityBinEdges();
    for (size_t b = 0; b < edges.size(); ++b) {
      h += ",share_rel_" + FormatNumber(edges[b], 3) + "_" +
           (b + 1 < edges.size() ? FormatNumber(edges[b + 1], 3) : std::string("inf"));
    }
    return h + "\n";
  }

  fs::path run_;
  std::ofstream log_, validation_, disparity_;
};

// A batch of the sampler with what the trainer needs besides the tensors.
struct FetchedBatch {
  Batch batch;
  std::vector<bool> continues;
  std::vector<int64_t> lanes;  // the sampler lane of each batch slot
};

// What one step leaves for the log.
struct StepResult {
  double total = 0.0;
  std::vector<double> terms;  // LossTermNames() order
  double translation_over_depth = 0.0;
  bool warmup = false;
};

// `idvo train`, as the paper's algorithm reads: set up (run folder, data, model, optimiser,
// resume), then for each iteration a step (a batch, the phase's learning rates, the LSTM lanes'
// states, the objective, one Adam update) and the periodic actions (log, validation,
// checkpoint).
class Trainer {
 public:
  explicit Trainer(const TrainOptions& requested);
  TrainSummary Run();

 private:
  // Setup, in this order (the seed is set before the model is built).
  void OpenRunFolder(const TrainOptions& requested);
  void SplitShots();
  void CheckOracleTruth() const;
  void EstimateDirection();
  void BuildModelAndOptimizer();
  void RestoreCheckpoint();
  void WriteResolvedOptions(const fs::path& folder) const;
  void CreateRunFolder();
  nlohmann::json CheckpointRecord() const;

  // The loop.
  FetchedBatch Fetch();
  void SetPhase(bool warmup);
  LstmState LaneStates(const FetchedBatch& fetched, const torch::Tensor& lane_index) const;
  StepResult Step(const FetchedBatch& fetched);
  void LogStep(const StepResult& step);
  void Validate();
  void SaveLast();
  [[noreturn]] void Diverged(const Objective& obj, double total);
  TrainSummary Finish();

  TrainOptions o_;
  fs::path run_;
  std::string last_path_, best_path_;
  nlohmann::json resume_record_;

  std::unique_ptr<dataset::SnippetStore> store_, val_store_holder_;
  const dataset::SnippetStore* val_store_ = nullptr;
  int window_ = 0;
  torch::Device device_ = torch::kCPU;
  std::vector<uint32_t> train_shots_, val_shots_;
  std::vector<WindowRef> val_windows_;
  bool has_truth_ = false;
  Pose mean_motion_ = Pose::Identity();

  std::unique_ptr<Model> model_;
  ObjectiveMode mode_;
  // With --warmup-pose constant the pose head's bias (the constant motion of the frozen
  // network) is a parameter group of its own, at warmup_motion_lr during the warm-up.
  torch::Tensor motion_bias_;
  std::optional<bool> pose_phase_is_warmup_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  dataset::SamplerOptions sampler_options_;
  std::unique_ptr<dataset::ShotSampler> sampler_;
  // The loader runs one batch ahead on its own thread; the sampler state saved with a
  // checkpoint is the one before that look-ahead.
  std::future<FetchedBatch> next_;
  nlohmann::json sampler_state_;
  nlohmann::json input_;  // the store's geometry, recorded with every checkpoint

  int64_t iteration_ = 0;
  int64_t first_iteration_ = 0;
  LstmState lanes_;  // every sampler lane's LSTM state, [layers, lanes, hidden]
  double best_ = std::numeric_limits<double>::infinity();
  std::unique_ptr<TrainLogs> logs_;
  std::chrono::steady_clock::time_point start_;
  TrainSummary summary_;
};

Trainer::Trainer(const TrainOptions& requested) {
  requested.Check();
  OpenRunFolder(requested);
  store_ = std::make_unique<dataset::SnippetStore>(o_.store);
  window_ = o_.window > 0 ? o_.window : store_->window();
  device_ = ResolveDevice(o_.device, o_.threads);
  torch::manual_seed(o_.seed);
  SplitShots();
  CheckOracleTruth();
  EstimateDirection();
  BuildModelAndOptimizer();
  sampler_options_.batch = o_.batch;
  sampler_options_.lanes = o_.lanes == 0 ? kLanesPerBatchSlot * o_.batch : o_.lanes;
  sampler_options_.window = window_;
  sampler_options_.seed = o_.seed;
  sampler_options_.augment.enabled = o_.augment;
  sampler_options_.shots = train_shots_;
  sampler_ = std::make_unique<dataset::ShotSampler>(*store_, sampler_options_);
  if (o_.resume) RestoreCheckpoint();
  const nlohmann::json& store_options = store_->options();
  input_ = {{"width", store_->width()},
            {"height", store_->height()},
            {"crop_top", store_options.value("crop_top", 0)},
            {"crop_bottom", store_options.value("crop_bottom", 0)},
            {"store", o_.store}};
  sampler_state_ = sampler_->SaveState();
  if (o_.resume) {
    WriteResolvedOptions(run_);
  } else {
    CreateRunFolder();
  }
  logs_ = std::make_unique<TrainLogs>(run_);
  next_ = std::async(std::launch::async, [this] { return Fetch(); });
}

// A fresh run folder appears whole, with its options and the untrained network as
// checkpoints/last.pt: a run killed at any moment after it appeared continues with --resume.
// With --force, an old folder is replaced only then (not when the command starts).
void Trainer::CreateRunFolder() {
  StagedDirectory staged(run_.string(), o_.force);
  const fs::path folder = staged.staging();
  try {
    WriteResolvedOptions(folder);
    SaveCheckpoint((folder / "checkpoints" / "last.pt").string(), *model_, optimizer_.get(), lanes_,
                   CheckpointRecord());
  } catch (const InputError& e) {
    throw InputError(staged.Shown(e.what()));  // the run folder, not its staging folder
  }
  staged.Commit();
  summary_.last_checkpoint = last_path_;
}

// A resume takes the recorded options (and the command's per-invocation settings); a fresh
// run needs the folder not to exist, or --force.
void Trainer::OpenRunFolder(const TrainOptions& requested) {
  run_ = requested.run_dir;
  last_path_ = (run_ / "checkpoints" / "last.pt").string();
  best_path_ = (run_ / "checkpoints" / "best.pt").string();
  o_ = requested;
  if (requested.resume) {
    if (!fs::exists(last_path_))
      throw InputError(last_path_, 0, "no checkpoint to resume from (--resume needs a run folder)");
    resume_record_ = ReadCheckpointRecord(last_path_);
    o_ = TrainOptionsFromRecord(resume_record_.at("options"), requested, last_path_);
    o_.resume = true;
    LogInfo("resuming " + run_.string() + " at iteration " +
            std::to_string(resume_record_.at("iteration").get<int64_t>()) +
            " with its recorded options (only --iterations, --device, --threads and logging "
            "flags apply)");
    return;
  }
  if (fs::exists(run_) && !requested.force) {
    throw InputError(run_.string(), 0,
                     "already exists (use --resume to continue it, or --force to replace it)");
  }
  CheckOutputPath(run_.string(), requested.force);
}

// The training shots and the validation shots: those of --val-store, or a share of the
// store's spread evenly over it.
void Trainer::SplitShots() {
  for (uint32_t i = 0; i < store_->shots().size(); ++i) train_shots_.push_back(i);
  if (o_.val_store.empty() && o_.val_fraction > 0.0 && train_shots_.size() >= 2) {
    const size_t held = std::max<size_t>(
        1, static_cast<size_t>(
               std::lround(o_.val_fraction * static_cast<double>(train_shots_.size()))));
    val_shots_ = SpreadShots(train_shots_.size(), std::min(held, train_shots_.size() - 1));
    std::vector<uint32_t> rest;
    for (uint32_t s : train_shots_)
      if (std::find(val_shots_.begin(), val_shots_.end(), s) == val_shots_.end()) rest.push_back(s);
    train_shots_ = rest;
  }
  if (!o_.val_store.empty()) {
    val_store_holder_ = std::make_unique<dataset::SnippetStore>(o_.val_store);
    for (uint32_t i = 0; i < val_store_holder_->shots().size(); ++i) val_shots_.push_back(i);
  }
  val_store_ = val_store_holder_ ? val_store_holder_.get() : store_.get();
  val_windows_ = LossWindows(*val_store_, val_shots_, window_, o_.validation_windows);
  has_truth_ = !store_->shots().empty();
  for (uint32_t s : train_shots_) has_truth_ = has_truth_ && !store_->shots()[s].poses.empty();
  if (has_truth_) mean_motion_ = MeanRelativeMotion(*store_, train_shots_);
}

void Trainer::CheckOracleTruth() const {
  if (o_.oracle_pose && !has_truth_)
    throw InputError(o_.store, 0, "--oracle-pose needs ground-truth poses in every training shot");
  if (!o_.oracle_depth) return;
  for (uint32_t s : train_shots_) {
    if (!store_->has_depth(s)) {
      throw InputError(o_.store, 0,
                       "--oracle-depth needs ground-truth depth in every training shot (shot " +
                           store_->shots()[s].name +
                           " has none: prepare the drives with depth PNGs or Velodyne scans)");
    }
  }
}

// --travel-direction images: the direction of travel from the training images, where the
// pose head's constant motion starts (or what the vehicle model's translation follows).
void Trainer::EstimateDirection() {
  const bool used =
      o_.network.init_forward != 0.0 || o_.network.motion_model == MotionModel::kVehicle;
  if (o_.resume || o_.travel_direction != TravelDirectionSource::kImages ||
      o_.network.pose_net != PoseNetMode::kIdvo || !used || o_.oracle_pose)
    return;
  std::optional<flow::TravelDirection> truth;
  const flow::TravelDirection d =
      EstimateTravelDirection(*store_, train_shots_, o_.travel_direction_pairs, &truth);
  std::string line =
      "direction of travel in the camera, from the training images (five-point, median of " +
      std::to_string(d.pairs) + " pairs): tx/tz " + FormatNumber(d.x_over_z, 3) + ", ty/tz " +
      FormatNumber(d.y_over_z, 3);
  if (truth)
    line += " (the store's poses, same pairs: " + FormatNumber(truth->x_over_z, 3) + ", " +
            FormatNumber(truth->y_over_z, 3) + ")";
  if (d.pairs == 0) {
    line = "no pair of training images gave a direction of travel: straight ahead";
  } else {
    o_.network.direction_x = std::clamp(d.x_over_z, -1.0, 1.0);
    o_.network.direction_y = std::clamp(d.y_over_z, -1.0, 1.0);
  }
  LogInfo(line);
}

void Trainer::BuildModelAndOptimizer() {
  model_ = std::make_unique<Model>(o_.network, window_);
  if (!o_.init_depth.empty() && !o_.resume) LoadDepthInto(o_.init_depth, model_.get(), torch::kCPU);
  model_->to(device_);
  model_->train(true);
  mode_.oracle_pose = o_.oracle_pose;
  mode_.oracle_depth = o_.oracle_depth;
  if (o_.warmup_pose == WarmupPose::kConstant)
    motion_bias_ = model_->pose->named_parameters()["pose_head.bias"];
  std::vector<torch::Tensor> parameters;
  for (const torch::Tensor& p : model_->parameters())
    if (!motion_bias_.defined() || !p.is_same(motion_bias_)) parameters.push_back(p);
  // With --oracle-pose the depth is metric: a learnt global scale (log metres) takes it from
  // the network's ~0.2 m at start-up to the scene's scale at once.
  if (o_.oracle_pose) {
    mode_.log_depth_scale = torch::full({}, std::log(50.0), torch::TensorOptions().device(device_))
                                .set_requires_grad(true);
    parameters.push_back(mode_.log_depth_scale);
  }
  const auto adam = torch::optim::AdamOptions(o_.learning_rate).betas({o_.beta1, o_.beta2});
  std::vector<torch::optim::OptimizerParamGroup> groups = {torch::optim::OptimizerParamGroup(
      parameters, std::make_unique<torch::optim::AdamOptions>(adam))};
  if (motion_bias_.defined()) {
    groups.emplace_back(std::vector<torch::Tensor>{motion_bias_},
                        std::make_unique<torch::optim::AdamOptions>(adam));
  }
  optimizer_ = std::make_unique<torch::optim::Adam>(groups, adam);
}

// --resume: weights, Adam's moments, the lanes' LSTM states, the sampler, the best metric and
// the depth scale of last.pt; the logs lose the rows after it.
void Trainer::RestoreCheckpoint() {
  LoadCheckpointInto(last_path_, model_.get(), optimizer_.get(), &lanes_, device_);
  iteration_ = resume_record_.at("iteration").get<int64_t>();
  sampler_->RestoreState(resume_record_.at("sampler"), last_path_);
  if (lanes_.defined() && lanes_.h.size(1) != sampler_options_.lanes) {
    throw InputError(last_path_, 0,
                     "holds the LSTM state of " + std::to_string(lanes_.h.size(1)) +
                         " lanes, the run uses " + std::to_string(sampler_options_.lanes));
  }
  best_ = resume_record_.value("best_metric", std::numeric_limits<double>::infinity());
  if (mode_.log_depth_scale.defined()) {
    torch::NoGradGuard no_grad;
    mode_.log_depth_scale.fill_(resume_record_.value("log_depth_scale", std::log(50.0)));
  }
  summary_.first_iteration = iteration_;
  TruncateLog((run_ / "log.csv").string(), iteration_);
  TruncateLog((run_ / "validation.csv").string(), iteration_);
  TruncateLog((run_ / "disparity.csv").string(), iteration_);
}

void Trainer::WriteResolvedOptions(const fs::path& folder) const {
  nlohmann::json resolved = ToJson(o_);
  resolved["store_window"] = store_->window();
  resolved["window_used"] = window_;
  resolved["lanes_used"] = sampler_options_.lanes;
  resolved["augmentation"] = FieldsToJson(sampler_options_.augment);
  resolved["train_shots"] = train_shots_.size();
  resolved["val_shots"] = val_shots_.size();
  resolved["device_used"] = device_.str();
  resolved["threads_used"] = torch::get_num_threads();
  resolved["tool_version"] = kVersion;
  WriteFileAtomic((folder / "options.json").string(), DumpJson(resolved, 2) + "\n", Replace::kOwnState);
}

nlohmann::json Trainer::CheckpointRecord() const {
  nlohmann::json r;
  r["iteration"] = iteration_;
  r["options"] = ToJson(o_);
  r["sampler"] = sampler_state_;
  r["input"] = input_;
  if (std::isfinite(best_)) r["best_metric"] = best_;
  if (mode_.log_depth_scale.defined()) r["log_depth_scale"] = mode_.log_depth_scale.item<double>();
  return r;
}

FetchedBatch Trainer::Fetch() {
  std::vector<dataset::Sample> samples = sampler_->NextBatch();
  FetchedBatch f;
  for (const auto& s : samples) {
    f.continues.push_back(s.continues);
    f.lanes.push_back(s.lane);
  }
  f.batch = ToBatch(samples, device_);
  return f;
}

// The learning rates and the pose weights that learn in this phase: in the warm-up none
// ("frozen"), the head's bias alone ("constant", at warmup_motion_lr) or all ("trained"); after
// it, all, at --lr-after-warmup when given. The others need no gradient.
void Trainer::SetPhase(bool warmup) {
  const double lr = !warmup && o_.learning_rate_after_warmup > 0.0 ? o_.learning_rate_after_warmup
                                                                   : o_.learning_rate;
  auto& param_groups = optimizer_->param_groups();
  for (size_t g = 0; g < param_groups.size(); ++g) {
    const double group_lr = g == 1 && warmup ? o_.warmup_motion_lr : lr;  // 1: motion_bias
    static_cast<torch::optim::AdamOptions&>(param_groups[g].options()).lr(group_lr);
  }
  mode_.warmup = warmup;
  if (pose_phase_is_warmup_ == warmup) return;
  pose_phase_is_warmup_ = warmup;
  const bool all = !warmup || o_.warmup_pose == WarmupPose::kTrained;
  for (torch::Tensor& p : model_->pose->parameters())
    p.set_requires_grad(all || (motion_bias_.defined() && p.is_same(motion_bias_)));
}

// The LSTM state each batch slot starts from: its lane's when its window follows the previous
// one, except for a share of cold starts (drawn from the seed, iteration and lane: nothing to
// save); zeros otherwise.
LstmState Trainer::LaneStates(const FetchedBatch& fetched, const torch::Tensor& lane_index) const {
  LstmState state;
  if (!o_.carry_state || !lanes_.defined()) return state;
  std::vector<float> keep;
  for (size_t slot = 0; slot < fetched.continues.size(); ++slot) {
    const bool cold = UnitHash(o_.seed, static_cast<uint64_t>(iteration_),
                               static_cast<uint64_t>(fetched.lanes[slot])) < o_.cold_share;
    keep.push_back(fetched.continues[slot] && !cold ? 1.0f : 0.0f);
  }
  const torch::Tensor mask = torch::tensor(keep).to(device_).view({1, -1, 1});
  state.h = lanes_.h.index_select(1, lane_index) * mask;
  state.c = lanes_.c.index_select(1, lane_index) * mask;
  return state;
}

StepResult Trainer::Step(const FetchedBatch& fetched) {
  StepResult result;
  result.warmup = iteration_ < o_.warmup_iterations;
  SetPhase(result.warmup);
  const torch::Tensor lane_index = torch::tensor(fetched.lanes, torch::kLong).to(device_);
  Objective obj =
      ComputeObjective(*model_, fetched.batch, o_.loss, mode_, LaneStates(fetched, lane_index));
  result.total = obj.total.item<double>();
  if (iteration_ + 1 == o_.fail_at_iteration)
    result.total = std::numeric_limits<double>::quiet_NaN();
  if (!std::isfinite(result.total)) Diverged(obj, result.total);
  optimizer_->zero_grad();
  obj.total.backward();
  optimizer_->step();
  if (obj.pose.state.defined()) {
    const torch::Tensor h = obj.pose.state.h.detach(), c = obj.pose.state.c.detach();
    if (!lanes_.defined()) {
      const int64_t all = sampler_options_.lanes;
      lanes_ = {torch::zeros({h.size(0), all, h.size(2)}, h.options()),
                torch::zeros({c.size(0), all, c.size(2)}, c.options())};
    }
    lanes_.h.index_copy_(1, lane_index, h);
    lanes_.c.index_copy_(1, lane_index, c);
  }
  for (const torch::Tensor& t : obj.terms) result.terms.push_back(t.item<double>());
  result.translation_over_depth = obj.translation_over_depth;
  return result;
}

void Trainer::Diverged(const Objective& obj, double total) {
  const std::vector<std::string>& names = LossTermNames();
  std::string terms;
  for (size_t i = 0; i < names.size(); ++i)
    terms += " " + names[i] + "=" + FormatNumber(obj.terms[i].item<double>(), 4);
  next_.wait();
  throw InputError(
      "training diverged at iteration " + std::to_string(iteration_ + 1) + ": the loss is " +
      FormatNumber(total) + " (" + terms.substr(1) + "); stopped, the last good checkpoint " +
      (fs::exists(last_path_) ? "is " + last_path_ : std::string("was never written")) +
      " (lower --lr, or --resume from it)");
}

// A row of log.csv for every iteration; a progress line every --log-every.
void Trainer::LogStep(const StepResult& step) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = static_cast<double>(iteration_ - first_iteration_) / std::max(elapsed, 1e-9);
  logs_->Iteration(iteration_, elapsed, step.total, step.terms, step.translation_over_depth, rate);
  if (iteration_ % o_.log_every != 0 && iteration_ != o_.iterations) return;
  logs_->Flush();
  const std::vector<std::string>& names = LossTermNames();
  std::string line = "iter " + std::to_string(iteration_) + "/" + std::to_string(o_.iterations) +
                     (step.warmup ? " (warm-up)" : "") + "  loss " + FormatNumber(step.total, 4);
  for (size_t i = 0; i < names.size(); ++i)
    line += "  " + names[i] + " " + FormatNumber(step.terms[i], 3);
  line += "  " + FormatNumber(rate, 3) + " it/s  ETA " +
          FormatDuration(static_cast<double>(o_.iterations - iteration_) / rate);
  LogInfo(line);
}

// One validation (model/readout.h's two readings, depth, disparity histograms); best.pt only
// once the warm-up is over, on the headline (carried) snippet ATE.
void Trainer::Validate() {
  DisparityStats disparity;
  ValidationRecord v =
      ValidateModel(*model_, *val_store_, val_shots_, val_windows_, window_, o_.loss, mode_,
                    o_.batch, device_, has_truth_ ? &mean_motion_ : nullptr,
                    o_.oracle_depth ? nullptr : &disparity, o_.mirror_readout);
  v.iteration = iteration_;
  summary_.validations.push_back(v);
  logs_->Validation(v, disparity);
  std::string line = "validation at " + std::to_string(iteration_) + ": loss " +
                     FormatNumber(v.loss, 4) + ", snippet ATE carried " + FormatNumber(v.ate, 4) +
                     " / cold " + FormatNumber(v.ate_cold, 4) + " (mean odometry " +
                     FormatNumber(v.baseline_ate, 4) + ") on " + std::to_string(v.windows) +
                     " windows";
  if (v.depth_images > 0) {
    line += "; depth abs_rel " + FormatNumber(v.abs_rel, 4) + " (constant " +
            FormatNumber(v.abs_rel_constant, 4) + ")";
  }
  LogInfo(line + "; t/depth " + FormatNumber(v.translation_over_depth, 3));
  const double metric = std::isfinite(v.ate) ? v.ate : v.loss;
  if (iteration_ > o_.warmup_iterations && metric < best_) {
    best_ = metric;
    SaveCheckpoint(best_path_, *model_, nullptr, {}, CheckpointRecord());
    summary_.best_checkpoint = best_path_;
  }
}

void Trainer::SaveLast() {
  // Every row up to the checkpoint reaches the file before the checkpoint does: a run killed
  // after it resumes with a complete log (rows after it are dropped on resume).
  if (logs_) logs_->Flush();
  SaveCheckpoint(last_path_, *model_, optimizer_.get(), lanes_, CheckpointRecord());
  summary_.last_checkpoint = last_path_;
}

TrainSummary Trainer::Run() {
  const bool validating = o_.validate_every > 0 && !val_windows_.empty();
  // The untrained reading first, so that every run shows where it started.
  if (!o_.resume && o_.iterations > 0 && validating) Validate();
  StopSignals signals;
  start_ = std::chrono::steady_clock::now();
  first_iteration_ = iteration_;
  while (iteration_ < o_.iterations) {
    const FetchedBatch fetched = next_.get();
    const nlohmann::json state_after_batch = sampler_->SaveState();
    next_ = std::async(std::launch::async, [this] { return Fetch(); });
    const StepResult step = Step(fetched);
    ++iteration_;
    sampler_state_ = state_after_batch;
    summary_.last_loss = step.total;
    LogStep(step);

    const bool stop = signals.requested();
    if (validating && (iteration_ % o_.validate_every == 0 || iteration_ == o_.iterations))
      Validate();
    if ((o_.checkpoint_every > 0 && iteration_ % o_.checkpoint_every == 0) ||
        iteration_ == o_.iterations || stop) {
      SaveLast();
    }
    if (stop) {
      summary_.interrupted = true;
      LogInfo("stopped by signal " + std::to_string(g_stop_signal.load()) + " at iteration " +
              std::to_string(iteration_) + "; checkpoint " + last_path_ +
              " (continue with --resume)");
      break;
    }
  }
  return Finish();
}

TrainSummary Trainer::Finish() {
  next_.wait();
  logs_->Flush();
  summary_.iterations = iteration_;
  summary_.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  summary_.iterations_per_s =
      static_cast<double>(iteration_ - first_iteration_) / std::max(summary_.seconds, 1e-9);
  if (summary_.last_checkpoint.empty() && fs::exists(last_path_))
    summary_.last_checkpoint = last_path_;
  if (fs::exists(best_path_)) summary_.best_checkpoint = best_path_;
  return summary_;
}

}  // namespace

TrainSummary RunTrain(const TrainOptions& options) { return Trainer(options).Run(); }

}  // namespace idvo::model
