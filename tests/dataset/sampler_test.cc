#include "dataset/sampler.h"

#include "common/error.h"
#include "common/random.h"
#include "tests/test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace idvo::dataset {
namespace {

using testing::TempDir;

// A store whose every frame encodes (shot, index) in its pixels, so samples can be checked.
std::string MakeStore(const TempDir& dir, const std::vector<int>& shot_lengths, int window) {
  const std::string path = dir.File("store.h5");
  StoreWriter writer(path, 24, 40, window, 1);
  for (size_t s = 0; s < shot_lengths.size(); ++s) {
    ShotMeta meta;
    meta.kind = "kitti_raw";
    meta.date = "2011_09_26";
    meta.drive = "2011_09_26_drive_000" + std::to_string(s) + "_sync";
    meta.camera = 2;
    meta.intrinsics << 30, 0, 20, 0, 30, 12, 0, 0, 1;
    writer.BeginShot(meta);
    for (int k = 0; k < shot_lengths[s]; ++k) {
      cv::Mat frame(24, 40, CV_8UC3,
                    cv::Scalar(static_cast<double>(s * 10), static_cast<double>(k), 128));
      const Pose pose = MakePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, k));
      writer.AddFrame(frame, 0.1 * k, k, 1.0, &pose);
    }
    writer.EndShot();
  }
  writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  return path;
}

TEST(ShotSampler, NeverMixesShotsAndKeepsFrameOrder) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {12, 7, 30, 5}, 3));
  SamplerOptions options;
  options.batch = 3;
  options.augment.enabled = false;
  ShotSampler sampler(store, options);
  std::map<uint32_t, int> visits;
  for (int step = 0; step < 60; ++step) {
    for (const Sample& s : sampler.NextBatch()) {
      ASSERT_EQ(s.frames.size(), 3u);
      for (size_t i = 0; i < 3; ++i) {
        // Channel 0 is the shot, channel 1 the frame index: one shot, consecutive frames.
        EXPECT_EQ(s.frames[i].at<cv::Vec3b>(0, 0)[0], s.shot * 10);
        EXPECT_EQ(s.frames[i].at<cv::Vec3b>(5, 5)[1], s.start + i);
        EXPECT_NEAR(s.timestamps_s[i], 0.1 * (s.start + i), 1e-12);
        EXPECT_EQ(s.poses[i](2, 3), s.start + i);
      }
      EXPECT_TRUE(s.depths.empty());  // the store has no depth
      EXPECT_LE(s.start + 3, store.shots()[s.shot].size());
      ++visits[s.shot];
    }
  }
  EXPECT_EQ(visits.size(), 4u);  // every shot is drawn
  EXPECT_GE(sampler.epochs(), 1u);
}

TEST(ShotSampler, ConsecutiveWindowsOfALaneContinueTheShot) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {40, 40}, 5));
  SamplerOptions options;
  options.batch = 2;
  options.augment.enabled = false;
  ShotSampler sampler(store, options);
  std::vector<Sample> previous = sampler.NextBatch();
  int continued = 0;
  for (int step = 0; step < 30; ++step) {
    std::vector<Sample> batch = sampler.NextBatch();
    for (size_t lane = 0; lane < batch.size(); ++lane) {
      if (batch[lane].continues) {
        ++continued;
        EXPECT_EQ(batch[lane].shot, previous[lane].shot);
        EXPECT_EQ(batch[lane].start, previous[lane].start + 4);  // starts on the last frame
      } else {
        EXPECT_TRUE(batch[lane].start < 4 || batch[lane].shot != previous[lane].shot ||
                    previous[lane].start + 4 + 5 > 40);
      }
    }
    previous = std::move(batch);
  }
  EXPECT_GT(continued, 40);
}

// More lanes than the batch: every batch takes distinct lanes; each lane still walks its shot
// window after window; consecutive batches are not the same lanes moved on (what made a pose
// network learn only its output bias); and a lane's state can be saved and restored.
TEST(ShotSampler, SpreadLanesWalkTheirShotsAndDecorrelateBatches) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {60, 45, 50}, 5));
  SamplerOptions options;
  options.batch = 3;
  options.lanes = 12;
  options.augment.enabled = false;
  ShotSampler sampler(store, options);
  std::map<uint32_t, Sample> last;  // by lane
  int continued = 0, repeated_lanes = 0, started_late = 0;
  std::vector<uint32_t> previous_lanes;
  for (int step = 0; step < 80; ++step) {
    const std::vector<Sample> batch = sampler.NextBatch();
    ASSERT_EQ(batch.size(), 3u);
    std::vector<uint32_t> lanes;
    for (const Sample& s : batch) {
      ASSERT_LT(s.lane, 12u);
      EXPECT_EQ(std::count(lanes.begin(), lanes.end(), s.lane), 0) << "a lane twice in a batch";
      lanes.push_back(s.lane);
      for (size_t i = 0; i < 5; ++i) EXPECT_EQ(s.frames[i].at<cv::Vec3b>(5, 5)[1], s.start + i);
      const auto before = last.find(s.lane);
      if (s.continues) {
        ++continued;
        ASSERT_NE(before, last.end());
        EXPECT_EQ(s.shot, before->second.shot);
        EXPECT_EQ(s.start, before->second.start + 4);
      } else if (s.start >= 4) {
        ++started_late;  // a newly drawn shot starts anywhere in it
      }
      last[s.lane] = s;
    }
    for (uint32_t lane : lanes)
      repeated_lanes += std::count(previous_lanes.begin(), previous_lanes.end(), lane);
    previous_lanes = lanes;
  }
  EXPECT_GT(continued, 150);
  EXPECT_GT(started_late, 3);
  // Uniformly drawn: 3 of 12 lanes again each step would be 0.75 per step; the old sampler 3 (240).
  EXPECT_LT(repeated_lanes, 120);

  ShotSampler resumed(store, options);
  resumed.RestoreState(sampler.SaveState(), "state.json");
  for (int step = 0; step < 5; ++step) {
    const auto x = sampler.NextBatch(), y = resumed.NextBatch();
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].lane, y[i].lane);
      EXPECT_EQ(x[i].shot, y[i].shot);
      EXPECT_EQ(x[i].start, y[i].start);
    }
  }
  SamplerOptions fewer = options;
  fewer.lanes = 6;
  ShotSampler other(store, fewer);
  EXPECT_THROW(other.RestoreState(sampler.SaveState(), "state.json"), InputError);
  fewer.lanes = 2;  // fewer lanes than the batch
  EXPECT_THROW(ShotSampler(store, fewer), InputError);
}

TEST(ShotSampler, SameSeedSameSamples) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {20, 15, 9}, 3));
  SamplerOptions options;
  options.seed = 7;
  ShotSampler a(store, options), b(store, options);
  options.seed = 8;
  ShotSampler c(store, options);
  bool differs = false;
  for (int step = 0; step < 10; ++step) {
    const auto x = a.NextBatch(), y = b.NextBatch(), z = c.NextBatch();
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].shot, y[i].shot);
      EXPECT_EQ(x[i].start, y[i].start);
      EXPECT_EQ(x[i].intrinsics, y[i].intrinsics);
      EXPECT_EQ(cv::norm(x[i].frames[1], y[i].frames[1], cv::NORM_INF), 0.0);
      differs = differs || x[i].shot != z[i].shot || x[i].start != z[i].start ||
                x[i].intrinsics != z[i].intrinsics;
    }
  }
  EXPECT_TRUE(differs);
}

// Data-parallel shards: within each pass over the shots, the shards walk disjoint shares of
// them (every shot in exactly one shard), and each shard repeats itself from the same seed.
TEST(ShotSampler, ShardsWalkDisjointSharesOfEveryPass) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {9, 7, 9, 6, 8, 9, 7}, 3));
  SamplerOptions options;
  options.seed = 5;
  options.batch = 1;
  options.lanes = 1;  // one lane: the shard's shots follow its order one after the other
  options.augment.enabled = false;
  options.shards = 3;
  // The shots each shard walks in its first passes, from the shot a lane takes up.
  std::vector<std::vector<uint32_t>> walked(3);
  for (int shard = 0; shard < 3; ++shard) {
    options.shard = shard;
    ShotSampler sampler(store, options);
    int previous = -1;
    for (int step = 0; step < 60; ++step) {
      const Sample s = sampler.NextBatch().at(0);
      if (!s.continues || static_cast<int>(s.shot) != previous) walked[shard].push_back(s.shot);
      previous = static_cast<int>(s.shot);
    }
  }
  // Pass k of shard s takes shots k*7+s, k*7+s+3, ... of the common permutations: the first
  // pass of every shard together is each of the 7 shots exactly once (shard 0 has 3 of them).
  std::vector<uint32_t> first_pass;
  for (int shard = 0; shard < 3; ++shard) {
    const size_t share = shard == 0 ? 3 : 2;
    ASSERT_GE(walked[shard].size(), share) << shard;
    first_pass.insert(first_pass.end(), walked[shard].begin(), walked[shard].begin() + share);
  }
  std::sort(first_pass.begin(), first_pass.end());
  EXPECT_EQ(first_pass, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6}));
  // Too many shards for the shots is refused with the reason.
  options.shards = 8;
  options.shard = 0;
  try {
    ShotSampler too_many(store, options);
    ADD_FAILURE() << "8 shards over 7 shots were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fewer than the sampler's 8 shards"), std::string::npos)
        << e.what();
  }
}

// A shard drawn without reading moves exactly as one that reads (what a worker does for the
// others' shards), and its saved state restores.
TEST(ShotSampler, DrawingWithoutReadingKeepsTheSameSequence) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {20, 15, 9, 12}, 3));
  SamplerOptions options;
  options.seed = 11;
  options.batch = 2;
  options.lanes = 6;
  options.shards = 2;
  options.shard = 1;
  ShotSampler reading(store, options), drawing(store, options);
  for (int step = 0; step < 25; ++step) {
    const auto a = reading.NextBatch(true), b = drawing.NextBatch(false);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].shot, b[i].shot);
      EXPECT_EQ(a[i].start, b[i].start);
      EXPECT_EQ(a[i].lane, b[i].lane);
      EXPECT_EQ(a[i].continues, b[i].continues);
      EXPECT_EQ(a[i].frames.size(), 3u);
      EXPECT_TRUE(b[i].frames.empty());
    }
  }
  EXPECT_EQ(reading.SaveState().dump(), drawing.SaveState().dump());
  ShotSampler restored(store, options);
  restored.RestoreState(drawing.SaveState(), "state");
  const auto x = restored.NextBatch(), y = reading.NextBatch();
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].shot, y[i].shot);
    EXPECT_EQ(x[i].start, y[i].start);
    EXPECT_EQ(cv::norm(x[i].frames[2], y[i].frames[2], cv::NORM_INF), 0.0);
  }
  // Another shard's state does not fit.
  options.shard = 0;
  ShotSampler other(store, options);
  EXPECT_THROW(other.RestoreState(drawing.SaveState(), "state"), InputError);
}

TEST(ScaleAndCrop, IntrinsicsFollowTheImage) {
  // A single bright pixel at (u, v) in a K-projected image moves where K' says.
  cv::Mat image = cv::Mat::zeros(64, 96, CV_8UC3);
  image.at<cv::Vec3b>(30, 50) = cv::Vec3b(255, 255, 255);
  Eigen::Matrix3d k;
  k << 80, 0, 48, 0, 80, 32, 0, 0, 1;
  const Eigen::Vector3d point =
      k.inverse() * Eigen::Vector3d(50, 30, 1);  // the ray through the pixel
  Eigen::Matrix3d scaled = k;
  const cv::Mat out = ScaleAndCrop(image, 1.5, cv::Point(10, 7), cv::Size(96, 64), &scaled);
  const Eigen::Vector3d projected = scaled * point;
  cv::Point brightest;
  cv::Mat gray;
  cv::extractChannel(out, gray, 0);
  cv::minMaxLoc(gray, nullptr, nullptr, nullptr, &brightest);
  EXPECT_NEAR(projected.x() / projected.z(), brightest.x, 1.0);
  EXPECT_NEAR(projected.y() / projected.z(), brightest.y, 1.0);
  EXPECT_NEAR(scaled(0, 0), 120.0, 1e-9);
  EXPECT_NEAR(scaled(0, 2), 48 * 1.5 - 10, 1e-9);
}

// Frames and depth maps that both encode their pixel's coordinates: channel 0 = 6 u, channel 1
// = 10 v; depth = 1 + u + 100 v + 10000 k (k the frame), so alignment can be read back.
constexpr int kH = 24, kW = 40;
cv::Mat CoordinateFrame() {
  cv::Mat frame(kH, kW, CV_8UC3);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) frame.at<cv::Vec3b>(v, u) = cv::Vec3b(6 * u, 10 * v, 128);
  }
  return frame;
}
cv::Mat CoordinateDepth(int k) {
  cv::Mat depth(kH, kW, CV_32F);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) depth.at<float>(v, u) = 1.0f + u + 100.0f * v + 10000.0f * k;
  }
  return depth;
}

// The image (bilinear) and the depth (nearest) of one pixel name source points at most half a
// pixel apart (plus the image's 8-bit rounding).
void ExpectAligned(const cv::Mat& frame, const cv::Mat& depth, int k) {
  for (int v = 0; v < frame.rows; ++v) {
    for (int u = 0; u < frame.cols; ++u) {
      const cv::Vec3b c = frame.at<cv::Vec3b>(v, u);
      const int d = static_cast<int>(depth.at<float>(v, u)) - 1;
      ASSERT_EQ(d / 10000, k);
      EXPECT_NEAR(c[0] / 6.0, d % 100, 0.65) << u << "," << v;
      EXPECT_NEAR(c[1] / 10.0, (d % 10000) / 100, 0.65) << u << "," << v;
    }
  }
}

TEST(ScaleAndCropDepth, StaysAlignedWithTheImage) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const double scale = rng.Uniform(1.0, 1.3);
    const int extra_x = static_cast<int>(std::lround(kW * scale)) - kW,
              extra_y = static_cast<int>(std::lround(kH * scale)) - kH;
    const cv::Point offset(static_cast<int>(rng.Next() % static_cast<uint64_t>(extra_x + 1)),
                           static_cast<int>(rng.Next() % static_cast<uint64_t>(extra_y + 1)));
    Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
    const cv::Mat frame = ScaleAndCrop(CoordinateFrame(), scale, offset, cv::Size(kW, kH), &k);
    const cv::Mat depth = ScaleAndCropDepth(CoordinateDepth(0), scale, offset, cv::Size(kW, kH));
    ASSERT_EQ(depth.size(), frame.size());
    ExpectAligned(frame, depth, 0);
  }
}

TEST(ShotSampler, AugmentedDepthStaysAlignedWithTheFrames) {
  TempDir dir;
  const std::string path = dir.File("depth.h5");
  {
    StoreWriter writer(path, kH, kW, 3, 1);
    ShotMeta meta;
    meta.kind = "kitti_raw";
    meta.date = "2011_09_26";
    meta.drive = "2011_09_26_drive_0001_sync";
    meta.intrinsics << 30, 0, 20, 0, 30, 12, 0, 0, 1;
    meta.depth_source = kDepthSynthDense;
    writer.BeginShot(meta);
    for (int k = 0; k < 20; ++k)
      writer.AddFrame(CoordinateFrame(), 0.1 * k, k, 1.0, nullptr, CoordinateDepth(k));
    writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  }
  const SnippetStore store(path);
  SamplerOptions options;
  options.batch = 2;
  options.augment.max_scale = 1.3;
  options.augment.brightness = 0;  // colour changes would hide the coordinates of the frames
  options.augment.contrast = 0;
  ShotSampler sampler(store, options);
  bool scaled = false;
  for (int step = 0; step < 10; ++step) {
    for (const Sample& s : sampler.NextBatch()) {
      ASSERT_EQ(s.depths.size(), 3u);
      for (size_t i = 0; i < 3; ++i) {
        ASSERT_EQ(s.depths[i].type(), CV_32F);
        ExpectAligned(s.frames[i], s.depths[i], static_cast<int>(s.start + i));
      }
      scaled = scaled || s.intrinsics(0, 0) > 30.5;
    }
  }
  EXPECT_TRUE(scaled);
  options.augment.enabled = false;  // without augmentation: the stored maps, exactly
  ShotSampler plain(store, options);
  const Sample s = plain.NextBatch()[0];
  EXPECT_EQ(cv::norm(s.depths[1], CoordinateDepth(static_cast<int>(s.start) + 1), cv::NORM_INF),
            0.0);
}

// A pose that turns and moves sideways, so that mirroring it changes it.
Pose TurningPose(int k) {
  return MakePose(Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                      Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                  Eigen::Vector3d(0.3 * k, 0.05 * k, k));
}

std::string MakeCoordinateStore(const TempDir& dir, int shots, int frames) {
  const std::string path = dir.File("coordinates.h5");
  StoreWriter writer(path, kH, kW, 3, 1);
  for (int shot = 0; shot < shots; ++shot) {
    ShotMeta meta;
    meta.kind = "kitti_raw";
    meta.date = "2011_09_26";
    meta.drive = "2011_09_26_drive_000" + std::to_string(shot) + "_sync";
    meta.intrinsics << 30, 0, 17, 0, 30, 12, 0, 0, 1;
    meta.depth_source = kDepthSynthDense;
    writer.BeginShot(meta);
    for (int k = 0; k < frames; ++k) {
      const Pose pose = TurningPose(k);
      writer.AddFrame(CoordinateFrame(), 0.1 * k, k, 1.0, &pose, CoordinateDepth(k));
    }
    writer.EndShot();
  }
  writer.Finish(nlohmann::json::object(), nlohmann::json::array());
  return path;
}

TEST(ShotSampler, MirroredWalksFlipFramesDepthIntrinsicsAndPosesTogether) {
  TempDir dir;
  const SnippetStore store(MakeCoordinateStore(dir, 1, 20));
  SamplerOptions options;
  options.batch = 2;
  options.augment.max_scale = 1.3;
  options.augment.brightness = 0;  // colour changes would hide the coordinates of the frames
  options.augment.contrast = 0;
  options.augment.mirror = 1.0;
  ShotSampler sampler(store, options);
  for (int step = 0; step < 8; ++step) {
    for (const Sample& s : sampler.NextBatch()) {
      ASSERT_TRUE(s.mirrored);
      ASSERT_EQ(s.frames.size(), 3u);
      const Eigen::Matrix3d& k = s.intrinsics;
      for (size_t i = 0; i < 3; ++i) {
        // Image and depth flipped together, and every pixel's ray is the stored pixel's ray
        // with x negated: (u - cx') / fx' = -(u_stored - 17) / 30 (u_stored read from the frame,
        // bilinear and 8-bit: within 0.65 px).
        ExpectAligned(s.frames[i], s.depths[i], static_cast<int>(s.start + i));
        for (int u = 0; u < kW; ++u) {
          const double stored_u = s.frames[i].at<cv::Vec3b>(5, u)[0] / 6.0;
          EXPECT_NEAR((u - k(0, 2)) / k(0, 0), -(stored_u - 17.0) / 30.0, 0.65 / 30.0) << u;
        }
        const Pose expected = MirrorPose(TurningPose(static_cast<int>(s.start + i)));
        EXPECT_TRUE(s.poses[i].isApprox(expected, 1e-12));
      }
    }
  }
  // M T M: x negated on both sides, so the rotation's x row and column (not the diagonal)
  // and tx change sign, and mirroring twice is the identity.
  const Pose p = TurningPose(3), m = MirrorPose(p);
  EXPECT_DOUBLE_EQ(m(0, 3), -p(0, 3));
  EXPECT_DOUBLE_EQ(m(1, 3), p(1, 3));
  EXPECT_DOUBLE_EQ(m(0, 0), p(0, 0));
  EXPECT_DOUBLE_EQ(m(0, 2), -p(0, 2));
  EXPECT_DOUBLE_EQ(m(2, 0), -p(2, 0));
  EXPECT_DOUBLE_EQ(m(1, 2), p(1, 2));
  EXPECT_TRUE(MirrorPose(m).isApprox(p, 0.0));
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(0, 0) = -1;
  EXPECT_TRUE(m.isApprox(flip * p * flip, 1e-15));
}

TEST(ShotSampler, AMirrorIsDrawnPerWalkAndSurvivesAResume) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {20, 15, 9, 12, 30}, 3));
  SamplerOptions options;
  options.seed = 5;
  options.batch = 2;
  options.lanes = 6;
  options.augment.mirror = 0.5;
  ShotSampler sampler(store, options);
  std::map<uint32_t, bool> lane_mirrored;
  int walks = 0, mirrored_walks = 0;
  for (int step = 0; step < 300; ++step) {
    for (const Sample& s : sampler.NextBatch()) {
      if (s.continues) {
        EXPECT_EQ(s.mirrored, lane_mirrored.at(s.lane));  // a walk keeps its world
      } else {
        ++walks;
        mirrored_walks += s.mirrored ? 1 : 0;
      }
      lane_mirrored[s.lane] = s.mirrored;
    }
  }
  EXPECT_GT(walks, 50);
  EXPECT_GT(mirrored_walks, walks / 4);  // about half of them
  EXPECT_LT(mirrored_walks, 3 * walks / 4);
  // The mirror of every lane is part of the state: a restored sampler goes on identically.
  ShotSampler restored(store, options);
  restored.RestoreState(sampler.SaveState(), "state");
  for (int step = 0; step < 20; ++step) {
    const auto x = restored.NextBatch(), y = sampler.NextBatch();
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].mirrored, y[i].mirrored);
      EXPECT_EQ(cv::norm(x[i].frames[1], y[i].frames[1], cv::NORM_INF), 0.0);
    }
  }
  // A state written before the mirror existed ([shot, next] per lane) reads as unmirrored.
  nlohmann::json old = sampler.SaveState();
  for (auto& lane : old["lanes"]) lane.erase(2);
  ShotSampler from_old(store, options);
  from_old.RestoreState(old, "state");
  for (const Sample& s : from_old.NextBatch())
    if (s.continues) EXPECT_FALSE(s.mirrored);
  // Without the option nothing is mirrored, and without augmentation neither.
  options.augment.mirror = 0.0;
  ShotSampler plain(store, options);
  options.augment.mirror = 1.0;
  options.augment.enabled = false;
  ShotSampler unaugmented(store, options);
  for (int step = 0; step < 30; ++step) {
    for (const Sample& s : plain.NextBatch()) EXPECT_FALSE(s.mirrored);
    for (const Sample& s : unaugmented.NextBatch()) EXPECT_FALSE(s.mirrored);
  }
}

TEST(ShotSampler, AugmentationIsConsistentAcrossAWindow) {
  TempDir dir;
  const SnippetStore store(MakeStore(dir, {30}, 3));
  SamplerOptions options;
  options.batch = 1;
  ShotSampler sampler(store, options);
  bool changed = false;
  for (int step = 0; step < 8; ++step) {
    const Sample s = sampler.NextBatch()[0];
    // Channel 2 was 128 everywhere: one brightness/contrast change for the whole window.
    const int c0 = s.frames[0].at<cv::Vec3b>(10, 10)[2];
    for (const cv::Mat& f : s.frames) EXPECT_EQ(f.at<cv::Vec3b>(10, 10)[2], c0);
    changed = changed || c0 != 128 || s.intrinsics(0, 0) != 30.0;
    EXPECT_GE(s.intrinsics(0, 0), 30.0);
    EXPECT_LE(s.intrinsics(0, 0), 30.0 * 1.16);
  }
  EXPECT_TRUE(changed);
}

}  // namespace
}  // namespace idvo::dataset
