#include "model/validation.h"

#include "evaluate/depth_metrics.h"
#include "evaluate/error_stats.h"
#include "evaluate/snippet_ate.h"
#include "model/batch.h"
#include "model/distributed.h"
#include "model/readout.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace idvo::model {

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

namespace {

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

}  // namespace

// Bins of disparity / its image's mean in disparity.csv (the last is open).
const std::vector<double>& DisparityBinEdges() {
  static const std::vector<double> edges = {0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0};
  return edges;
}

void DisparityStats::Add(const std::vector<torch::Tensor>& disparities) {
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

namespace {

// Doubles packed as bytes (a worker's validation results, exchanged through the rendezvous
// store; NaN and the last bit survive).
class Packed {
 public:
  Packed() = default;
  explicit Packed(std::string bytes) : bytes_(std::move(bytes)) {}
  void Put(double v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void Put(const std::vector<double>& v) {
    Put(static_cast<double>(v.size()));
    for (double x : v) Put(x);
  }
  double Take() {
    double v = 0.0;
    if (at_ + sizeof v > bytes_.size()) throw std::logic_error("validation exchange: short record");
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::vector<double> TakeVector() {
    std::vector<double> v(static_cast<size_t>(Take()));
    for (double& x : v) x = Take();
    return v;
  }
  bool done() const { return at_ >= bytes_.size(); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  size_t at_ = 0;
};

}  // namespace

namespace {

// Counts of pixels (whole numbers as doubles: the sum is exact in any order).
void Pack(const DisparityStats& d, Packed* out) {
  out->Put(static_cast<double>(d.counts.size()));
  for (size_t s = 0; s < d.counts.size(); ++s) {
    out->Put(d.saturated[s]);
    out->Put(d.pixels[s]);
    out->Put(d.counts[s]);
  }
}

void AddPacked(Packed* in, DisparityStats* d) {
  const auto scales = static_cast<size_t>(in->Take());
  for (size_t s = 0; s < scales; ++s) {
    if (d->counts.size() <= s) {
      d->counts.emplace_back(DisparityBinEdges().size(), 0.0);
      d->saturated.push_back(0.0);
      d->pixels.push_back(0.0);
    }
    d->saturated[s] += in->Take();
    d->pixels[s] += in->Take();
    const std::vector<double> c = in->TakeVector();
    for (size_t b = 0; b < c.size() && b < d->counts[s].size(); ++b) d->counts[s][b] += c[b];
  }
}

}  // namespace

namespace {

// The depth protocol of validation: the evaluator's metrics (evaluate/depth_metrics.h) over the
// whole image (the stored frames are already cropped), median scaling, 1e-3 to 80 m.
evaluate::DepthMetricOptions ValidationDepthMetric() {
  evaluate::DepthMetricOptions o;
  o.crop = evaluate::DepthCrop::kNone;
  return o;
}

}  // namespace

// One validation, shared out between the workers: batch k of the loss windows and shot k of
// the validation shots go to worker k mod world; the per-batch and per-window values come back
// to every worker and are put together in the single-process order, so the record is the one
// a single process computes with the same `batch` (the global batch).
ValidationRecord ValidateModel(Model& model, const dataset::SnippetStore& store,
                               const std::vector<uint32_t>& shots,
                               const std::vector<WindowRef>& loss_windows, int window,
                               const LossOptions& loss, const ObjectiveMode& training_mode,
                               int batch, const torch::Device& device, const Pose* mean_motion,
                               DisparityStats* disparity, bool mirror, Workers* workers) {
  ValidationRecord record;
  model.train(false);
  torch::NoGradGuard no_grad;
  ObjectiveMode mode = training_mode;
  mode.warmup = false;
  const auto world = static_cast<size_t>(workers->world());
  const auto rank = static_cast<size_t>(workers->rank());
  Packed mine;  // [batch index, loss sum, ratio sum]..., then per shot, then the disparity
  std::vector<double> loss_part;
  size_t batch_index = 0;
  for (size_t first = 0; first < loss_windows.size();
       first += static_cast<size_t>(batch), ++batch_index) {
    if (batch_index % world != rank) continue;
    std::vector<dataset::Sample> samples;
    for (size_t i = first; i < std::min(loss_windows.size(), first + batch); ++i)
      samples.push_back(LoadWindow(store, loss_windows[i], window));
    const Batch b = ToBatch(samples, device);
    const Objective obj = ComputeObjective(model, b, loss, mode);
    loss_part.push_back(static_cast<double>(batch_index));
    loss_part.push_back(obj.total.item<double>() * static_cast<double>(samples.size()));
    loss_part.push_back(obj.translation_over_depth * static_cast<double>(samples.size()));
    if (disparity != nullptr) disparity->Add(obj.disparities);
  }
  mine.Put(loss_part);

  // The pose metrics on every window of every validation shot, read both ways.
  const bool stateful = model.options.pose_net != PoseNetMode::kSfmLearner;
  const evaluate::DepthMetricOptions metric = ValidationDepthMetric();
  std::vector<Pose> constant(1, Pose::Identity());  // the mean-odometry snippet
  if (mean_motion != nullptr) {
    for (int k = 1; k < window; ++k) constant.push_back(constant.back() * *mean_motion);
  }
  for (size_t j = rank; j < shots.size(); j += world) {
    const uint32_t shot = shots[j];
    std::vector<double> carried, cold, baseline, abs_rel, abs_rel_constant;
    const dataset::ShotInfo& info = store.shots()[shot];
    if (info.size() >= static_cast<size_t>(window)) {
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
      if (!info.poses.empty()) {
        // The mirror about the principal point's column (the store's intrinsics are at its
        // size).
        const double cx =
            mirror ? info.meta.intrinsics(0, 2) : std::numeric_limits<double>::quiet_NaN();
        PairReadings readings;
        if (stateful)
          readings = ReadPairs(model, frames, device, cx, /*carried=*/true, window, batch);
        else
          readings.cold_snippets = ColdSnippets(model, frames, window, batch, device, cx);
        const std::vector<std::vector<Pose>>& cold_snippets = readings.cold_snippets;
        const std::vector<Pose>& steps = readings.carried_steps;
        for (size_t f = 0; f < cold_snippets.size(); ++f) {
          std::vector<Pose> gt;
          for (int k = 0; k < window; ++k)
            gt.push_back(InverseRigid(info.poses[f]) * info.poses[f + k]);
          const double cold_ate = evaluate::SnippetAte(Positions(gt), Positions(cold_snippets[f]));
          cold.push_back(cold_ate);
          carried.push_back(stateful
                                ? evaluate::SnippetAte(
                                      Positions(gt), Positions(SnippetFromSteps(steps, f, window)))
                                : cold_ate);
          if (mean_motion != nullptr)
            baseline.push_back(evaluate::SnippetAte(Positions(gt), Positions(constant)));
        }
      }
    }
    for (const auto* v : {&carried, &cold, &baseline, &abs_rel, &abs_rel_constant}) mine.Put(*v);
  }
  if (disparity != nullptr) Pack(*disparity, &mine);
  model.train(true);

  // Every worker's part, in the single-process order.
  const std::vector<std::string> parts = workers->AllGather("validation", mine.bytes());
  std::vector<Packed> readers;
  for (const std::string& p : parts) readers.emplace_back(p);
  std::vector<double> loss_sums(batch_index, 0.0), ratio_sums(batch_index, 0.0);
  for (Packed& r : readers) {
    const std::vector<double> part = r.TakeVector();
    for (size_t i = 0; i + 2 < part.size(); i += 3) {
      loss_sums[static_cast<size_t>(part[i])] = part[i + 1];
      ratio_sums[static_cast<size_t>(part[i])] = part[i + 2];
    }
  }
  double loss_sum = 0.0, ratio_sum = 0.0;
  for (size_t i = 0; i < batch_index; ++i) {
    loss_sum += loss_sums[i];
    ratio_sum += ratio_sums[i];
  }
  std::vector<double> carried, cold, baseline, abs_rel, abs_rel_constant;
  for (size_t j = 0; j < shots.size(); ++j) {
    Packed& r = readers[j % world];
    for (auto* v : {&carried, &cold, &baseline, &abs_rel, &abs_rel_constant}) {
      const std::vector<double> part = r.TakeVector();
      v->insert(v->end(), part.begin(), part.end());
    }
  }
  if (disparity != nullptr) {
    DisparityStats all;
    for (Packed& r : readers) AddPacked(&r, &all);
    *disparity = all;
  }
  record.loss_windows = loss_windows.size();
  record.loss = loss_windows.empty() ? std::numeric_limits<double>::quiet_NaN()
                                     : loss_sum / static_cast<double>(loss_windows.size());
  record.translation_over_depth = loss_windows.empty()
                                      ? std::numeric_limits<double>::quiet_NaN()
                                      : ratio_sum / static_cast<double>(loss_windows.size());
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

}  // namespace idvo::model
