#pragma once

#include "common/geometry.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace idvo::dataset {

// The training store (HDF5), layout version 1, described for validation by
// schemas/snippet_store.schema.json and readable with h5py alone:
//
//   /                      attrs format="idvo.snippet_store", format_version=1, tool_version,
//                                options (JSON text of every prepare option), height, width,
//                                channels=3, color_order="RGB", window, shot_count,
//                                frame_count, snippet_count, drives (JSON list of sources)
//   /shots/<NNNNNN>/       attrs kind ("kitti_raw" | "kitti_odometry"), date, drive, camera,
//                                frame_count
//       frames             uint8 [N, H, W, 3], RGB, one deflate-compressed chunk per frame
//       intrinsics         float64 [3, 3], K at the stored size
//       timestamps_s       float64 [N], seconds from the drive's first frame
//       frame_ids          int64 [N], the frames' numbers in their drive or sequence
//       flow_px            float64 [N], median optical flow against the previous input frame
//                          (at the stored size; NaN for a drive's first frame)
//       poses              float64 [N, 4, 4] when ground truth is known: world_from_cam, the
//                          world being the camera at the drive's first frame
//   /snippets              int64 [M, 2]: (shot index, first frame) of every window of `window`
//                          consecutive frames, in shot order; attr window
inline constexpr int kStoreFormatVersion = 1;
inline constexpr const char* kStoreFormat = "idvo.snippet_store";

struct ShotMeta {
  std::string kind;   // "kitti_raw" | "kitti_odometry"
  std::string date;   // raw only
  std::string drive;  // raw drive name, or the odometry sequence
  int camera = 2;
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();
};

// Writes a store frame by frame, shot by shot. Shots shorter than `window` frames are dropped
// (they hold no snippet); frames are buffered only until a shot reaches `window`, so memory
// stays at a few frames whatever the dataset size. Not thread-safe (HDF5 is not).
class StoreWriter {
 public:
  StoreWriter(const std::string& path, int height, int width, int window, int deflate_level);
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  void BeginShot(const ShotMeta& meta);
  // `rgb` is CV_8UC3 in RGB order at the store's size.
  void AddFrame(const cv::Mat& rgb, double timestamp_s, int64_t frame_id, double flow_px,
                const Pose* world_from_cam);
  // Returns false when the shot was too short and dropped.
  bool EndShot();
  // Writes the snippet index and the file attributes, and closes the file.
  void Finish(const nlohmann::json& options, const nlohmann::json& drives);

  size_t shots_written() const;
  size_t frames_written() const;
  size_t snippets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ShotInfo {
  std::string name;  // the group, "000012"
  ShotMeta meta;
  std::vector<double> timestamps_s;
  std::vector<int64_t> frame_ids;
  std::vector<double> flow_px;
  std::vector<Pose> poses;  // empty without ground truth
  size_t size() const { return frame_ids.size(); }
};

// Reads a store (validating its format and version). Frame reads are serialised internally,
// so one store can serve several loader threads.
class SnippetStore {
 public:
  explicit SnippetStore(const std::string& path);
  ~SnippetStore();
  SnippetStore(SnippetStore&&) noexcept;
  SnippetStore& operator=(SnippetStore&&) noexcept;

  const std::string& path() const;
  int height() const;
  int width() const;
  int window() const;
  const std::vector<ShotInfo>& shots() const;
  // (shot index, first frame) of every window, in shot order.
  const std::vector<std::pair<uint32_t, uint32_t>>& snippets() const;
  const nlohmann::json& options() const;
  const std::string& tool_version() const;
  // Frame `index` of shot `shot`, CV_8UC3 RGB.
  cv::Mat ReadFrame(size_t shot, size_t index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A JSON description of any HDF5 file (groups, datasets with dtype, shape, chunks and
// filters, attributes with values), the document schemas/snippet_store.schema.json checks.
nlohmann::json DescribeHdf5(const std::string& path);

// Every problem with a store: schema violations of its description, and what a schema cannot
// say (N equal across a shot's datasets, the snippet index pointing inside shots, counts in
// the attributes). Empty when valid.
std::vector<std::string> ValidateStore(const std::string& path);

}  // namespace idvo::dataset
