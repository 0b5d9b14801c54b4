#include "model/trainer.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "dataset/sampler.h"
#include "dataset/store.h"
#include "evaluate/depth_metrics.h"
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

void MeanStd(const std::vector<double>& v, double* mean, double* std_dev) {
  if (v.empty()) {
    *mean = *std_dev = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  double sum = 0, sq = 0;
  for (double x : v) sum += x;
  *mean = sum / static_cast<double>(v.size());
  for (double x : v) sq += (x - *mean) * (x - *mean);
  *std_dev = std::sqrt(sq / static_cast<double>(v.size()));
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

ValidationRecord Validate(Model& model, const dataset::SnippetStore& store,
                          const std::vector<uint32_t>& shots,
                          const std::vector<WindowRef>& loss_windows, int window,
                          const LossOptions& loss, const ObjectiveMode& training_mode, int batch,
                          const torch::Device& device, const Pose* mean_motion,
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
  const bool stateful = model.options.pose_net != "sfmlearner";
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
  MeanStd(carried, &record.ate, &record.ate_std);
  MeanStd(cold, &record.ate_cold, &record.ate_cold_std);
  MeanStd(baseline, &record.baseline_ate, &unused);
  record.depth_images = abs_rel.size();
  MeanStd(abs_rel, &record.abs_rel, &unused);
  MeanStd(abs_rel_constant, &record.abs_rel_constant, &unused);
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
void TruncateLog(const std::string& path, int64_t iteration) {
  if (!fs::exists(path)) return;
  std::istringstream in(ReadTextFile(path));
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || std::stoll(line.substr(0, line.find(','))) <= iteration) kept += line + "\n";
    header = false;
  }
  WriteFileAtomic(path, kept);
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

TrainOptions TrainOptionsFromRecord(const nlohmann::json& saved, const TrainOptions& now,
                                    const std::string& source) {
  TrainOptions o = now;  // iterations, device, threads, logging and run folder from now
  try {
    o.store = saved.at("store").get<std::string>();
    o.val_store = saved.at("val_store").get<std::string>();
    o.preset = saved.at("preset").get<std::string>();
    o.size = saved.at("size").get<std::string>();
    o.window = saved.at("window").get<int>();
    o.val_fraction = saved.at("val_fraction").get<double>();
    o.batch = saved.at("batch").get<int>();
    o.learning_rate = saved.at("learning_rate").get<double>();
    o.learning_rate_after_warmup = saved.value("learning_rate_after_warmup", 0.0);
    o.beta1 = saved.at("beta1").get<double>();
    o.beta2 = saved.at("beta2").get<double>();
    o.seed = saved.at("seed").get<uint64_t>();
    o.warmup_iterations = saved.at("warmup_iterations").get<int64_t>();
    o.warmup_pose = saved.value("warmup_pose", std::string("trained"));
    o.warmup_motion_lr = saved.value("warmup_motion_lr", TrainOptions{}.warmup_motion_lr);
    // Runs from before the estimate started straight ahead (recorded in their network options).
    o.travel_direction = saved.value("travel_direction", std::string("straight"));
    o.travel_direction_pairs =
        saved.value("travel_direction_pairs", TrainOptions{}.travel_direction_pairs);
    o.validate_every = saved.at("validate_every").get<int64_t>();
    o.validation_windows = saved.at("validation_windows").get<int>();
    o.lanes = saved.value("lanes", o.batch);  // runs from before lanes: one per batch slot
    o.carry_state = saved.at("carry_state").get<bool>();
    o.cold_share = saved.value("cold_share", 0.0);
    o.mirror_readout = saved.value("mirror_readout", false);
    o.oracle_pose = saved.value("oracle_pose", false);
    o.oracle_depth = saved.value("oracle_depth", false);
    o.augment = saved.at("augment").get<bool>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        source, 0, std::string("the recorded training options are incomplete (") + e.what() + ")");
  }
  o.network = NetworkOptionsFromJson(saved.at("network"), source);
  o.loss = LossOptionsFromJson(saved.at("loss"), source);
  return o;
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

}  // namespace

TrainSummary RunTrain(const TrainOptions& requested) {
  requested.Check();
  const fs::path run(requested.run_dir);
  const std::string last_path = (run / "checkpoints" / "last.pt").string();
  const std::string best_path = (run / "checkpoints" / "best.pt").string();
  TrainOptions o = requested;
  nlohmann::json resume_record;
  if (requested.resume) {
    if (!fs::exists(last_path))
      throw InputError(last_path, 0, "no checkpoint to resume from (--resume needs a run folder)");
    resume_record = ReadCheckpointRecord(last_path);
    o = TrainOptionsFromRecord(resume_record.at("options"), requested, last_path);
    o.resume = true;
    LogInfo("resuming " + run.string() + " at iteration " +
            std::to_string(resume_record.at("iteration").get<int64_t>()) +
            " with its recorded options (only --iterations, --device, --threads and logging "
            "flags apply)");
  } else {
    if (fs::exists(run) && !requested.force) {
      throw InputError(run.string(), 0,
                       "already exists (use --resume to continue it, or --force to replace it)");
    }
    if (fs::exists(run)) fs::remove_all(run);
  }

  dataset::SnippetStore store(o.store);
  const int window = o.window > 0 ? o.window : store.window();
  const torch::Device device = ResolveDevice(o.device, o.threads);
  torch::manual_seed(o.seed);

  // Shots for training and for validation.
  std::vector<uint32_t> train_shots, val_shots;
  std::unique_ptr<dataset::SnippetStore> val_store_holder;
  for (uint32_t i = 0; i < store.shots().size(); ++i) train_shots.push_back(i);
  if (o.val_store.empty() && o.val_fraction > 0.0 && train_shots.size() >= 2) {
    const size_t held = std::max<size_t>(
        1,
        static_cast<size_t>(std::lround(o.val_fraction * static_cast<double>(train_shots.size()))));
    val_shots = SpreadShots(train_shots.size(), std::min(held, train_shots.size() - 1));
    std::vector<uint32_t> rest;
    for (uint32_t s : train_shots)
      if (std::find(val_shots.begin(), val_shots.end(), s) == val_shots.end()) rest.push_back(s);
    train_shots = rest;
  }
  if (!o.val_store.empty()) {
    val_store_holder = std::make_unique<dataset::SnippetStore>(o.val_store);
    for (uint32_t i = 0; i < val_store_holder->shots().size(); ++i) val_shots.push_back(i);
  }
  const dataset::SnippetStore& val_store = val_store_holder ? *val_store_holder : store;
  const std::vector<WindowRef> val_windows =
      LossWindows(val_store, val_shots, window, o.validation_windows);
  bool has_truth = !store.shots().empty();
  for (uint32_t s : train_shots) has_truth = has_truth && !store.shots()[s].poses.empty();
  Pose mean_motion = Pose::Identity();
  if (has_truth) mean_motion = MeanRelativeMotion(store, train_shots);
  if (o.oracle_pose && !has_truth)
    throw InputError(o.store, 0, "--oracle-pose needs ground-truth poses in every training shot");
  if (o.oracle_depth) {
    for (uint32_t s : train_shots) {
      if (!store.has_depth(s)) {
        throw InputError(o.store, 0,
                         "--oracle-depth needs ground-truth depth in every training shot (shot " +
                             store.shots()[s].name +
                             " has none: prepare the drives with depth PNGs or Velodyne scans)");
      }
    }
  }

  if (!o.resume && o.travel_direction == "images" && o.network.pose_net == "idvo" &&
      (o.network.init_forward != 0.0 || o.network.motion_model == "vehicle") && !o.oracle_pose) {
    std::optional<flow::TravelDirection> truth;
    const flow::TravelDirection d =
        EstimateTravelDirection(store, train_shots, o.travel_direction_pairs, &truth);
    std::string line =
        "direction of travel in the camera, from the training images (five-point, "
        "median of " +
        std::to_string(d.pairs) + " pairs): tx/tz " + FormatNumber(d.x_over_z, 3) + ", ty/tz " +
        FormatNumber(d.y_over_z, 3);
    if (truth)
      line += " (the store's poses, same pairs: " + FormatNumber(truth->x_over_z, 3) + ", " +
              FormatNumber(truth->y_over_z, 3) + ")";
    if (d.pairs == 0) {
      line = "no pair of training images gave a direction of travel: straight ahead";
    } else {
      o.network.direction_x = std::clamp(d.x_over_z, -1.0, 1.0);
      o.network.direction_y = std::clamp(d.y_over_z, -1.0, 1.0);
    }
    LogInfo(line);
  }
  Model model(o.network, window);
  if (!o.init_depth.empty() && !o.resume) LoadDepthInto(o.init_depth, &model, torch::kCPU);
  model.to(device);
  model.train(true);
  // With --oracle-pose the depth is metric: a learnt global scale (log metres) takes it from
  // the network's ~0.2 m at start-up to the scene's scale at once.
  ObjectiveMode mode;
  mode.oracle_pose = o.oracle_pose;
  mode.oracle_depth = o.oracle_depth;
  // With --warmup-pose constant the pose head's bias (the constant motion of the frozen
  // network) is a group of its own, at warmup_motion_lr during the warm-up.
  torch::Tensor motion_bias;
  if (o.warmup_pose == "constant") motion_bias = model.pose->named_parameters()["pose_head.bias"];
  // The pose weights that learn in this phase: in the warm-up none ("frozen"), the bias alone
  // ("constant") or all ("trained"); after it, all. The others need no gradient.
  std::optional<bool> pose_phase_is_warmup;
  auto set_pose_learning = [&](bool warmup) {
    if (pose_phase_is_warmup == warmup) return;
    pose_phase_is_warmup = warmup;
    const bool all = !warmup || o.warmup_pose == "trained";
    for (torch::Tensor& p : model.pose->parameters())
      p.set_requires_grad(all || (motion_bias.defined() && p.is_same(motion_bias)));
  };
  std::vector<torch::Tensor> parameters;
  for (const torch::Tensor& p : model.parameters())
    if (!motion_bias.defined() || !p.is_same(motion_bias)) parameters.push_back(p);
  if (o.oracle_pose) {
    mode.log_depth_scale = torch::full({}, std::log(50.0), torch::TensorOptions().device(device))
                               .set_requires_grad(true);
    parameters.push_back(mode.log_depth_scale);
  }
  const auto adam = torch::optim::AdamOptions(o.learning_rate).betas({o.beta1, o.beta2});
  std::vector<torch::optim::OptimizerParamGroup> groups = {torch::optim::OptimizerParamGroup(
      parameters, std::make_unique<torch::optim::AdamOptions>(adam))};
  if (motion_bias.defined()) {
    groups.emplace_back(std::vector<torch::Tensor>{motion_bias},
                        std::make_unique<torch::optim::AdamOptions>(adam));
  }
  torch::optim::Adam optimizer(groups, adam);
  dataset::SamplerOptions sampler_options;
  sampler_options.batch = o.batch;
  sampler_options.lanes = o.lanes == 0 ? kLanesPerBatchSlot * o.batch : o.lanes;
  sampler_options.window = window;
  sampler_options.seed = o.seed;
  sampler_options.augment.enabled = o.augment;
  sampler_options.shots = train_shots;
  dataset::ShotSampler sampler(store, sampler_options);

  TrainSummary summary;
  int64_t iteration = 0;
  LstmState lanes;
  double best = std::numeric_limits<double>::infinity();
  if (o.resume) {
    LoadCheckpointInto(last_path, &model, &optimizer, &lanes, device);
    iteration = resume_record.at("iteration").get<int64_t>();
    sampler.RestoreState(resume_record.at("sampler"), last_path);
    if (lanes.defined() && lanes.h.size(1) != sampler_options.lanes) {
      throw InputError(last_path, 0,
                       "holds the LSTM state of " + std::to_string(lanes.h.size(1)) +
                           " lanes, the run uses " + std::to_string(sampler_options.lanes));
    }
    best = resume_record.value("best_metric", std::numeric_limits<double>::infinity());
    if (mode.log_depth_scale.defined()) {
      torch::NoGradGuard no_grad;
      mode.log_depth_scale.fill_(resume_record.value("log_depth_scale", std::log(50.0)));
    }
    summary.first_iteration = iteration;
    TruncateLog((run / "log.csv").string(), iteration);
    TruncateLog((run / "validation.csv").string(), iteration);
  }
  fs::create_directories(run / "checkpoints");
  nlohmann::json resolved = ToJson(o);
  resolved["store_window"] = store.window();
  resolved["window_used"] = window;
  resolved["lanes_used"] = sampler_options.lanes;
  resolved["train_shots"] = train_shots.size();
  resolved["val_shots"] = val_shots.size();
  resolved["device_used"] = device.str();
  resolved["threads_used"] = torch::get_num_threads();
  resolved["tool_version"] = kVersion;
  WriteFileAtomic((run / "options.json").string(), resolved.dump(2) + "\n");

  const nlohmann::json& store_options = store.options();
  const nlohmann::json input = {{"width", store.width()},
                                {"height", store.height()},
                                {"crop_top", store_options.value("crop_top", 0)},
                                {"crop_bottom", store_options.value("crop_bottom", 0)},
                                {"store", o.store}};
  auto record_for = [&](int64_t at, const nlohmann::json& sampler_state) {
    nlohmann::json r;
    r["iteration"] = at;
    r["options"] = ToJson(o);
    r["sampler"] = sampler_state;
    r["input"] = input;
    if (std::isfinite(best)) r["best_metric"] = best;
    if (mode.log_depth_scale.defined()) r["log_depth_scale"] = mode.log_depth_scale.item<double>();
    return r;
  };

  const std::vector<std::string>& names = LossTermNames();
  const std::string log_path = (run / "log.csv").string();
  const std::string val_path = (run / "validation.csv").string();
  const bool new_log = !fs::exists(log_path);
  std::ofstream log(log_path, std::ios::app);
  if (new_log) {
    log << "iteration,elapsed_s,total";
    for (const auto& n : names) log << "," << n;
    log << ",t_over_depth,iterations_per_s\n";
  }
  const bool new_val = !fs::exists(val_path);
  std::ofstream val_log(val_path, std::ios::app);
  if (new_val) {
    val_log << "iteration,loss,snippet_ate,snippet_ate_std,mean_odometry_ate,windows,"
               "snippet_ate_cold,snippet_ate_cold_std,loss_windows,abs_rel,abs_rel_constant,"
               "depth_images,t_over_depth\n";
  }
  const std::string disparity_path = (run / "disparity.csv").string();
  const bool new_disparity = !fs::exists(disparity_path);
  std::ofstream disparity_log(disparity_path, std::ios::app);
  if (new_disparity) {
    disparity_log << "iteration,scale,pixels,saturated_share";
    const std::vector<double>& edges = DisparityBinEdges();
    for (size_t b = 0; b < edges.size(); ++b) {
      disparity_log << ",share_rel_" << FormatNumber(edges[b], 3) << "_"
                    << (b + 1 < edges.size() ? FormatNumber(edges[b + 1], 3) : std::string("inf"));
    }
    disparity_log << "\n";
  }

  // The loader runs one batch ahead on its own thread; the sampler state saved with a
  // checkpoint is the one before that look-ahead.
  struct Fetched {
    Batch batch;
    std::vector<bool> continues;
    std::vector<int64_t> lanes;  // the sampler lane of each batch slot
  };
  auto fetch = [&sampler, &device]() {
    std::vector<dataset::Sample> samples = sampler.NextBatch();
    Fetched f;
    for (const auto& s : samples) {
      f.continues.push_back(s.continues);
      f.lanes.push_back(s.lane);
    }
    f.batch = ToBatch(samples, device);
    return f;
  };
  nlohmann::json sampler_state = sampler.SaveState();
  std::future<Fetched> next = std::async(std::launch::async, fetch);

  // One validation (model/readout.h's two readings, depth, disparity histograms); best.pt only
  // once the warm-up is over, on the headline (carried) snippet ATE.
  auto validate = [&]() {
    DisparityStats disparity;
    ValidationRecord v = Validate(model, val_store, val_shots, val_windows, window, o.loss, mode,
                                  o.batch, device, has_truth ? &mean_motion : nullptr,
                                  o.oracle_depth ? nullptr : &disparity, o.mirror_readout);
    v.iteration = iteration;
    summary.validations.push_back(v);
    val_log << iteration << "," << CsvNumber(v.loss) << "," << CsvNumber(v.ate) << ","
            << CsvNumber(v.ate_std) << "," << CsvNumber(v.baseline_ate) << "," << v.windows << ","
            << CsvNumber(v.ate_cold) << "," << CsvNumber(v.ate_cold_std) << "," << v.loss_windows
            << "," << CsvNumber(v.abs_rel) << "," << CsvNumber(v.abs_rel_constant) << ","
            << v.depth_images << "," << CsvNumber(v.translation_over_depth) << "\n";
    val_log.flush();
    for (size_t sc = 0; sc < disparity.counts.size(); ++sc) {
      disparity_log << iteration << "," << sc << "," << disparity.pixels[sc] << ","
                    << CsvNumber(disparity.saturated[sc] / disparity.pixels[sc]);
      for (double c : disparity.counts[sc])
        disparity_log << "," << CsvNumber(c / disparity.pixels[sc]);
      disparity_log << "\n";
    }
    disparity_log.flush();
    std::string line = "validation at " + std::to_string(iteration) + ": loss " +
                       FormatNumber(v.loss, 4) + ", snippet ATE carried " + FormatNumber(v.ate, 4) +
                       " / cold " + FormatNumber(v.ate_cold, 4) + " (mean odometry " +
                       FormatNumber(v.baseline_ate, 4) + ") on " + std::to_string(v.windows) +
                       " windows";
    if (v.depth_images > 0) {
      line += "; depth abs_rel " + FormatNumber(v.abs_rel, 4) + " (constant " +
              FormatNumber(v.abs_rel_constant, 4) + ")";
    }
    LogInfo(line + "; t/depth " + FormatNumber(v.translation_over_depth, 3));
    // best.pt: only once the warm-up is over, on the headline (carried) snippet ATE.
    const double metric = std::isfinite(v.ate) ? v.ate : v.loss;
    if (iteration > o.warmup_iterations && metric < best) {
      best = metric;
      SaveCheckpoint(best_path, model, nullptr, {}, record_for(iteration, sampler_state));
      summary.best_checkpoint = best_path;
    }
  };
  // The untrained reading first, so that every run shows where it started.
  if (!o.resume && o.iterations > 0 && o.validate_every > 0 && !val_windows.empty()) validate();
  StopSignals signals;
  const auto start = std::chrono::steady_clock::now();
  const int64_t first = iteration;
  auto save_last = [&]() {
    SaveCheckpoint(last_path, model, &optimizer, lanes, record_for(iteration, sampler_state));
    summary.last_checkpoint = last_path;
  };
  while (iteration < o.iterations) {
    const Fetched fetched = next.get();
    const Batch& batch = fetched.batch;
    const std::vector<bool>& continues = fetched.continues;
    const torch::Tensor lane_index = torch::tensor(fetched.lanes, torch::kLong).to(device);
    const nlohmann::json state_after_batch = sampler.SaveState();
    next = std::async(std::launch::async, fetch);

    const bool warmup = iteration < o.warmup_iterations;
    const double lr = !warmup && o.learning_rate_after_warmup > 0.0 ? o.learning_rate_after_warmup
                                                                    : o.learning_rate;
    auto& param_groups = optimizer.param_groups();
    for (size_t g = 0; g < param_groups.size(); ++g) {
      const double group_lr = g == 1 && warmup ? o.warmup_motion_lr : lr;  // 1: motion_bias
      static_cast<torch::optim::AdamOptions&>(param_groups[g].options()).lr(group_lr);
    }
    mode.warmup = warmup;
    set_pose_learning(warmup);
    LstmState state;
    if (o.carry_state && lanes.defined()) {
      // A lane continues its state when its window follows the previous one, except for a
      // share of cold starts (drawn from the seed, iteration and lane: nothing to save).
      std::vector<float> keep;
      for (size_t lane = 0; lane < continues.size(); ++lane) {
        const bool cold = UnitHash(o.seed, static_cast<uint64_t>(iteration),
                                   static_cast<uint64_t>(fetched.lanes[lane])) < o.cold_share;
        keep.push_back(continues[lane] && !cold ? 1.0f : 0.0f);
      }
      // `lanes` holds every sampler lane's state ([layers, lanes, hidden]); this batch's rows.
      const torch::Tensor mask = torch::tensor(keep).to(device).view({1, -1, 1});
      state.h = lanes.h.index_select(1, lane_index) * mask;
      state.c = lanes.c.index_select(1, lane_index) * mask;
    }
    Objective obj = ComputeObjective(model, batch, o.loss, mode, state);
    double total = obj.total.item<double>();
    if (iteration + 1 == o.fail_at_iteration) total = std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(total)) {
      std::string terms;
      for (size_t i = 0; i < names.size(); ++i)
        terms += " " + names[i] + "=" + FormatNumber(obj.terms[i].item<double>(), 4);
      next.wait();
      throw InputError(
          "training diverged at iteration " + std::to_string(iteration + 1) + ": the loss is " +
          FormatNumber(total) + " (" + terms.substr(1) + "); stopped, the last good checkpoint " +
          (fs::exists(last_path) ? "is " + last_path : std::string("was never written")) +
          " (lower --lr, or --resume from it)");
    }
    optimizer.zero_grad();
    obj.total.backward();
    optimizer.step();
    if (obj.pose.state.defined()) {
      const torch::Tensor h = obj.pose.state.h.detach(), c = obj.pose.state.c.detach();
      if (!lanes.defined()) {
        const int64_t all = sampler_options.lanes;
        lanes = {torch::zeros({h.size(0), all, h.size(2)}, h.options()),
                 torch::zeros({c.size(0), all, c.size(2)}, c.options())};
      }
      lanes.h.index_copy_(1, lane_index, h);
      lanes.c.index_copy_(1, lane_index, c);
    }
    ++iteration;
    sampler_state = state_after_batch;
    summary.last_loss = total;

    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rate = static_cast<double>(iteration - first) / std::max(elapsed, 1e-9);
    log << iteration << "," << CsvNumber(elapsed) << "," << CsvNumber(total);
    for (const auto& t : obj.terms) log << "," << CsvNumber(t.item<double>());
    log << "," << CsvNumber(obj.translation_over_depth) << "," << CsvNumber(rate) << "\n";
    if (iteration % o.log_every == 0 || iteration == o.iterations) {
      log.flush();
      std::string line = "iter " + std::to_string(iteration) + "/" + std::to_string(o.iterations) +
                         (warmup ? " (warm-up)" : "") + "  loss " + FormatNumber(total, 4);
      for (size_t i = 0; i < names.size(); ++i)
        line += "  " + names[i] + " " + FormatNumber(obj.terms[i].item<double>(), 3);
      line += "  " + FormatNumber(rate, 3) + " it/s  ETA " +
              FormatDuration(static_cast<double>(o.iterations - iteration) / rate);
      LogInfo(line);
    }

    const bool stop = signals.requested();
    if (o.validate_every > 0 && !val_windows.empty() &&
        (iteration % o.validate_every == 0 || iteration == o.iterations)) {
      validate();
    }
    if ((o.checkpoint_every > 0 && iteration % o.checkpoint_every == 0) ||
        iteration == o.iterations || stop) {
      save_last();
    }
    if (stop) {
      summary.interrupted = true;
      LogInfo("stopped by signal " + std::to_string(g_stop_signal.load()) + " at iteration " +
              std::to_string(iteration) + "; checkpoint " + last_path +
              " (continue with --resume)");
      break;
    }
  }
  next.wait();
  if (o.iterations == 0 && !o.resume) save_last();  // the untrained network, for baselines
  log.flush();
  summary.iterations = iteration;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.iterations_per_s =
      static_cast<double>(iteration - first) / std::max(summary.seconds, 1e-9);
  if (summary.last_checkpoint.empty() && fs::exists(last_path)) summary.last_checkpoint = last_path;
  if (fs::exists(best_path)) summary.best_checkpoint = best_path;
  return summary;
}

}  // namespace idvo::model
