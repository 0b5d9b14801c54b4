#include "dataset/sampler.h"

#include "common/error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace idvo::dataset {

cv::Mat ScaleAndCrop(const cv::Mat& rgb, double scale, const cv::Point& offset,
                     const cv::Size& size, Eigen::Matrix3d* intrinsics) {
  const int width = static_cast<int>(std::lround(rgb.cols * scale));
  const int height = static_cast<int>(std::lround(rgb.rows * scale));
  cv::Mat scaled;
  cv::resize(rgb, scaled, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  // The same mapping as the image: x' = s_x x - offset (s_x = width / cols exactly).
  const double sx = static_cast<double>(width) / rgb.cols,
               sy = static_cast<double>(height) / rgb.rows;
  intrinsics->row(0) *= sx;
  intrinsics->row(1) *= sy;
  (*intrinsics)(0, 2) -= offset.x;
  (*intrinsics)(1, 2) -= offset.y;
  return scaled(cv::Rect(offset, size)).clone();
}

cv::Mat ScaleAndCropDepth(const cv::Mat& depth, double scale, const cv::Point& offset,
                          const cv::Size& size) {
  const int width = static_cast<int>(std::lround(depth.cols * scale));
  const int height = static_cast<int>(std::lround(depth.rows * scale));
  return ResizeDepth(depth, cv::Size(width, height))(cv::Rect(offset, size)).clone();
}

namespace {

// A seed of its own for each (seed, stream) (SplitMix64's finaliser over both).
uint64_t MixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + (stream + 1) * 0xD1B54A32D192ED03ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Fisher-Yates with the given generator (portable, seeded).
void Shuffle(std::vector<uint32_t>* v, Rng* rng) {
  for (size_t i = v->size(); i > 1; --i) std::swap((*v)[i - 1], (*v)[rng->Next() % i]);
}

// A left-right flipped copy (never in place: the store may hand out a cached frame).
cv::Mat Mirrored(const cv::Mat& image) {
  cv::Mat out;
  cv::flip(image, out, 1);
  return out;
}

}  // namespace

Pose MirrorPose(const Pose& pose) {
  Pose m = pose;
  // M T M with M = diag(-1, 1, 1): the entries with exactly one x index change sign.
  for (int i = 1; i < 3; ++i) {
    m(0, i) = -m(0, i);
    m(i, 0) = -m(i, 0);
  }
  m(0, 3) = -m(0, 3);
  return m;
}

ShotSampler::ShotSampler(const SnippetStore& store, const SamplerOptions& options)
    : store_(store),
      options_(options),
      rng_(options.shards > 1 ? MixSeed(options.seed, static_cast<uint64_t>(options.shard))
                              : options.seed) {
  if (options_.window == 0) options_.window = store.window();
  if (options_.batch < 1) throw InputError("sampler: batch must be at least 1");
  if (options_.shards < 1 || options_.shard < 0 || options_.shard >= options_.shards)
    throw InputError("sampler: shard " + std::to_string(options_.shard) + " of " +
                     std::to_string(options_.shards) + " does not exist");
  for (uint32_t i = 0; i < store.shots().size(); ++i) {
    if (!options_.shots.empty() &&
        std::find(options_.shots.begin(), options_.shots.end(), i) == options_.shots.end())
      continue;
    if (static_cast<int>(store.shots()[i].size()) >= options_.window) eligible_.push_back(i);
  }
  if (eligible_.empty()) {
    throw InputError(store.path(), 0,
                     "has no shot of at least " + std::to_string(options_.window) + " frames");
  }
  if (eligible_.size() < static_cast<size_t>(options_.shards)) {
    throw InputError(store.path(), 0,
                     "has " + std::to_string(eligible_.size()) + " shots of at least " +
                         std::to_string(options_.window) + " frames, fewer than the sampler's " +
                         std::to_string(options_.shards) +
                         " shards (one per worker unless --sampler-shards): each needs one");
  }
  order_ = eligible_;
  if (options_.lanes == 0) options_.lanes = options_.batch;
  if (options_.lanes < options_.batch)
    throw InputError("sampler: --lanes must be 0 or at least the batch (" +
                     std::to_string(options_.batch) + ")");
  lanes_.resize(static_cast<size_t>(options_.lanes));
  order_position_ = order_.size();  // shuffle on the first draw
}

uint32_t ShotSampler::DrawShot() {
  if (order_position_ >= order_.size()) {
    if (options_.shards == 1) {
      Shuffle(&order_, &rng_);
    } else {  // this shard's share of the pass's permutation
      std::vector<uint32_t> all = eligible_;
      Rng pass(MixSeed(options_.seed ^ 0x5bd1e995ULL, passes_));
      Shuffle(&all, &pass);
      order_.clear();
      for (size_t i = static_cast<size_t>(options_.shard); i < all.size();
           i += static_cast<size_t>(options_.shards))
        order_.push_back(all[i]);
    }
    ++passes_;
    order_position_ = 0;
    if (samples_ > 0) ++epochs_;
  }
  return order_[order_position_++];
}

Sample ShotSampler::Load(uint32_t shot, uint32_t start, bool continues, bool mirrored, bool read) {
  const ShotInfo& info = store_.shots()[shot];
  Sample sample;
  sample.shot = shot;
  sample.start = start;
  sample.continues = continues;
  sample.mirrored = mirrored;
  sample.intrinsics = info.meta.intrinsics;
  const size_t w = static_cast<size_t>(options_.window);
  const AugmentOptions& a = options_.augment;
  double scale = 1.0, brightness = 0.0, contrast = 1.0;
  cv::Point offset(0, 0);
  const cv::Size size(store_.width(), store_.height());
  if (a.enabled) {
    scale = rng_.Uniform(1.0, a.max_scale);
    const int extra_x = static_cast<int>(std::lround(size.width * scale)) - size.width;
    const int extra_y = static_cast<int>(std::lround(size.height * scale)) - size.height;
    offset = cv::Point(
        extra_x > 0 ? static_cast<int>(rng_.Next() % static_cast<uint64_t>(extra_x + 1)) : 0,
        extra_y > 0 ? static_cast<int>(rng_.Next() % static_cast<uint64_t>(extra_y + 1)) : 0);
    brightness = rng_.Uniform(-a.brightness, a.brightness) * 255.0;
    contrast = 1.0 + rng_.Uniform(-a.contrast, a.contrast);
  }
  const bool depth = store_.has_depth(shot);
  for (size_t i = 0; i < w; ++i) {
    sample.timestamps_s.push_back(info.timestamps_s[start + i]);
    if (!info.poses.empty())
      sample.poses.push_back(mirrored ? MirrorPose(info.poses[start + i]) : info.poses[start + i]);
    if (!read) continue;
    cv::Mat frame = store_.ReadFrame(shot, start + i);
    if (depth) {
      cv::Mat map = store_.ReadDepth(shot, start + i);
      if (a.enabled) map = ScaleAndCropDepth(map, scale, offset, size);
      if (mirrored) map = Mirrored(map);
      sample.depths.push_back(map);
    }
    Eigen::Matrix3d k = info.meta.intrinsics;
    if (a.enabled) {
      frame = ScaleAndCrop(frame, scale, offset, size, &k);
      // I' = contrast (I - 128) + 128 + brightness, saturated.
      frame.convertTo(frame, CV_8UC3, contrast, 128.0 * (1.0 - contrast) + brightness);
    }
    if (mirrored) {  // column u -> W - 1 - u, so cx -> W - 1 - cx (and a skew would negate)
      frame = Mirrored(frame);
      k(0, 2) = static_cast<double>(size.width - 1) - k(0, 2);
      k(0, 1) = -k(0, 1);
    }
    sample.intrinsics = k;
    sample.frames.push_back(frame);
  }
  ++samples_;
  return sample;
}

std::vector<Sample> ShotSampler::NextBatch(bool load) {
  std::vector<Sample> batch;
  const uint32_t w = static_cast<uint32_t>(options_.window);
  const bool spread = lanes_.size() > static_cast<size_t>(options_.batch);
  std::vector<uint32_t> chosen(lanes_.size());
  for (uint32_t i = 0; i < chosen.size(); ++i) chosen[i] = i;
  if (spread) {  // a partial Fisher-Yates: `batch` distinct lanes, in random order
    for (size_t i = 0; i < static_cast<size_t>(options_.batch); ++i)
      std::swap(chosen[i], chosen[i + rng_.Next() % (chosen.size() - i)]);
  }
  chosen.resize(static_cast<size_t>(options_.batch));
  for (uint32_t index : chosen) {
    Lane& lane = lanes_[index];
    bool continues = lane.shot >= 0;
    if (lane.shot < 0 || lane.next + w > store_.shots()[static_cast<size_t>(lane.shot)].size()) {
      lane.shot = static_cast<int>(DrawShot());
      const uint32_t size =
          static_cast<uint32_t>(store_.shots()[static_cast<size_t>(lane.shot)].size());
      // A random offset inside the first step, so windows do not always start at frame 0;
      // with spread lanes anywhere in the shot, so lanes on one shot are at different places.
      const uint32_t range = spread ? size - w + 1 : std::max<uint32_t>(1, w - 1);
      lane.next = static_cast<uint32_t>(rng_.Next() % range);
      if (lane.next + w > size) lane.next = 0;
      // Drawn only when asked for, so that without it the stream of draws is unchanged.
      lane.mirrored = options_.augment.enabled && options_.augment.mirror > 0.0 &&
                      rng_.Uniform(0.0, 1.0) < options_.augment.mirror;
      continues = false;
    }
    batch.push_back(
        Load(static_cast<uint32_t>(lane.shot), lane.next, continues, lane.mirrored, load));
    batch.back().lane = index;
    lane.next += w - 1;  // the next window starts on this one's last frame
  }
  return batch;
}

nlohmann::json ShotSampler::SaveState() const {
  nlohmann::json lanes = nlohmann::json::array();
  for (const Lane& lane : lanes_) lanes.push_back({lane.shot, lane.next, lane.mirrored});
  // The generator state as text: JSON numbers are doubles in many readers.
  return {{"rng", std::to_string(rng_.state())},
          {"order", order_},
          {"order_position", order_position_},
          {"lanes", lanes},
          {"samples", samples_},
          {"epochs", epochs_},
          {"passes", passes_},
          {"shard", options_.shard},
          {"shards", options_.shards},
          {"window", options_.window}};
}

void ShotSampler::RestoreState(const nlohmann::json& state, const std::string& source) {
  try {
    const std::vector<uint32_t> order = state.at("order").get<std::vector<uint32_t>>();
    std::vector<uint32_t> sorted_old = order;
    std::sort(sorted_old.begin(), sorted_old.end());
    // One shard walks every shot in each pass; a shard of several, its share of them.
    const bool fits_shots =
        options_.shards == 1
            ? sorted_old == eligible_
            : std::includes(eligible_.begin(), eligible_.end(), sorted_old.begin(),
                            sorted_old.end()) &&
                  std::adjacent_find(sorted_old.begin(), sorted_old.end()) == sorted_old.end();
    const auto& lanes = state.at("lanes");
    if (!fits_shots || lanes.size() != lanes_.size() ||
        state.at("window").get<int>() != options_.window ||
        state.value("shards", 1) != options_.shards || state.value("shard", 0) != options_.shard) {
      throw InputError(source, 0,
                       "the sampler state does not fit this store, batch and --lanes (other "
                       "shots, lanes or window)");
    }
    order_ = order;
    order_position_ = state.at("order_position").get<size_t>();
    for (size_t i = 0; i < lanes_.size(); ++i) {
      lanes_[i].shot = lanes[i].at(0).get<int>();
      lanes_[i].next = lanes[i].at(1).get<uint32_t>();
      // States written before mirroring existed have two entries: nothing was mirrored.
      lanes_[i].mirrored = lanes[i].size() > 2 && lanes[i].at(2).get<bool>();
    }
    samples_ = state.at("samples").get<uint64_t>();
    epochs_ = state.at("epochs").get<uint64_t>();
    passes_ = state.value("passes", uint64_t{0});
    rng_.set_state(std::stoull(state.at("rng").get<std::string>()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, 0, std::string("malformed sampler state (") + e.what() + ")");
  } catch (const std::logic_error&) {
    throw InputError(source, 0, "malformed sampler generator state");
  }
}

}  // namespace idvo::dataset
