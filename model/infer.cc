#include "model/infer.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/json_schema.h"
#include "common/log.h"
#include "common/progress.h"
#include "dataset/store.h"
#include "evaluate/npy.h"
#include "evaluate/trajectory_io.h"
#include "image/image_io.h"
#include "ingest/kitti_dataset.h"
#include "ingest/kitti_raw.h"
#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/odometry.h"
#include "model/readout.h"

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <limits>
#include <utility>

namespace idvo::model {

namespace fs = std::filesystem;

namespace {

struct InputGeometry {
  int width = 416;
  int height = 128;
  int crop_top = 0;
  int crop_bottom = 0;
};

InputGeometry GeometryOf(const nlohmann::json& record, const std::string& checkpoint) {
  InputGeometry g;
  try {
    const nlohmann::json& in = record.at("input");
    g.width = in.at("width").get<int>();
    g.height = in.at("height").get<int>();
    g.crop_top = in.value("crop_top", 0);
    g.crop_bottom = in.value("crop_bottom", 0);
  } catch (const nlohmann::json::exception&) {
    throw InputError(checkpoint, 0, "the checkpoint does not record its input size");
  }
  return g;
}

// Reads an image as `idvo prepare` stores it: crop rows, area-resize, RGB.
cv::Mat LoadAsStored(const std::string& path, const InputGeometry& g) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, 0, "cannot read the image (missing)");
  const cv::Mat bgr = image::ReadPngColor(path);  // throws naming the file
  if (bgr.rows <= g.crop_top + g.crop_bottom + 1)
    throw InputError(path, 0, "is too small for the training crop");
  cv::Mat resized, rgb;
  cv::resize(bgr.rowRange(g.crop_top, bgr.rows - g.crop_bottom), resized,
             cv::Size(g.width, g.height), 0, 0, cv::INTER_AREA);
  cv::cvtColor(resized, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

void CheckSequenceLength(const std::string& root, const ingest::ShotSource& shot, int window) {
  if (shot.frames.size() < static_cast<size_t>(window)) {
    throw InputError((fs::path(root) / "sequences" / shot.drive).string(), 0,
                     "has " + std::to_string(shot.frames.size()) +
                         " frames, fewer than one window of " + std::to_string(window));
  }
}

// The snippet files and the full trajectory of one sequence from its steps k_from_(k+1)
// (`windows`, when not empty, holds each snippet's own poses instead of chained steps).
void WriteSequence(StagedDirectory* out, const std::string& sequence,
                   const std::vector<double>& times, const std::vector<Pose>& steps,
                   const std::vector<std::vector<Pose>>& windows, int snippet_window) {
  evaluate::Trajectory full;
  full.world_from_cam.push_back(Pose::Identity());
  for (const Pose& step : steps) full.world_from_cam.push_back(full.world_from_cam.back() * step);
  out->Write(sequence + ".txt", evaluate::FormatKitti(full));
  const size_t n = full.size();
  for (size_t f = 0; f + snippet_window <= n; ++f) {
    evaluate::Trajectory snippet;
    snippet.world_from_cam =
        windows.empty() ? SnippetFromSteps(steps, f, snippet_window) : windows[f];
    for (int k = 0; k < snippet_window; ++k) snippet.timestamps_s.push_back(times[f + k]);
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.txt", f);
    out->Write("snippets/" + sequence + "/" + name, evaluate::FormatTum(snippet));
  }
}

// A sequence's frames as `idvo prepare` stores them, decoded on demand and in order: Read(first,
// last) gives frames [first, last) and forgets the frames before `first`, so that only a chunk
// is in memory (the readouts ask for consecutive, overlapping chunks).
class SequenceFrames {
 public:
  SequenceFrames(const ingest::ShotSource& shot, const InputGeometry& g, Progress* progress)
      : shot_(shot), g_(g), progress_(progress) {}

  torch::Tensor Read(int64_t first, int64_t last) {
    TORCH_CHECK(first >= base_ && last <= static_cast<int64_t>(shot_.frames.size()) && first < last,
                "frames read out of order");
    while (base_ < first && !cached_.empty()) {
      cached_.pop_front();
      ++base_;
    }
    if (cached_.empty()) base_ = first;
    while (base_ + static_cast<int64_t>(cached_.size()) < last) {
      const size_t next = static_cast<size_t>(base_) + cached_.size();
      cached_.push_back(ImageToTensor(LoadAsStored(shot_.frames[next].image_path, g_)));
      progress_->Advance();
    }
    return torch::stack(std::vector<torch::Tensor>(cached_.begin() + (first - base_),
                                                   cached_.begin() + (last - base_)));
  }

 private:
  const ingest::ShotSource& shot_;
  InputGeometry g_;
  Progress* progress_;
  std::deque<torch::Tensor> cached_;  // frames base_, base_ + 1, ...
  int64_t base_ = 0;
};

}  // namespace

InferSummary RunInferDepth(const InferDepthOptions& o) {
  o.Check();
  CheckOutputPath(o.output, o.force);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ingest::ImageRef> refs = ingest::ReadImageList(o.files);
  if (refs.empty()) throw InputError(o.files, 0, "lists no image");
  const torch::Device device = ResolveDevice(o.device, o.threads);
  nlohmann::json record;
  Model model = LoadModel(o.checkpoint, device, &record);
  const InputGeometry g = GeometryOf(record, o.checkpoint);
  model.train(false);
  torch::NoGradGuard no_grad;
  std::vector<float> depths;
  depths.reserve(refs.size() * static_cast<size_t>(g.width * g.height));
  Progress progress("infer depth", refs.size(), "images");
  for (size_t first = 0; first < refs.size(); first += static_cast<size_t>(o.batch)) {
    std::vector<torch::Tensor> images;
    for (size_t i = first; i < std::min(refs.size(), first + o.batch); ++i) {
      const ingest::ImageRef& r = refs[i];
      char frame[16];
      std::snprintf(frame, sizeof(frame), "%010lld", static_cast<long long>(r.frame));
      const std::string path =
          (fs::path(o.data_root) / r.date / r.drive / ("image_0" + std::to_string(r.camera)) /
           "data" / (std::string(frame) + ".png"))
              .string();
      images.push_back(ImageToTensor(LoadAsStored(path, g)));
    }
    torch::Tensor depth;
    if (o.constant_m > 0.0) {
      depth =
          torch::full({static_cast<int64_t>(images.size()), 1, g.height, g.width}, o.constant_m);
    } else {
      const torch::Tensor disparity = model.depth->forward(torch::stack(images).to(device))[0];
      depth = (1.0 / disparity).to(torch::kCPU, torch::kFloat).contiguous();
    }
    depths.insert(depths.end(), depth.data_ptr<float>(), depth.data_ptr<float>() + depth.numel());
    progress.Advance(images.size());
  }
  progress.Finish();
  evaluate::WriteNpyFloat(
      o.output, {refs.size(), static_cast<size_t>(g.height), static_cast<size_t>(g.width)}, depths,
      ReplaceIf(o.force));
  InferSummary s;
  s.items = refs.size();
  s.seconds = Seconds(start);
  s.outputs = {o.output};
  return s;
}

InferSummary RunInferPose(const InferPoseOptions& o) {
  o.Check();
  CheckOutputPath(o.out.output_dir, o.out.force);
  const auto start = std::chrono::steady_clock::now();
  const torch::Device device = ResolveDevice(o.device, o.threads);
  nlohmann::json record;
  Model model = LoadModel(o.checkpoint, device, &record);
  const InputGeometry g = GeometryOf(record, o.checkpoint);
  model.train(false);
  torch::NoGradGuard no_grad;
  const PoseNetMode net = model.options.pose_net;
  const int frames = model.frames;
  // The reading validation chose best.pt on (train --mirror-readout), unless overridden.
  // (The snippet network of the sfmlearner preset has no mirror reading.)
  const bool mirror = net != PoseNetMode::kSfmLearner &&
                      (o.mirror == MirrorMode::kOn ||
                       (o.mirror == MirrorMode::kAuto && record.contains("options") &&
                        record.at("options").value("mirror_readout", false)));
  const std::vector<ingest::ShotSource> shots =
      ingest::ListOdometryShots(o.out.odometry_root, o.out.sequences, {2});
  StagedDirectory out(o.out.output_dir, o.out.force);
  InferSummary s;
  for (const ingest::ShotSource& shot : shots) {
    const size_t n = shot.frames.size();
    CheckSequenceLength(o.out.odometry_root, shot, std::max(frames, o.out.snippet_window));
    std::vector<double> times;
    for (const auto& f : shot.frames) times.push_back(f.timestamp_s);
    Progress progress("infer pose " + shot.drive, n, "frames");
    SequenceFrames images(shot, g, &progress);
    // The principal point's column at the network's size (prepare's scaling: cx * w / W).
    double mirror_cx = std::numeric_limits<double>::quiet_NaN();
    if (mirror) {
      const int full_width =
          shot.width > 0 ? shot.width : image::ReadPngColor(shot.frames[0].image_path).cols;
      mirror_cx = shot.intrinsics(0, 2) * g.width / full_width;
    }
    std::vector<Pose> steps(n - 1);
    std::vector<std::vector<Pose>> windows;
    if (net == PoseNetMode::kSfmLearner) {
      // Each step k_from_(k+1) from the window centred nearest to k+1 that holds both frames:
      // its outputs are source_from_target, so target_from_i = inv(out[i]) (identity for the
      // target) and k_from_(k+1) = inv(target_from_k) target_from_(k+1).
      const int target = frames / 2;
      const size_t lowest = static_cast<size_t>(target);
      const size_t highest = n - static_cast<size_t>(frames - target);
      auto target_from = [&](const std::vector<PoseVector>& out, size_t centre, size_t i) {
        if (i == centre) return Pose(Pose::Identity());
        const size_t position = i + target - centre;  // in the window
        const size_t index = position < static_cast<size_t>(target) ? position : position - 1;
        return InverseRigid(PoseFromVector(out[index]));
      };
      size_t cached_centre = n;
      std::vector<PoseVector> cached;
      for (size_t k = 0; k + 1 < n; ++k) {
        const size_t centre = std::clamp(k + 1, lowest, highest);
        if (centre != cached_centre) {
          const torch::Tensor window = images.Read(static_cast<int64_t>(centre - target),
                                                   static_cast<int64_t>(centre - target + frames));
          cached = PoseRows(model.pose->forward(window.unsqueeze(0).to(device)).poses[0]);
          cached_centre = centre;
        }
        steps[k] =
            InverseRigid(target_from(cached, centre, k)) * target_from(cached, centre, k + 1);
      }
    } else {
      // The full trajectory: the carried pass (model/readout.h); its snippets are cut from it
      // unless --snippet-state cold asks for each snippet from a zero state.
      PairReadings readings = ReadPairs(
          model, static_cast<int64_t>(n),
          [&images](int64_t first, int64_t last) { return images.Read(first, last); }, device,
          mirror_cx, /*carried=*/true,
          o.snippet_state == SnippetState::kCold ? o.out.snippet_window : 0, 16);
      steps = std::move(readings.carried_steps);
      windows = std::move(readings.cold_snippets);
    }
    progress.Finish();
    WriteSequence(&out, shot.drive, times, steps, windows, o.out.snippet_window);
    s.items += n;
    s.outputs.push_back((fs::path(o.out.output_dir) / (shot.drive + ".txt")).string());
  }
  const std::string readout =
      net == PoseNetMode::kSfmLearner
          ? "sfmlearner snippet network: every snippet from its own window (no state)"
      : o.snippet_state == SnippetState::kCold
          ? "cold: each snippet from a zero LSTM state; NN.txt from the carried pass"
          : "carried: NN.txt and its snippets from one pass, the LSTM state carried from "
            "the sequence's first frame (chunks of the training window, overlapping by "
            "one frame, as in training)";
  const nlohmann::json provenance = {
      {"checkpoint", o.checkpoint},
      {"snippet_window", o.out.snippet_window},
      {"snippet_state", net == PoseNetMode::kSfmLearner ? "none" : EnumName(o.snippet_state)},
      {"mirror", mirror},
      {"readout", readout}};
  out.Write("inference.json", DumpJson(provenance, 2) + "\n");
  out.Commit();
  s.seconds = Seconds(start);
  return s;
}

InferSummary RunMeanOdometry(const MeanOdometryOptions& o) {
  o.Check();
  CheckOutputPath(o.out.output_dir, o.out.force);
  const auto start = std::chrono::steady_clock::now();
  const dataset::SnippetStore store(o.store);
  std::vector<uint32_t> shots;
  for (uint32_t i = 0; i < store.shots().size(); ++i) shots.push_back(i);
  const Pose mean = MeanRelativeMotion(store, shots);
  const std::vector<ingest::ShotSource> sequences =
      ingest::ListOdometryShots(o.out.odometry_root, o.out.sequences, {2});
  StagedDirectory out(o.out.output_dir, o.out.force);
  InferSummary s;
  for (const ingest::ShotSource& shot : sequences) {
    const size_t n = shot.frames.size();
    CheckSequenceLength(o.out.odometry_root, shot, o.out.snippet_window);
    std::vector<double> times;
    for (const auto& f : shot.frames) times.push_back(f.timestamp_s);
    WriteSequence(&out, shot.drive, times, std::vector<Pose>(n - 1, mean), {},
                  o.out.snippet_window);
    s.items += n;
    s.outputs.push_back((fs::path(o.out.output_dir) / (shot.drive + ".txt")).string());
  }
  out.Commit();
  s.seconds = Seconds(start);
  return s;
}

}  // namespace idvo::model
