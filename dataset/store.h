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
//       depth              float32 [N, H, W] when the drive has ground-truth depth: metres along
//                          the optical axis at the stored size, 0 = no depth; one shuffled,
//                          deflate-compressed chunk per frame; attr source ("synth_dense": the
//                          drive's proj_depth/groundtruth PNGs | "velodyne": its projected scans)
//   /snippets              int64 [M, 2]: (shot index, first frame) of every window of `window`
//                          consecutive frames, in shot order; attr window
inline constexpr int kStoreFormatVersion = 1;
inline constexpr const char* kStoreFormat = "idvo.snippet_store";
// The `source` attribute of a shot's depth dataset. The dataset is optional, so the layout stays
// version 1: readers of the first layout (the trainer, h5py scripts) ignore it; only an older
// idvo's ValidateStore, whose schema lists a shot's datasets, rejects a store that has it.
IDVO_ENUM(DepthSource, (kSynthDense, "synth_dense"), (kVelodyne, "velodyne"));
inline const std::string kDepthSynthDense = EnumName(DepthSource::kSynthDense);
inline const std::string kDepthVelodyne = EnumName(DepthSource::kVelodyne);

struct ShotMeta {
  std::string kind;   // an ingest::ShotKind's name: "kitti_raw" | "kitti_odometry"
  std::string date;   // raw only
  std::string drive;  // raw drive name, or the odometry sequence
  int camera = 2;
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();
  std::string depth_source;  // "" (no depth), kDepthSynthDense or kDepthVelodyne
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
  // `rgb` is CV_8UC3 in RGB order at the store's size. `depth` is CV_32F, metres at the store's
  // size, 0 = none: given for every frame of a shot whose meta.depth_source is set, and for no
  // frame of any other shot (asserted).
  void AddFrame(const cv::Mat& rgb, double timestamp_s, int64_t frame_id, double flow_px,
                const Pose* world_from_cam, const cv::Mat& depth = cv::Mat());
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
// `path` may also be a folder: its .h5 stores (in name order, each from idvo prepare, with the
// same frame size, window and crop) are read as one store, their shots one after the other
// (idvo prepare run per drive on many machines, trained on together).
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
  // Whether shot `shot` holds ground-truth depth (its meta.depth_source names the source).
  bool has_depth(size_t shot) const;
  // The depth of frame `index` of shot `shot`: CV_32F, metres, 0 = none. Throws InputError when
  // out of range or when the shot has no depth.
  cv::Mat ReadDepth(size_t shot, size_t index) const;

 private:
  struct Impl;
  void AddFile(const std::string& path);
  std::unique_ptr<Impl> impl_;
};

// A depth map (CV_32F, metres, 0 = none) at another size without inventing values: an output
// pixel takes the smallest valid depth among the source pixels whose centres fall inside it (the
// nearest surface; a sparse scan keeps its points), or, where it covers no centre (enlarging),
// the depth of the source pixel under its centre. Never averages depths, nor zeros into them.
cv::Mat ResizeDepth(const cv::Mat& depth, const cv::Size& size);

// A JSON description of any HDF5 file (groups, datasets with dtype, shape, chunks and
// filters, attributes with values), the document schemas/snippet_store.schema.json checks.
nlohmann::json DescribeHdf5(const std::string& path);

// Every problem with a store: schema violations of its description, and what a schema cannot
// say (N equal across a shot's datasets, depth at the frames' size, the snippet index pointing
// inside shots, counts in the attributes). Empty when valid.
std::vector<std::string> ValidateStore(const std::string& path);
// Decodes every frame and depth map of `store` (a corrupted chunk, a failed filter): one
// message per shot that has an unreadable one, empty when all decode. Reads the whole file.
std::vector<std::string> CheckStoreData(const SnippetStore& store);

}  // namespace idvo::dataset
