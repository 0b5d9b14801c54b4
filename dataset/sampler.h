#pragma once

#include "common/fields.h"
#include "common/geometry.h"
#include "common/random.h"
#include "dataset/store.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace idvo::dataset {

struct AugmentOptions {
  bool enabled = true;
  double max_scale = 1.15;   // zoom in by up to this factor, then crop back to the store's size
  double brightness = 0.15;  // +- fraction of the full range added to every pixel
  double contrast = 0.15;    // +- fraction of contrast around mid-grey
  // The share of shot walks seen in a mirror (flipped left-right, the principal point's
  // column mirrored, the true poses as M T M with M = diag(-1, 1, 1)): a road scene in a
  // mirror is a valid drive whose motion has tx, yaw and roll negated, so the self-supervised
  // losses need no label and left and right turns are seen equally (monodepth2's flip, applied
  // to whole walks so that a lane's carried LSTM state stays in one world). Drawn per lane
  // when it starts a shot; 0 draws nothing, so the sample stream is the unmirrored one.
  double mirror = 0.0;

  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(AugmentOptions, enabled).NoFlag());
    v(IDVO_FIELD(AugmentOptions, max_scale).NoFlag().Range(1.0, 2.0));
    v(IDVO_FIELD(AugmentOptions, brightness).NoFlag().Range(0.0, 1.0));
    v(IDVO_FIELD(AugmentOptions, contrast).NoFlag().Range(0.0, 1.0));
    v(IDVO_FIELD(AugmentOptions, mirror).NoFlag().Range(0.0, 1.0));
  }
};

struct SamplerOptions {
  int batch = 4;  // windows per batch
  // Lanes walking their shots (0: one per batch slot). With more lanes than the batch, each
  // batch takes `batch` distinct lanes at random and advances only those, and a newly drawn
  // shot starts at a random step anywhere in it: consecutive batches then come from other
  // shots and places instead of the same lanes 4 frames on, while every lane still walks its
  // shot in order (its LSTM state carried by the trainer). With one lane per slot, a pose
  // network saw the same few shots batch after batch, tracked their mean motion with its
  // output bias and learnt nothing that depends on the image, even trained on the true
  // motion (bench/loss_landscape learn --target truth: yaw correlation 0.89 after 400
  // iterations with 32 lanes, -0.01 after 1000 with one lane per slot).
  int lanes = 0;
  int window = 0;     // frames per sample; 0 = the store's window
  uint64_t seed = 1;  // same seed, same sequence of samples and augmentations
  AugmentOptions augment;
  std::vector<uint32_t> shots;  // draw only from these shots (empty: every shot)
  // Data-parallel training: the sampler of shard `shard` out of `shards` walks, in its k-th
  // pass over the shots, only its share of the k-th permutation of all of them (one permutation
  // per pass, the same in every shard, from the seed): within a pass the shards' windows are
  // disjoint. Each shard has its own generator, from (seed, shard). With one shard the sampler
  // is the single-process one, draw for draw.
  int shard = 0;
  int shards = 1;
};

// One training window: `window` consecutive frames of one shot, augmented consistently
// (one scale, crop and colour change for the whole window, intrinsics updated; the depth maps
// take the same scale and crop, nearest surface, and no colour change).
struct Sample {
  uint32_t shot = 0;
  uint32_t start = 0;           // first frame within the shot
  uint32_t lane = 0;            // the lane that drew it (the trainer's LSTM state row)
  bool continues = false;       // this lane's previous sample was the window just before, in the
                                // same shot (an LSTM may carry its state over)
  bool mirrored = false;        // seen in a mirror (AugmentOptions::mirror): frames, depth,
                                // intrinsics and poses are the mirrored drive's
  std::vector<cv::Mat> frames;  // CV_8UC3 RGB at the store's size
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();
  std::vector<double> timestamps_s;
  std::vector<Pose> poses;  // when the store has ground truth
  // CV_32F, metres at the frames' size, 0 = none, one per frame when the shot has depth
  // (SnippetStore::has_depth); empty otherwise.
  std::vector<cv::Mat> depths;
};

// Shot-level random selection (the paper's answer to file-level shuffling): shots are drawn
// in a seeded random order, each lane walks its shot in order, window after window (each
// starting on the previous window's last frame, so pose chains continue), from a random
// offset; when a shot is used up the lane draws the next one. Frames never mix shots.
class ShotSampler {
 public:
  ShotSampler(const SnippetStore& store, const SamplerOptions& options);
  // With `load` false the batch is drawn (the generator and lanes move exactly as when
  // loading) but no frame is read: `frames`, `depths` stay empty and the intrinsics are the
  // shot's, not augmented (a worker follows the
  // shards of the others this way, so that any worker knows every shard's state).
  std::vector<Sample> NextBatch(bool load = true);
  // Samples drawn so far, and completed passes over all shots.
  uint64_t samples() const { return samples_; }
  uint64_t epochs() const { return epochs_; }
  // Everything that decides the next batches (generator, shot order, lanes), so a resumed
  // run draws exactly what the interrupted one would have drawn. Restore() checks that the
  // state fits this store and options and throws InputError naming `source` otherwise.
  nlohmann::json SaveState() const;
  void RestoreState(const nlohmann::json& state, const std::string& source);

 private:
  struct Lane {
    int shot = -1;
    uint32_t next = 0;
    bool mirrored = false;  // this walk of the shot is seen in a mirror
  };
  uint32_t DrawShot();
  Sample Load(uint32_t shot, uint32_t start, bool continues, bool mirrored, bool read);

  const SnippetStore& store_;
  SamplerOptions options_;
  Rng rng_;
  std::vector<uint32_t> eligible_;  // every shot long enough, in store order
  std::vector<uint32_t> order_;     // this pass's order (with shards: this shard's share)
  size_t order_position_ = 0;
  uint64_t passes_ = 0;  // permutations drawn (with shards: the next pass's permutation)
  std::vector<Lane> lanes_;
  uint64_t samples_ = 0;
  uint64_t epochs_ = 0;
};

// Scales `rgb` by `scale`, crops `size` at `offset` and updates K the same way (used by the
// sampler; exposed for tests).
cv::Mat ScaleAndCrop(const cv::Mat& rgb, double scale, const cv::Point& offset,
                     const cv::Size& size, Eigen::Matrix3d* intrinsics);
// A camera pose (cam -> world) of the drive seen in a mirror, M T M with M = diag(-1, 1, 1)
// (AugmentOptions::mirror): x negated in the camera and in the world.
Pose MirrorPose(const Pose& pose);

// The same scale and crop for a depth map (CV_32F, 0 = none), resized by ResizeDepth so that no
// depth is interpolated; the result stays aligned with ScaleAndCrop's image.
cv::Mat ScaleAndCropDepth(const cv::Mat& depth, double scale, const cv::Point& offset,
                          const cv::Size& size);

}  // namespace idvo::dataset
