#include "model/trainer.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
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
#include "model/distributed.h"
#include "model/objective.h"
#include "model/odometry.h"
#include "model/readout.h"
#include "model/validation.h"

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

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
// --oracle-pose: the learnt depth scale starts at a street's harmonic mean depth (metres; the
// network's depth is normalised to a harmonic mean of 1) and learns 20x faster than the weights
// (Adam's step is ~ its rate: 1e-2 log-units per iteration at 5e-4).
constexpr double kOracleDepthScaleInit = 10.0;
constexpr double kDepthScaleRateFactor = 20.0;

// A uniform number in [0, 1) from (seed, iteration, lane): SplitMix64's finaliser.
double UnitHash(uint64_t seed, uint64_t iteration, uint64_t lane) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + iteration * 0xBF58476D1CE4E5B9ULL + lane + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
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
  double total = 0.0;         // over every worker's batch (their mean)
  std::vector<double> terms;  // LossTermNames() order, over every worker's batch
  double translation_over_depth = 0.0;
  bool warmup = false;
  bool stop = false;  // some worker was asked to stop (SIGINT/SIGTERM): all stop here
};

// `idvo train`, as the paper's algorithm reads: set up (run folder, data, model, optimiser,
// resume), then for each iteration a step (a batch, the phase's learning rates, the LSTM lanes'
// states, the objective, one Adam update) and the periodic actions (log, validation,
// checkpoint).
class Trainer {
 public:
  Trainer(const TrainOptions& requested, const WorkerPlace& place);
  TrainSummary Run();

 private:
  // Setup, in this order (the seed is set before the model is built); every worker runs it,
  // only worker 0 writes.
  void Setup(const TrainOptions& requested);
  void AgreeOnSetup(const std::exception_ptr& failure);
  void OpenRunFolder(const TrainOptions& requested);
  void SplitShots();
  void CheckOracleTruth() const;
  void EstimateDirection();
  void FitLateral();
  void BuildModelAndOptimizer();
  void ConfigureSampler();
  void RestoreCheckpoint();
  void BroadcastModel();
  void WriteResolvedOptions(const fs::path& folder) const;
  void CreateRunFolder();
  nlohmann::json CheckpointRecord() const;
  nlohmann::json SaveSamplerState() const;
  bool writer() const { return workers_->rank() == 0; }

  // The loop.
  TrainSummary Loop();
  FetchedBatch Fetch();
  void SetPhase(bool warmup);
  LstmState LaneStates(const FetchedBatch& fetched, const torch::Tensor& lane_index) const;
  StepResult Step(const FetchedBatch& fetched, bool stop_requested);
  void LogStep(const StepResult& step);
  void Validate();
  LstmState GatherLanes() const;
  void CheckWorkersAgree();
  void SaveLast();
  [[noreturn]] void Diverged(const std::vector<double>& terms, double total);
  TrainSummary Finish();

  TrainOptions o_;
  std::unique_ptr<Workers> workers_;
  fs::path run_;
  std::string last_path_, best_path_, best_depth_path_;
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
  // --ema: the moving average of model_'s weights that validation and best*.pt read.
  std::unique_ptr<Model> average_;
  ObjectiveMode mode_;
  // With --warmup-pose constant the pose head's bias (the constant motion of the frozen
  // network) is a parameter group of its own, at warmup_motion_lr during the warm-up.
  torch::Tensor motion_bias_;
  // The optimiser's parameter groups besides the networks' (group 0): the motion bias's and
  // (--oracle-pose) the depth scale's, -1 when absent.
  int motion_group_ = -1;
  int depth_scale_group_ = -1;
  std::optional<bool> pose_phase_is_warmup_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
  std::vector<torch::Tensor> trainable_;      // every parameter the optimiser updates
  std::unique_ptr<GradientBuckets> buckets_;  // with several workers
  // The sampler: `shards_` shard samplers (dataset/sampler.h), each of `sampler_options_`
  // (its batch and lanes); this worker loads the windows of shards [first_shard_,
  // first_shard_ + own_shards_) and draws the others' without reading them, so that every
  // worker knows every shard's state. Lane l of shard s is the trainer's lane s x lanes + l.
  dataset::SamplerOptions sampler_options_;
  std::vector<std::unique_ptr<dataset::ShotSampler>> samplers_;
  int shards_ = 1;
  int first_shard_ = 0;
  int own_shards_ = 1;
  int global_batch_ = 1;
  uint64_t sampler_seed_ = 1;
  bool sampler_rederived_ = false;
  double step_exchange_seconds_ = 0.0;  // in the steps' all-reduces (not validation's)
  double step_reduced_bytes_ = 0.0;     // a resume on a world size that does not divide the shards
  // The loader runs one batch ahead on its own thread; the sampler state saved with a
  // checkpoint is the one before that look-ahead.
  std::future<FetchedBatch> next_;
  nlohmann::json sampler_state_;
  nlohmann::json input_;  // the store's geometry, recorded with every checkpoint

  int64_t iteration_ = 0;
  int64_t first_iteration_ = 0;
  LstmState lanes_;  // every sampler lane's LSTM state, [layers, lanes, hidden]
  double best_ = std::numeric_limits<double>::infinity();
  double best_depth_ = std::numeric_limits<double>::infinity();  // validation abs_rel
  std::unique_ptr<TrainLogs> logs_;
  std::chrono::steady_clock::time_point start_;
  TrainSummary summary_;
};

// Intra-op threads of a worker with --threads 0: OMP_NUM_THREADS when a launcher set it
// (torchrun sets 1), else the cores shared out among LOCAL_WORLD_SIZE local workers (torchrun
// and --nproc-per-node set it), else every core.
int WorkerThreads(int requested, const WorkerPlace& place) {
  if (requested > 0 || place.world == 1) return requested;
  const auto positive = [](const char* name) {
    const char* value = std::getenv(name);
    return value != nullptr ? std::max(0, std::atoi(value)) : 0;
  };
  if (const int omp = positive("OMP_NUM_THREADS")) return omp;
  if (const int local = positive("LOCAL_WORLD_SIZE")) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    return std::max(1, cores / local);
  }
  return requested;
}

Trainer::Trainer(const TrainOptions& requested, const WorkerPlace& place) {
  requested.Check();
  device_ = ResolveDevice(requested.device, WorkerThreads(requested.threads, place));
  // One process per device: LOCAL_RANK picks the GPU.
  if (device_.is_cuda() && place.world > 1) {
    const auto count = static_cast<int>(torch::cuda::device_count());
    device_ = torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(place.local_rank % count));
  }
  // Workers beyond the first do not repeat worker 0's progress lines (warnings still show).
  if (place.rank > 0) SetLogLevel(LogLevel::kQuiet);
  workers_ =
      std::make_unique<Workers>(place, requested.dist_backend, device_, requested.dist_timeout_s);
  std::exception_ptr failure;
  try {
    Setup(requested);
  } catch (const std::exception&) {
    failure = std::current_exception();
  }
  AgreeOnSetup(failure);
  BroadcastModel();
  if (workers_->many())
    buckets_ = std::make_unique<GradientBuckets>(workers_.get(), trainable_, o_.dist_bucket_mb);
  if (writer()) logs_ = std::make_unique<TrainLogs>(run_);
  next_ = std::async(std::launch::async, [this] { return Fetch(); });
}

void Trainer::Setup(const TrainOptions& requested) {
  OpenRunFolder(requested);
  store_ = std::make_unique<dataset::SnippetStore>(o_.store);
  window_ = o_.window > 0 ? o_.window : store_->window();
  torch::manual_seed(o_.seed);
  SplitShots();
  CheckOracleTruth();
  EstimateDirection();
  FitLateral();
  BuildModelAndOptimizer();
  ConfigureSampler();
  if (o_.resume) RestoreCheckpoint();
  const nlohmann::json& store_options = store_->options();
  input_ = {{"width", store_->width()},
            {"height", store_->height()},
            {"crop_top", store_options.value("crop_top", 0)},
            {"crop_bottom", store_options.value("crop_bottom", 0)},
            {"store", o_.store}};
  sampler_state_ = SaveSamplerState();
  if (!writer()) return;
  if (o_.resume) {
    WriteResolvedOptions(run_);
  } else {
    CreateRunFolder();
  }
  if (workers_->many()) {
    LogInfo(std::to_string(workers_->world()) + " workers (" + workers_->backend_name() +
            "): batch " + std::to_string(o_.batch) + " per worker, global batch " +
            std::to_string(global_batch_) + ", " + std::to_string(shards_) + " sampler shard" +
            (shards_ > 1 ? "s" : ""));
  }
}

// Every worker learns whether every other one is ready: one that failed raises its own error,
// the others stop with a line naming it (instead of waiting for it until the timeout).
void Trainer::AgreeOnSetup(const std::exception_ptr& failure) {
  std::string message;
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& e) {
      message = e.what();
      if (message.empty()) message = "failed";
    }
  }
  const std::vector<std::string> all = workers_->AllGather("setup", message);
  if (failure) std::rethrow_exception(failure);
  for (size_t r = 0; r < all.size(); ++r) {
    if (!all[r].empty())
      throw InputError(workers_->Name() + ": stopped, worker " + std::to_string(r) +
                       " could not start: " + all[r]);
  }
}

// The global batch, the sampler's shards and this worker's share of them (a resume keeps the
// run's global batch and shards when the new world size divides them).
void Trainer::ConfigureSampler() {
  const int world = workers_->world();
  sampler_seed_ = o_.seed;
  if (o_.resume) {
    const int recorded_world = resume_record_.value("world", 1);
    global_batch_ = resume_record_.value("global_batch", o_.batch * recorded_world);
    if (resume_record_.contains("sampler_seed"))
      sampler_seed_ = std::stoull(resume_record_.at("sampler_seed").get<std::string>());
    if (global_batch_ % world != 0) {
      throw InputError(last_path_, 0,
                       "the run's global batch of " + std::to_string(global_batch_) +
                           " does not divide over " + std::to_string(world) + " workers");
    }
    o_.batch = global_batch_ / world;
    shards_ = std::max(1, o_.sampler_shards);
    if (shards_ % world != 0) {
      // The windows cannot continue as recorded: new shards, drawn from the seed and the
      // iteration, every lane starting cold.
      sampler_rederived_ = true;
      if (writer())
        LogWarning("the run's " + std::to_string(shards_) + " sampler shard" +
                   (shards_ > 1 ? "s do" : " does") + " not divide over " + std::to_string(world) +
                   " workers: the sampler is drawn afresh as " + std::to_string(world) +
                   " shards from the seed and iteration, the LSTM lanes start cold (the losses "
                   "from here on are not those of an uninterrupted run)");
      shards_ = world;
      const int64_t iteration = resume_record_.at("iteration").get<int64_t>();
      sampler_seed_ = o_.seed + 0x9E3779B97F4A7C15ULL * static_cast<uint64_t>(iteration + 1);
    }
  } else {
    global_batch_ = o_.batch * world;
    shards_ = o_.sampler_shards == 0 ? world : o_.sampler_shards;
    if (shards_ % world != 0)
      throw InputError("--sampler-shards " + std::to_string(shards_) + " does not divide over " +
                       std::to_string(world) + " workers");
  }
  if (global_batch_ % shards_ != 0) {
    throw InputError("the global batch of " + std::to_string(global_batch_) +
                     " (--batch x workers) does not divide into " + std::to_string(shards_) +
                     " sampler shards");
  }
  o_.sampler_shards = shards_;
  own_shards_ = shards_ / world;
  first_shard_ = workers_->rank() * own_shards_;
  const int shard_batch = global_batch_ / shards_;
  int lanes = o_.lanes == 0 ? kLanesPerBatchSlot * global_batch_ : o_.lanes;
  if (lanes % shards_ != 0) {
    if (!sampler_rederived_)
      throw InputError("--lanes " + std::to_string(lanes) + " does not divide into " +
                       std::to_string(shards_) + " sampler shards");
    lanes = kLanesPerBatchSlot * global_batch_;
  }
  sampler_options_.batch = shard_batch;
  sampler_options_.lanes = lanes / shards_;
  sampler_options_.window = window_;
  sampler_options_.seed = sampler_seed_;
  sampler_options_.augment.enabled = o_.augment;
  sampler_options_.augment.mirror = o_.augment_mirror;
  sampler_options_.shots = train_shots_;
  sampler_options_.shards = shards_;
  samplers_.clear();
  for (int shard = 0; shard < shards_; ++shard) {
    dataset::SamplerOptions options = sampler_options_;
    options.shard = shard;
    samplers_.push_back(std::make_unique<dataset::ShotSampler>(*store_, options));
  }
}

nlohmann::json Trainer::SaveSamplerState() const {
  if (shards_ == 1) return samplers_[0]->SaveState();
  nlohmann::json shards = nlohmann::json::array();
  for (const auto& s : samplers_) shards.push_back(s->SaveState());
  return {{"shards", shards}};
}

// Worker 0's weights (and the depth scale) in every worker, at the start and after a resume.
void Trainer::BroadcastModel() {
  if (!workers_->many()) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> tensors;
  for (const torch::Tensor& p : model_->parameters()) tensors.push_back(p.data());
  for (const torch::Tensor& b : model_->depth->buffers()) tensors.push_back(b.data());
  for (const torch::Tensor& b : model_->pose->buffers()) tensors.push_back(b.data());
  if (mode_.log_depth_scale.defined()) tensors.push_back(mode_.log_depth_scale.data());
  if (average_)
    for (const torch::Tensor& p : average_->parameters()) tensors.push_back(p.data());
  workers_->Broadcast(&tensors, "broadcasting worker 0's weights");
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
                   CheckpointRecord(), average_.get());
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
  best_depth_path_ = (run_ / "checkpoints" / "best_depth.pt").string();
  o_ = requested;
  if (requested.resume) {
    if (!fs::exists(last_path_))
      throw InputError(last_path_, 0, "no checkpoint to resume from (--resume needs a run folder)");
    resume_record_ = ReadCheckpointRecord(last_path_);
    o_ = TrainOptionsFromRecord(resume_record_.at("options"), requested, last_path_);
    o_.resume = true;
    if (o_.sampler_shards == 0) o_.sampler_shards = 1;
    LogInfo("resuming " + run_.string() + " at iteration " +
            std::to_string(resume_record_.at("iteration").get<int64_t>()) +
            " with its recorded options (only --iterations, --device, --threads and logging "
            "flags apply)");
    return;
  }
  if (!writer()) return;  // worker 0 writes the run folder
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

// --vehicle-lateral-from poses: the vehicle model's k from the training shots' ground truth (a
// property of the rig; the held-out shots are not read), about the direction of travel in use.
void Trainer::FitLateral() {
  if (o_.resume || o_.vehicle_lateral_from != VehicleLateralSource::kPoses ||
      o_.network.motion_model != MotionModel::kVehicle ||
      o_.network.pose_net != PoseNetMode::kIdvo || o_.oracle_pose)
    return;
  const LateralFit fit = FitVehicleLateral(*store_, train_shots_, o_.network.direction_x);
  if (!fit.valid) {
    LogWarning("the training shots have " + std::to_string(fit.turning) +
               " turning pairs, too few to fit the vehicle model's k: --vehicle-lateral " +
               FormatNumber(o_.network.vehicle_lateral, 3));
    return;
  }
  o_.network.vehicle_lateral = std::clamp(fit.k, 0.0, 10.0);
  LogInfo(
      "vehicle model tx/tz = direction + k yaw, k from the training shots' poses (least "
      "squares over " +
      std::to_string(fit.pairs) + " pairs, " + std::to_string(fit.turning) +
      " turning): " + FormatNumber(o_.network.vehicle_lateral, 3));
}

void Trainer::BuildModelAndOptimizer() {
  model_ = std::make_unique<Model>(o_.network, window_);
  if (!o_.init_depth.empty() && !o_.resume) LoadDepthInto(o_.init_depth, model_.get(), torch::kCPU);
  model_->to(device_);
  model_->train(true);
  if (o_.ema > 0.0) {
    average_ = std::make_unique<Model>(o_.network, window_);
    average_->to(device_);
    CopyWeights(average_.get(), *model_);
  }
  mode_.oracle_pose = o_.oracle_pose;
  mode_.oracle_depth = o_.oracle_depth;
  if (o_.warmup_pose == WarmupPose::kConstant)
    motion_bias_ = model_->pose->named_parameters()["pose_head.bias"];
  std::vector<torch::Tensor> parameters;
  for (const torch::Tensor& p : model_->parameters())
    if (!motion_bias_.defined() || !p.is_same(motion_bias_)) parameters.push_back(p);
  const auto adam = torch::optim::AdamOptions(o_.learning_rate).betas({o_.beta1, o_.beta2});
  std::vector<torch::optim::OptimizerParamGroup> groups = {torch::optim::OptimizerParamGroup(
      parameters, std::make_unique<torch::optim::AdamOptions>(adam))};
  trainable_ = parameters;
  if (motion_bias_.defined()) {
    motion_group_ = static_cast<int>(groups.size());
    groups.emplace_back(std::vector<torch::Tensor>{motion_bias_},
                        std::make_unique<torch::optim::AdamOptions>(adam));
    trainable_.push_back(motion_bias_);
  }
  // With --oracle-pose the depth is metric: the network's normalised depth times a learnt
  // global scale (log metres), in a group of its own at kDepthScaleRateFactor x the rate so
  // that it reaches the scene's scale within the warm-up.
  if (o_.oracle_pose) {
    mode_.log_depth_scale =
        torch::full({}, std::log(kOracleDepthScaleInit), torch::TensorOptions().device(device_))
            .set_requires_grad(true);
    depth_scale_group_ = static_cast<int>(groups.size());
    groups.emplace_back(std::vector<torch::Tensor>{mode_.log_depth_scale},
                        std::make_unique<torch::optim::AdamOptions>(adam));
    trainable_.push_back(mode_.log_depth_scale);
  }
  optimizer_ = std::make_unique<torch::optim::Adam>(groups, adam);
}

// --resume: weights, Adam's moments, the lanes' LSTM states, the sampler, the best metric and
// the depth scale of last.pt; the logs lose the rows after it.
void Trainer::RestoreCheckpoint() {
  LoadCheckpointInto(last_path_, model_.get(), optimizer_.get(), &lanes_, device_, average_.get());
  iteration_ = resume_record_.at("iteration").get<int64_t>();
  const int64_t lanes = static_cast<int64_t>(sampler_options_.lanes) * shards_;
  if (sampler_rederived_) {
    lanes_ = LstmState{};  // zeros at the first step
  } else {
    const nlohmann::json& state = resume_record_.at("sampler");
    if (shards_ == 1) {
      samplers_[0]->RestoreState(state, last_path_);
    } else {
      if (!state.contains("shards") || !state.at("shards").is_array() ||
          state.at("shards").size() != static_cast<size_t>(shards_))
        throw InputError(last_path_, 0,
                         "the sampler state does not hold " + std::to_string(shards_) + " shards");
      for (int shard = 0; shard < shards_; ++shard)
        samplers_[static_cast<size_t>(shard)]->RestoreState(
            state.at("shards").at(static_cast<size_t>(shard)), last_path_);
    }
    if (lanes_.defined() && lanes_.h.size(1) != lanes) {
      throw InputError(last_path_, 0,
                       "holds the LSTM state of " + std::to_string(lanes_.h.size(1)) +
                           " lanes, the run uses " + std::to_string(lanes));
    }
  }
  best_ = resume_record_.value("best_metric", std::numeric_limits<double>::infinity());
  best_depth_ = resume_record_.value("best_depth_metric", std::numeric_limits<double>::infinity());
  if (mode_.log_depth_scale.defined()) {
    torch::NoGradGuard no_grad;
    mode_.log_depth_scale.fill_(
        resume_record_.value("log_depth_scale", std::log(kOracleDepthScaleInit)));
  }
  summary_.first_iteration = iteration_;
  if (!writer()) return;
  TruncateLog((run_ / "log.csv").string(), iteration_);
  TruncateLog((run_ / "validation.csv").string(), iteration_);
  TruncateLog((run_ / "disparity.csv").string(), iteration_);
}

void Trainer::WriteResolvedOptions(const fs::path& folder) const {
  nlohmann::json resolved = ToJson(o_);
  resolved["store_window"] = store_->window();
  resolved["window_used"] = window_;
  resolved["lanes_used"] = sampler_options_.lanes * shards_;
  resolved["workers"] = workers_->world();
  resolved["global_batch"] = global_batch_;
  resolved["dist_backend_used"] = workers_->backend_name();
  resolved["augmentation"] = FieldsToJson(sampler_options_.augment);
  resolved["train_shots"] = train_shots_.size();
  resolved["val_shots"] = val_shots_.size();
  resolved["device_used"] = device_.str();
  resolved["threads_used"] = torch::get_num_threads();
  resolved["tool_version"] = kVersion;
  WriteFileAtomic((folder / "options.json").string(), DumpJson(resolved, 2) + "\n",
                  Replace::kOwnState);
}

nlohmann::json Trainer::CheckpointRecord() const {
  nlohmann::json r;
  r["iteration"] = iteration_;
  r["options"] = ToJson(o_);
  r["sampler"] = sampler_state_;
  r["world"] = workers_->world();
  r["global_batch"] = global_batch_;
  r["sampler_seed"] = std::to_string(sampler_seed_);
  r["input"] = input_;
  if (std::isfinite(best_)) r["best_metric"] = best_;
  if (std::isfinite(best_depth_)) r["best_depth_metric"] = best_depth_;
  if (mode_.log_depth_scale.defined()) r["log_depth_scale"] = mode_.log_depth_scale.item<double>();
  return r;
}

// This worker's windows of the next global batch: its shards' (the others' are drawn, not read).
FetchedBatch Trainer::Fetch() {
  std::vector<dataset::Sample> samples;
  for (int shard = 0; shard < shards_; ++shard) {
    const bool own = shard >= first_shard_ && shard < first_shard_ + own_shards_;
    std::vector<dataset::Sample> part = samplers_[static_cast<size_t>(shard)]->NextBatch(own);
    if (!own) continue;
    for (dataset::Sample& sample : part) {
      sample.lane += static_cast<uint32_t>(shard * sampler_options_.lanes);
      samples.push_back(std::move(sample));
    }
  }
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
// it, all, at TrainOptions::LearningRate. The others need no gradient.
void Trainer::SetPhase(bool warmup) {
  const double lr = o_.LearningRate(iteration_);
  auto& param_groups = optimizer_->param_groups();
  for (size_t g = 0; g < param_groups.size(); ++g) {
    double group_lr = lr;
    if (static_cast<int>(g) == motion_group_ && warmup) group_lr = o_.warmup_motion_lr;
    if (static_cast<int>(g) == depth_scale_group_) group_lr = kDepthScaleRateFactor * lr;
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
  if (!o_.carry_state || !lanes_.defined()) return state;  // (lane ids are the trainer's)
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

// One iteration: the objective on this worker's windows, the gradients averaged over the
// workers (one all-reduce of them all), the loss terms and stop requests summed (a second, of
// a few doubles), one Adam update.
StepResult Trainer::Step(const FetchedBatch& fetched, bool stop_requested) {
  StepResult result;
  result.warmup = iteration_ < o_.warmup_iterations;
  SetPhase(result.warmup);
  const torch::Tensor lane_index = torch::tensor(fetched.lanes, torch::kLong).to(device_);
  Objective obj =
      ComputeObjective(*model_, fetched.batch, o_.loss, mode_, LaneStates(fetched, lane_index));
  // [total, terms..., t/depth, stop request]: summed over the workers in double precision.
  std::vector<double> values = {obj.total.item<double>()};
  for (const torch::Tensor& t : obj.terms) values.push_back(t.item<double>());
  if (iteration_ + 1 == o_.fail_at_iteration) values[0] = std::numeric_limits<double>::quiet_NaN();
  values.push_back(obj.translation_over_depth);
  values.push_back(stop_requested ? 1.0 : 0.0);
  optimizer_->zero_grad();
  const double seconds_before = workers_->exchange_seconds();
  const double bytes_before = workers_->reduced_bytes();
  if (buckets_) buckets_->Prepare();
  if (std::isfinite(values[0])) obj.total.backward();
  if (workers_->many()) {
    buckets_->Finish();
    torch::Tensor summed = torch::tensor(values, torch::kDouble);
    workers_->AllReduceSum(&summed, "summing the losses");
    const double world = static_cast<double>(workers_->world());
    for (size_t i = 0; i + 1 < values.size(); ++i)
      values[i] = summed[static_cast<int64_t>(i)].item<double>() / world;
    values.back() = summed[static_cast<int64_t>(values.size() - 1)].item<double>();
    step_exchange_seconds_ += workers_->exchange_seconds() - seconds_before;
    step_reduced_bytes_ += workers_->reduced_bytes() - bytes_before;
  }
  result.total = values[0];
  result.terms.assign(values.begin() + 1, values.end() - 2);
  result.translation_over_depth = values[values.size() - 2];
  result.stop = values.back() > 0.0;
  if (!std::isfinite(result.total)) Diverged(result.terms, result.total);
  optimizer_->step();
  if (average_) UpdateAverage(average_.get(), *model_, o_.ema, iteration_);
  if (obj.pose.state.defined()) {
    const torch::Tensor h = obj.pose.state.h.detach(), c = obj.pose.state.c.detach();
    if (!lanes_.defined()) {
      const int64_t all = static_cast<int64_t>(sampler_options_.lanes) * shards_;
      lanes_ = {torch::zeros({h.size(0), all, h.size(2)}, h.options()),
                torch::zeros({c.size(0), all, c.size(2)}, c.options())};
    }
    lanes_.h.index_copy_(1, lane_index, h);
    lanes_.c.index_copy_(1, lane_index, c);
  }
  return result;
}

void Trainer::Diverged(const std::vector<double>& values, double total) {
  const std::vector<std::string>& names = LossTermNames();
  std::string terms;
  for (size_t i = 0; i < names.size() && i < values.size(); ++i)
    terms += " " + names[i] + "=" + FormatNumber(values[i], 4);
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
  if (!logs_) return;  // worker 0 logs
  logs_->Iteration(iteration_, elapsed, step.total, step.terms, step.translation_over_depth, rate);
  if (iteration_ % o_.log_every != 0 && iteration_ != o_.iterations) return;
  logs_->Flush();
  const std::vector<std::string>& names = LossTermNames();
  std::string line = "iter " + std::to_string(iteration_) + "/" + std::to_string(o_.iterations) +
                     (step.warmup ? " (warm-up)" : "") + "  loss " + FormatNumber(step.total, 4);
  for (size_t i = 0; i < names.size(); ++i)
    line += "  " + names[i] + " " + FormatNumber(step.terms[i], 3);
  if (workers_->many())
    line += "  (" + std::to_string(global_batch_) + " windows on " +
            std::to_string(workers_->world()) + " workers, " +
            FormatNumber(100.0 * workers_->exchange_seconds() / std::max(elapsed, 1e-9), 2) +
            " % in exchanges)";
  line += "  " + FormatNumber(rate, 3) + " it/s  ETA " +
          FormatDuration(static_cast<double>(o_.iterations - iteration_) / rate);
  LogInfo(line);
}

// One validation (model/readout.h's two readings, depth, disparity histograms); best.pt only
// once the warm-up is over, on the headline metric: the (carried) snippet ATE, or with
// --oracle-pose, whose pose network does not learn, the depth abs_rel (the loss without truth);
// best_depth.pt on the depth abs_rel when the store has ground-truth depth (not with an oracle).
void Trainer::Validate() {
  DisparityStats disparity;
  Model& readout = average_ ? *average_ : *model_;  // --ema: the average is what is validated
  ValidationRecord v =
      ValidateModel(readout, *val_store_, val_shots_, val_windows_, window_, o_.loss, mode_,
                    global_batch_, device_, has_truth_ ? &mean_motion_ : nullptr,
                    o_.oracle_depth ? nullptr : &disparity, o_.mirror_readout, workers_.get());
  v.iteration = iteration_;
  summary_.validations.push_back(v);
  if (!writer()) return;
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
  const double metric = o_.oracle_pose ? (v.depth_images > 0 ? v.abs_rel : v.loss)
                                       : (std::isfinite(v.ate) ? v.ate : v.loss);
  if (iteration_ <= o_.warmup_iterations) return;
  if (metric < best_) {
    best_ = metric;
    SaveCheckpoint(best_path_, readout, nullptr, {}, CheckpointRecord());
    summary_.best_checkpoint = best_path_;
  }
  // The depth is at its best at other iterations than the pose: its own choice, on its own
  // metric (with --oracle-pose best.pt is that choice already, with --oracle-depth the depth
  // network does not learn).
  if (!o_.oracle_depth && !o_.oracle_pose && v.depth_images > 0 && v.abs_rel < best_depth_) {
    best_depth_ = v.abs_rel;
    SaveCheckpoint(best_depth_path_, readout, nullptr, {}, CheckpointRecord());
    summary_.best_depth_checkpoint = best_depth_path_;
  }
}

// Every worker's lanes' LSTM states in one (each worker holds those of its shards' lanes).
LstmState Trainer::GatherLanes() const {
  if (!workers_->many() || !lanes_.defined()) return lanes_;
  const int64_t per_worker = static_cast<int64_t>(own_shards_) * sampler_options_.lanes;
  const int64_t first = workers_->rank() * per_worker;
  torch::Tensor both =
      torch::zeros({2, lanes_.h.size(0), lanes_.h.size(1), lanes_.h.size(2)}, lanes_.h.options());
  both[0].narrow(1, first, per_worker).copy_(lanes_.h.narrow(1, first, per_worker));
  both[1].narrow(1, first, per_worker).copy_(lanes_.c.narrow(1, first, per_worker));
  workers_->AllReduceSum(&both, "gathering the LSTM lanes");
  return {both[0].clone(), both[1].clone()};
}

// The workers' weights must be equal (the same averaged gradients, the same updates): a
// fingerprint of them, compared at every checkpoint, catches a worker that drifted.
void Trainer::CheckWorkersAgree() {
  if (!workers_->many()) return;
  torch::NoGradGuard no_grad;
  double sum = 0.0, squares = 0.0;
  for (const torch::Tensor& p : model_->parameters()) {
    const torch::Tensor d = p.detach().to(torch::kDouble);
    sum += d.sum().item<double>();
    squares += d.pow(2).sum().item<double>();
  }
  torch::Tensor f = torch::tensor({sum, squares, -sum, -squares}, torch::kDouble);
  workers_->AllReduceMax(&f, "comparing the weights");
  const auto a = f.accessor<double, 1>();
  if (a[0] != -a[2] || a[1] != -a[3]) {
    throw InputError(workers_->Name() + ": the workers' weights differ at iteration " +
                     std::to_string(iteration_) +
                     " (a nondeterministic operation or a worker with other inputs); the last "
                     "good checkpoint is " +
                     last_path_);
  }
}

void Trainer::SaveLast() {
  CheckWorkersAgree();
  const LstmState lanes = GatherLanes();
  if (!writer()) return;
  // Every row up to the checkpoint reaches the file before the checkpoint does: a run killed
  // after it resumes with a complete log (rows after it are dropped on resume).
  if (logs_) logs_->Flush();
  SaveCheckpoint(last_path_, *model_, optimizer_.get(), lanes, CheckpointRecord(), average_.get());
  summary_.last_checkpoint = last_path_;
}

// An exchange that failed (a worker died or hung) ends every worker with one line naming it and
// the last checkpoint.
TrainSummary Trainer::Run() {
  try {
    return Loop();
  } catch (const WorkerLost& e) {
    next_.wait();
    std::string last = "none was written";
    if (fs::exists(last_path_)) {
      try {
        last = last_path_ + " (iteration " +
               std::to_string(ReadCheckpointRecord(last_path_).at("iteration").get<int64_t>()) +
               ", continue with --resume)";
      } catch (const std::exception&) {
        last = last_path_;
      }
    }
    throw WorkerLost(std::string(e.what()) + " at iteration " + std::to_string(iteration_ + 1) +
                     "; the last checkpoint is " + last);
  }
}

TrainSummary Trainer::Loop() {
  const bool validating = o_.validate_every > 0 && !val_windows_.empty();
  // The untrained reading first, so that every run shows where it started.
  if (!o_.resume && o_.iterations > 0 && validating) Validate();
  StopSignals signals;
  start_ = std::chrono::steady_clock::now();
  first_iteration_ = iteration_;
  while (iteration_ < o_.iterations) {
    if (iteration_ + 1 == o_.stall_at_iteration && workers_->rank() == workers_->world() - 1) {
      LogWarning(workers_->Name() + ": stalling at iteration " + std::to_string(iteration_ + 1) +
                 " (--stall-at-iteration, tests only)");
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(3600));
    }
    const FetchedBatch fetched = next_.get();
    const nlohmann::json state_after_batch = SaveSamplerState();
    next_ = std::async(std::launch::async, [this] { return Fetch(); });
    const StepResult step = Step(fetched, signals.requested());
    ++iteration_;
    sampler_state_ = state_after_batch;
    summary_.last_loss = step.total;
    LogStep(step);

    const bool stop = step.stop;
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
  if (logs_) logs_->Flush();
  summary_.iterations = iteration_;
  summary_.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  summary_.iterations_per_s =
      static_cast<double>(iteration_ - first_iteration_) / std::max(summary_.seconds, 1e-9);
  summary_.global_batch = global_batch_;
  const double steps = static_cast<double>(std::max<int64_t>(1, iteration_ - first_iteration_));
  summary_.exchange_s_per_step = step_exchange_seconds_ / steps;
  summary_.reduced_bytes_per_step = step_reduced_bytes_ / steps;
  if (summary_.last_checkpoint.empty() && fs::exists(last_path_))
    summary_.last_checkpoint = last_path_;
  if (fs::exists(best_path_)) summary_.best_checkpoint = best_path_;
  if (fs::exists(best_depth_path_)) summary_.best_depth_checkpoint = best_depth_path_;
  return summary_;
}

}  // namespace

TrainSummary RunTrain(const TrainOptions& options) {
  return RunTrain(options, WorkerPlaceFromEnvironment());
}

TrainSummary RunTrain(const TrainOptions& options, const WorkerPlace& place) {
  TrainSummary s = Trainer(options, place).Run();
  s.rank = place.rank;
  s.world = place.world;
  return s;
}

}  // namespace idvo::model
