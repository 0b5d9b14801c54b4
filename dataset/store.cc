#include "dataset/store.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "common/text_parse.h"
#include "common/version.h"
#include "h5/h5.h"
#include "schemas/schemas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>

namespace idvo::dataset {
namespace h5 = idvo::h5;
namespace {

std::string ShotName(size_t index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%06zu", index);
  return buffer;
}

std::vector<double> PoseValues(const std::vector<Pose>& poses) {
  std::vector<double> values;
  values.reserve(poses.size() * 16);
  for (const Pose& p : poses) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) values.push_back(p(r, c));
    }
  }
  return values;
}

std::vector<double> MatrixValues(const Eigen::Matrix3d& m) {
  std::vector<double> values;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) values.push_back(m(r, c));
  }
  return values;
}

// Serialises HDF5 use within the process. Debian's libhdf5 is the thread-safe build (its
// settings say "Threadsafety: yes") and serialises every call itself; the lock costs little here
// and is what a build without thread safety needs.
std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

// An extendible float32 depth stack [N, H, W], one chunk per frame, byte-shuffled then
// deflate-compressed (shuffling groups the floats' exponent bytes: about half the size of
// deflate alone on dense maps), with its source attribute. h5::FrameStack holds uint8 only.
class DepthStack {
 public:
  DepthStack(hid_t parent, int height, int width, int deflate_level, const std::string& source,
             const std::string& file)
      : height_(height), width_(width), file_(file) {
    const hsize_t dims[3] = {0, static_cast<hsize_t>(height), static_cast<hsize_t>(width)};
    const hsize_t max_dims[3] = {H5S_UNLIMITED, dims[1], dims[2]};
    const hsize_t chunk[3] = {1, dims[1], dims[2]};
    h5::Handle space(H5Screate_simple(3, dims, max_dims), H5Sclose);
    h5::Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(properties.get(), 3, chunk);
    if (deflate_level > 0) {
      H5Pset_shuffle(properties.get());
      H5Pset_deflate(properties.get(), static_cast<unsigned>(deflate_level));
    }
    dataset_ = h5::Handle(H5Dcreate2(parent, "depth", H5T_IEEE_F32LE, space.get(), H5P_DEFAULT,
                                     properties.get(), H5P_DEFAULT),
                          H5Dclose);
    if (!dataset_) throw InputError(file, 0, "HDF5: cannot create dataset depth");
    h5::WriteString(dataset_.get(), "source", source, file);
  }
  void Append(const cv::Mat& depth) {
    const hsize_t dims[3] = {count_ + 1, static_cast<hsize_t>(height_),
                             static_cast<hsize_t>(width_)};
    if (H5Dset_extent(dataset_.get(), dims) < 0)
      throw InputError(file_, 0, "HDF5: cannot extend dataset depth");
    h5::Handle space(H5Dget_space(dataset_.get()), H5Sclose);
    const hsize_t start[3] = {count_, 0, 0};
    const hsize_t count[3] = {1, dims[1], dims[2]};
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    h5::Handle memory(H5Screate_simple(3, count, nullptr), H5Sclose);
    if (H5Dwrite(dataset_.get(), H5T_NATIVE_FLOAT, memory.get(), space.get(), H5P_DEFAULT,
                 depth.ptr<float>()) < 0)
      throw InputError(file_, 0, "HDF5: cannot write a depth map");
    ++count_;
  }

 private:
  h5::Handle dataset_;
  hsize_t count_ = 0;
  int height_, width_;
  std::string file_;
};

// Reads depth map `index` of a shot group's depth stack into `depth` (CV_32F, H x W).
void ReadDepthMap(hid_t group, hsize_t index, cv::Mat* depth, const std::string& file) {
  h5::Handle dataset(H5Dopen2(group, "depth", H5P_DEFAULT), H5Dclose);
  if (!dataset) throw InputError(file, 0, "HDF5: cannot open dataset depth");
  h5::Handle space(H5Dget_space(dataset.get()), H5Sclose);
  hsize_t dims[3] = {0, 0, 0};
  if (H5Sget_simple_extent_ndims(space.get()) != 3)
    throw InputError(file, 0, "depth is not [N, H, W]");
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (index >= dims[0] || dims[1] != static_cast<hsize_t>(depth->rows) ||
      dims[2] != static_cast<hsize_t>(depth->cols))
    throw InputError(file, 0,
                     "depth: map " + std::to_string(index) + " is out of range or of another size");
  const hsize_t start[3] = {index, 0, 0};
  const hsize_t count[3] = {1, dims[1], dims[2]};
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  h5::Handle memory(H5Screate_simple(3, count, nullptr), H5Sclose);
  if (H5Dread(dataset.get(), H5T_NATIVE_FLOAT, memory.get(), space.get(), H5P_DEFAULT,
              depth->ptr<float>()) < 0)
    throw InputError(file, 0, "HDF5: cannot read a depth map");
}

}  // namespace

// ------------------------------------------------------------------ writer

struct StoreWriter::Impl {
  std::string path;
  int height = 0, width = 0, window = 3, deflate = 4;
  h5::Handle file;
  h5::Handle shots_group;
  size_t shot_count = 0, frame_count = 0;
  std::vector<int64_t> snippets;  // (shot, start) pairs, flattened
  // The open shot.
  bool open = false;
  ShotMeta meta;
  std::vector<cv::Mat> pending;        // frames not yet written (until the shot reaches `window`)
  std::vector<cv::Mat> pending_depth;  // their depth maps, when the shot has depth
  std::vector<double> timestamps, flows;
  std::vector<int64_t> ids;
  std::vector<Pose> poses;
  bool has_poses = true;
  h5::Handle group;
  std::unique_ptr<h5::FrameStack> stack;
  std::unique_ptr<DepthStack> depth_stack;

  void Materialise() {
    group = h5::CreateGroup(shots_group.get(), ShotName(shot_count), path);
    stack =
        std::make_unique<h5::FrameStack>(group.get(), "frames", height, width, 3, deflate, path);
    for (const cv::Mat& frame : pending) stack->Append(frame.ptr<uint8_t>());
    pending.clear();
    if (!meta.depth_source.empty()) {
      depth_stack = std::make_unique<DepthStack>(group.get(), height, width, deflate,
                                                 meta.depth_source, path);
      for (const cv::Mat& depth : pending_depth) depth_stack->Append(depth);
    }
    pending_depth.clear();
  }
};

StoreWriter::StoreWriter(const std::string& path, int height, int width, int window,
                         int deflate_level)
    : impl_(std::make_unique<Impl>()) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  impl_->path = path;
  impl_->height = height;
  impl_->width = width;
  impl_->window = window;
  impl_->deflate = deflate_level;
  impl_->file = h5::CreateFile(path);
  impl_->shots_group = h5::CreateGroup(impl_->file.get(), "shots", path);
}

StoreWriter::~StoreWriter() = default;

void StoreWriter::BeginShot(const ShotMeta& meta) {
  Impl& s = *impl_;
  if (s.open) EndShot();
  s.open = true;
  s.meta = meta;
  s.pending.clear();
  s.pending_depth.clear();
  s.timestamps.clear();
  s.flows.clear();
  s.ids.clear();
  s.poses.clear();
  s.has_poses = true;
}

void StoreWriter::AddFrame(const cv::Mat& rgb, double timestamp_s, int64_t frame_id, double flow_px,
                           const Pose* world_from_cam, const cv::Mat& depth) {
  Impl& s = *impl_;
  CV_Assert(s.open && rgb.type() == CV_8UC3 && rgb.rows == s.height && rgb.cols == s.width &&
            rgb.isContinuous());
  CV_Assert(depth.empty() == s.meta.depth_source.empty());
  CV_Assert(depth.empty() || (depth.type() == CV_32F && depth.rows == s.height &&
                              depth.cols == s.width && depth.isContinuous()));
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  s.timestamps.push_back(timestamp_s);
  s.ids.push_back(frame_id);
  s.flows.push_back(flow_px);
  if (world_from_cam != nullptr) {
    s.poses.push_back(*world_from_cam);
  } else {
    s.has_poses = false;
  }
  if (s.stack) {
    s.stack->Append(rgb.ptr<uint8_t>());
    if (s.depth_stack) s.depth_stack->Append(depth);
    return;
  }
  s.pending.push_back(rgb.clone());
  if (!depth.empty()) s.pending_depth.push_back(depth.clone());
  if (static_cast<int>(s.pending.size()) >= s.window) s.Materialise();
}

bool StoreWriter::EndShot() {
  Impl& s = *impl_;
  if (!s.open) return false;
  s.open = false;
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  if (!s.stack) {  // fewer frames than a window: nothing to train on
    s.pending.clear();
    s.pending_depth.clear();
    return false;
  }
  const hsize_t n = s.ids.size();
  const std::string& f = s.path;
  h5::WriteString(s.group.get(), "kind", s.meta.kind, f);
  h5::WriteString(s.group.get(), "date", s.meta.date, f);
  h5::WriteString(s.group.get(), "drive", s.meta.drive, f);
  h5::WriteInt(s.group.get(), "camera", s.meta.camera, f);
  h5::WriteInt(s.group.get(), "frame_count", static_cast<int64_t>(n), f);
  h5::WriteDoubles(s.group.get(), "intrinsics", {3, 3}, MatrixValues(s.meta.intrinsics), f);
  h5::WriteDoubles(s.group.get(), "timestamps_s", {n}, s.timestamps, f);
  h5::WriteInts(s.group.get(), "frame_ids", {n}, s.ids, f);
  h5::WriteDoubles(s.group.get(), "flow_px", {n}, s.flows, f);
  if (s.has_poses && s.poses.size() == n)
    h5::WriteDoubles(s.group.get(), "poses", {n, 4, 4}, PoseValues(s.poses), f);
  for (hsize_t k = 0; k + static_cast<hsize_t>(s.window) <= n; ++k) {
    s.snippets.push_back(static_cast<int64_t>(s.shot_count));
    s.snippets.push_back(static_cast<int64_t>(k));
  }
  s.frame_count += n;
  ++s.shot_count;
  s.stack.reset();
  s.depth_stack.reset();
  s.group.Reset();
  return true;
}

void StoreWriter::Finish(const nlohmann::json& options, const nlohmann::json& drives) {
  Impl& s = *impl_;
  if (s.open) EndShot();
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  const std::string& f = s.path;
  const hsize_t m = s.snippets.size() / 2;
  h5::WriteInts(s.file.get(), "snippets", {m, 2}, s.snippets, f);
  {
    h5::Handle snippets(H5Dopen2(s.file.get(), "snippets", H5P_DEFAULT), H5Dclose);
    h5::WriteInt(snippets.get(), "window", s.window, f);
  }
  const hid_t root = s.file.get();
  h5::WriteString(root, "format", kStoreFormat, f);
  h5::WriteInt(root, "format_version", kStoreFormatVersion, f);
  h5::WriteString(root, "tool_version", kVersion, f);
  h5::WriteString(root, "options", DumpJson(options), f);
  h5::WriteString(root, "drives", DumpJson(drives), f);
  h5::WriteInt(root, "height", s.height, f);
  h5::WriteInt(root, "width", s.width, f);
  h5::WriteInt(root, "channels", 3, f);
  h5::WriteString(root, "color_order", "RGB", f);
  h5::WriteInt(root, "window", s.window, f);
  h5::WriteInt(root, "shot_count", static_cast<int64_t>(s.shot_count), f);
  h5::WriteInt(root, "frame_count", static_cast<int64_t>(s.frame_count), f);
  h5::WriteInt(root, "snippet_count", static_cast<int64_t>(m), f);
  s.shots_group.Reset();
  if (H5Fflush(root, H5F_SCOPE_GLOBAL) < 0) throw InputError(f, 0, "HDF5: cannot flush the file");
  s.file.Reset();
}

size_t StoreWriter::shots_written() const { return impl_->shot_count; }
size_t StoreWriter::frames_written() const { return impl_->frame_count; }
size_t StoreWriter::snippets() const { return impl_->snippets.size() / 2; }

// ------------------------------------------------------------------ reader

struct SnippetStore::Impl {
  std::string path;  // the file, or the folder of files
  struct File {
    std::string path;
    h5::Handle file;
  };
  std::vector<File> files;
  std::vector<uint32_t> shot_file;  // each shot's file
  int height = 0, width = 0, window = 0;
  std::vector<ShotInfo> shots;
  std::vector<std::pair<uint32_t, uint32_t>> snippets;
  nlohmann::json options;
  std::string tool_version;
};

namespace {

// The limits of a readable store: a corrupted attribute must not size an allocation.
constexpr int64_t kMaxSide = 1 << 14;
constexpr int64_t kMaxWindow = 1000;
constexpr int64_t kMaxShots = 10'000'000;

int64_t ReadBounded(hid_t object, const std::string& name, int64_t low, int64_t high,
                    const std::string& where, const std::string& path) {
  const int64_t value = h5::ReadInt(object, name, path);
  if (value < low || value > high) {
    throw InputError(path, 0,
                     where + "attribute " + name + " is " + std::to_string(value) + ", expected " +
                         std::to_string(low) + ".." + std::to_string(high));
  }
  return value;
}

bool AllFinite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// One shot's metadata, checked against the file's frame size and window so that no later read
// (the trainer's, inference's) can leave a buffer: every dataset has one entry per frame.
ShotInfo ReadShot(hid_t shots, size_t index, int height, int width, int window,
                  const std::string& path) {
  ShotInfo info;
  info.name = ShotName(index);
  const std::string where = "/shots/" + info.name;
  const auto fail = [&](const std::string& what) {
    throw InputError(path, 0, where + ": " + what);
  };
  h5::Handle group = h5::OpenGroup(shots, info.name, path);
  info.meta.kind = h5::ReadString(group.get(), "kind", path);
  info.meta.date = h5::ReadString(group.get(), "date", path);
  info.meta.drive = h5::ReadString(group.get(), "drive", path);
  info.meta.camera = static_cast<int>(ReadBounded(group.get(), "camera", 0, 3, where + " ", path));
  const std::vector<double> k = h5::ReadDoubles(group.get(), "intrinsics", path);
  if (k.size() != 9) fail("intrinsics is not 3x3");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) info.meta.intrinsics(r, c) = k[static_cast<size_t>(r * 3 + c)];
  }
  if (!AllFinite(k) || !(info.meta.intrinsics(0, 0) > 0.0) || !(info.meta.intrinsics(1, 1) > 0.0))
    fail("intrinsics need finite values and positive focal lengths");
  info.timestamps_s = h5::ReadDoubles(group.get(), "timestamps_s", path);
  info.frame_ids = h5::ReadInts(group.get(), "frame_ids", path);
  info.flow_px = h5::ReadDoubles(group.get(), "flow_px", path);
  const size_t n = info.frame_ids.size();
  if (n < static_cast<size_t>(window))
    fail(std::to_string(n) + " frames, fewer than a window of " + std::to_string(window));
  const std::vector<hsize_t> frames = h5::Shape(group.get(), "frames", path);
  if (frames !=
      std::vector<hsize_t>{n, static_cast<hsize_t>(height), static_cast<hsize_t>(width), 3}) {
    fail("frames is not [" + std::to_string(n) + ", " + std::to_string(height) + ", " +
         std::to_string(width) + ", 3] (its frame_ids' length and the file's frame size)");
  }
  if (info.timestamps_s.size() != n || info.flow_px.size() != n)
    fail("timestamps_s, frame_ids and flow_px differ in length");
  if (!AllFinite(info.timestamps_s)) fail("timestamps_s holds NaN or infinite values");
  if (h5::Exists(group.get(), "depth")) {
    h5::Handle depth(H5Dopen2(group.get(), "depth", H5P_DEFAULT), H5Dclose);
    if (!depth || !h5::HasAttribute(depth.get(), "source")) fail("depth has no source attribute");
    info.meta.depth_source = h5::ReadString(depth.get(), "source", path);
    if (h5::Shape(group.get(), "depth", path) !=
        std::vector<hsize_t>{n, static_cast<hsize_t>(height), static_cast<hsize_t>(width)})
      fail("depth is not [N, H, W] at the frames' size");
  }
  if (h5::Exists(group.get(), "poses")) {
    const std::vector<double> p = h5::ReadDoubles(group.get(), "poses", path);
    if (p.size() != 16 * n) fail("poses is not [N, 4, 4]");
    if (!AllFinite(p)) fail("poses holds NaN or infinite values");
    for (size_t f = 0; f + 16 <= p.size(); f += 16) {
      Pose pose;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) pose(r, c) = p[f + static_cast<size_t>(r * 4 + c)];
      }
      info.poses.push_back(pose);
    }
  }
  return info;
}

}  // namespace

namespace {

// The .h5 files of a folder store, in name order.
std::vector<std::string> StoreFilesIn(const std::string& folder) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".h5" && entry.path().filename().string()[0] != '.')
      files.push_back(entry.path().string());
  }
  if (ec) throw InputError(folder, 0, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw InputError(folder, 0,
                     "is a folder without .h5 stores (a store is a file, or a folder "
                     "of stores of idvo prepare read as one)");
  return files;
}

}  // namespace

SnippetStore::SnippetStore(const std::string& path) : impl_(std::make_unique<Impl>()) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  impl_->path = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    for (const std::string& file : StoreFilesIn(path)) AddFile(file);
  } else {
    AddFile(path);
  }
}

// One file's attributes, shots and snippets, appended (the first file sets the frame size,
// window and options; the others must agree with it).
void SnippetStore::AddFile(const std::string& path) {
  Impl& s = *impl_;
  const bool first = s.files.empty();
  s.files.push_back({path, h5::OpenFile(path)});
  const hid_t root = s.files.back().file.get();
  if (!h5::HasAttribute(root, "format") || h5::ReadString(root, "format", path) != kStoreFormat) {
    throw InputError(path, 0,
                     std::string("is not an idvo training store (attribute format != \"") +
                         kStoreFormat + "\")");
  }
  const int64_t version = h5::ReadInt(root, "format_version", path);
  if (version != kStoreFormatVersion) {
    throw InputError(path, 0,
                     "has store format version " + std::to_string(version) +
                         ", this idvo reads version " + std::to_string(kStoreFormatVersion) +
                         " (run idvo prepare again)");
  }
  const int height = static_cast<int>(ReadBounded(root, "height", 1, kMaxSide, "", path));
  const int width = static_cast<int>(ReadBounded(root, "width", 1, kMaxSide, "", path));
  const int window = static_cast<int>(ReadBounded(root, "window", 1, kMaxWindow, "", path));
  nlohmann::json options =
      nlohmann::json::parse(h5::ReadString(root, "options", path), nullptr, false);
  if (!options.is_object())
    throw InputError(path, 0, "attribute options is not a JSON object (the prepare options)");
  const std::string tool_version = h5::ReadString(root, "tool_version", path);
  if (first) {
    s.height = height;
    s.width = width;
    s.window = window;
    s.options = options;
    s.tool_version = tool_version;
  } else {
    // One store for the trainer: the same frames, windows and crop in every file.
    const auto geometry = [](int w, int h, int win, const nlohmann::json& o) {
      return std::to_string(w) + "x" + std::to_string(h) + ", window " + std::to_string(win) +
             ", crop " + std::to_string(o.value("crop_top", 0)) + "/" +
             std::to_string(o.value("crop_bottom", 0));
    };
    const std::string mine = geometry(width, height, window, options);
    const std::string theirs = geometry(s.width, s.height, s.window, s.options);
    if (mine != theirs) {
      throw InputError(path, 0,
                       "holds frames " + mine + ", the folder's first store " +
                           s.files.front().path + " " + theirs +
                           " (the stores of one folder are read as one)");
    }
  }
  const auto file_index = static_cast<uint32_t>(s.files.size() - 1);
  const auto first_shot = static_cast<uint32_t>(s.shots.size());
  const int64_t shot_count = ReadBounded(root, "shot_count", 0, kMaxShots, "", path);
  if (static_cast<int64_t>(s.shots.size()) + shot_count > kMaxShots)
    throw InputError(path, 0, "the folder's stores hold more than 10^7 shots");
  h5::Handle shots = h5::OpenGroup(root, "shots", path);
  for (int64_t i = 0; i < shot_count; ++i) {
    s.shots.push_back(
        ReadShot(shots.get(), static_cast<size_t>(i), s.height, s.width, s.window, path));
    s.shot_file.push_back(file_index);
  }
  std::vector<hsize_t> shape;
  const std::vector<int64_t> flat = h5::ReadInts(root, "snippets", path, &shape);
  if (!flat.empty() && (shape.size() != 2 || shape[1] != 2))
    throw InputError(path, 0, "/snippets is not [M, 2]");
  for (size_t i = 0; i + 1 < flat.size(); i += 2) {
    const int64_t shot = flat[i], start = flat[i + 1];
    if (shot < 0 || shot >= shot_count || start < 0 ||
        start + s.window >
            static_cast<int64_t>(s.shots[first_shot + static_cast<size_t>(shot)].size())) {
      throw InputError(path, 0,
                       "/snippets: entry " + std::to_string(i / 2) + " (" + std::to_string(shot) +
                           ", " + std::to_string(start) + ") leaves its shot");
    }
    s.snippets.emplace_back(first_shot + static_cast<uint32_t>(shot), static_cast<uint32_t>(start));
  }
}

SnippetStore::~SnippetStore() = default;
SnippetStore::SnippetStore(SnippetStore&&) noexcept = default;
SnippetStore& SnippetStore::operator=(SnippetStore&&) noexcept = default;

const std::string& SnippetStore::path() const { return impl_->path; }
int SnippetStore::height() const { return impl_->height; }
int SnippetStore::width() const { return impl_->width; }
int SnippetStore::window() const { return impl_->window; }
const std::vector<ShotInfo>& SnippetStore::shots() const { return impl_->shots; }
const std::vector<std::pair<uint32_t, uint32_t>>& SnippetStore::snippets() const {
  return impl_->snippets;
}
const nlohmann::json& SnippetStore::options() const { return impl_->options; }
const std::string& SnippetStore::tool_version() const { return impl_->tool_version; }

cv::Mat SnippetStore::ReadFrame(size_t shot, size_t index) const {
  const Impl& s = *impl_;
  if (shot >= s.shots.size() || index >= s.shots[shot].size()) {
    throw InputError(
        s.path, 0,
        "frame " + std::to_string(index) + " of shot " + std::to_string(shot) + " is out of range");
  }
  cv::Mat frame(s.height, s.width, CV_8UC3);
  const Impl::File& f = s.files[s.shot_file[shot]];
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  h5::Handle shots = h5::OpenGroup(f.file.get(), "shots", f.path);
  h5::Handle group = h5::OpenGroup(shots.get(), s.shots[shot].name, f.path);
  h5::ReadFrame(group.get(), "frames", index, s.height, s.width, 3, frame.ptr<uint8_t>(), f.path);
  return frame;
}

bool SnippetStore::has_depth(size_t shot) const {
  return shot < impl_->shots.size() && !impl_->shots[shot].meta.depth_source.empty();
}

cv::Mat SnippetStore::ReadDepth(size_t shot, size_t index) const {
  const Impl& s = *impl_;
  if (shot >= s.shots.size() || index >= s.shots[shot].size()) {
    throw InputError(s.path, 0,
                     "depth map " + std::to_string(index) + " of shot " + std::to_string(shot) +
                         " is out of range");
  }
  if (!has_depth(shot))
    throw InputError(s.path, 0, "shot " + s.shots[shot].name + " holds no depth");
  cv::Mat depth(s.height, s.width, CV_32F);
  const Impl::File& f = s.files[s.shot_file[shot]];
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  h5::Handle shots = h5::OpenGroup(f.file.get(), "shots", f.path);
  h5::Handle group = h5::OpenGroup(shots.get(), s.shots[shot].name, f.path);
  ReadDepthMap(group.get(), index, &depth, f.path);
  return depth;
}

// ------------------------------------------------------------------ depth resizing

namespace {

// Per output index along one axis, the source range [first, last) it takes its depth from.
std::vector<std::pair<int, int>> DepthFootprints(int from, int to) {
  std::vector<std::pair<int, int>> ranges(static_cast<size_t>(to));
  const double step = static_cast<double>(from) / to;
  for (int i = 0; i < to; ++i) {
    // Source pixel j (centre j + 0.5) belongs to output i when i * step <= j + 0.5 < (i+1) step.
    int first = static_cast<int>(std::ceil(i * step - 0.5));
    int last = static_cast<int>(std::ceil((i + 1) * step - 0.5));
    first = std::clamp(first, 0, from);
    last = std::clamp(last, 0, from);
    if (last <= first) {  // enlarging: the pixel under the output pixel's centre
      first = std::clamp(static_cast<int>(std::floor((i + 0.5) * step)), 0, from - 1);
      last = first + 1;
    }
    ranges[static_cast<size_t>(i)] = {first, last};
  }
  return ranges;
}

}  // namespace

cv::Mat ResizeDepth(const cv::Mat& depth, const cv::Size& size) {
  CV_Assert(depth.type() == CV_32F && !depth.empty() && size.width > 0 && size.height > 0);
  const auto columns = DepthFootprints(depth.cols, size.width);
  const auto rows = DepthFootprints(depth.rows, size.height);
  cv::Mat out(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    float* o = out.ptr<float>(y);
    const auto [row_first, row_last] = rows[static_cast<size_t>(y)];
    for (int x = 0; x < size.width; ++x) {
      const auto [col_first, col_last] = columns[static_cast<size_t>(x)];
      float nearest = std::numeric_limits<float>::infinity();
      for (int v = row_first; v < row_last; ++v) {
        const float* in = depth.ptr<float>(v);
        for (int u = col_first; u < col_last; ++u) {
          if (in[u] > 0.0f && in[u] < nearest) nearest = in[u];  // NaN and 0: no depth
        }
      }
      o[x] = std::isfinite(nearest) ? nearest : 0.0f;
    }
  }
  return out;
}

// ------------------------------------------------------------------ description and validation

namespace {

std::string TypeName(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  if (cls == H5T_INTEGER) {
    return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") +
           std::to_string(size * 8);
  }
  if (cls == H5T_FLOAT) return "float" + std::to_string(size * 8);
  if (cls == H5T_STRING) return "string";
  return "other";
}

herr_t DescribeAttribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  auto* out = static_cast<nlohmann::json*>(data);
  h5::Handle attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
  h5::Handle type(H5Aget_type(attribute.get()), H5Tclose);
  h5::Handle space(H5Aget_space(attribute.get()), H5Sclose);
  const std::string type_name = TypeName(type.get());
  nlohmann::json value = nullptr;
  if (H5Sget_simple_extent_ndims(space.get()) == 0) {
    if (type_name == "string") {
      value = ReplaceInvalidUtf8(h5::ReadString(object, name, ""));
    } else if (type_name.rfind("int", 0) == 0 || type_name.rfind("uint", 0) == 0) {
      int64_t v = 0;
      H5Aread(attribute.get(), H5T_NATIVE_INT64, &v);
      value = v;
    } else if (type_name.rfind("float", 0) == 0) {
      double v = 0;
      H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &v);
      value = v;
    }
  }
  // Names and strings of a corrupted file need not be UTF-8, which a JSON value must be.
  (*out)[ReplaceInvalidUtf8(name)] = {{"type", type_name}, {"value", value}};
  return 0;
}

nlohmann::json Attributes(hid_t object) {
  nlohmann::json attributes = nlohmann::json::object();
  hsize_t index = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, DescribeAttribute, &attributes);
  return attributes;
}

nlohmann::json DescribeDataset(hid_t dataset) {
  h5::Handle type(H5Dget_type(dataset), H5Tclose);
  h5::Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  nlohmann::json d = {
      {"dtype", TypeName(type.get())}, {"shape", dims}, {"attributes", Attributes(dataset)}};
  h5::Handle properties(H5Dget_create_plist(dataset), H5Pclose);
  if (H5Pget_layout(properties.get()) == H5D_CHUNKED) {
    std::vector<hsize_t> chunk(dims.size());
    H5Pget_chunk(properties.get(), rank, chunk.data());
    d["chunks"] = chunk;
  }
  nlohmann::json filters = nlohmann::json::array();
  const int count = H5Pget_nfilters(properties.get());
  for (int i = 0; i < count; ++i) {
    unsigned flags = 0;
    size_t values = 0;
    unsigned config = 0;
    const H5Z_filter_t filter = H5Pget_filter2(properties.get(), static_cast<unsigned>(i), &flags,
                                               &values, nullptr, 0, nullptr, &config);
    filters.push_back(filter == H5Z_FILTER_DEFLATE   ? "deflate"
                      : filter == H5Z_FILTER_SHUFFLE ? "shuffle"
                                                     : std::to_string(filter));
  }
  d["filters"] = filters;
  return d;
}

// A store is three groups deep (/, shots, a shot); a corrupted file can hold a link cycle (a
// group linking to itself or an ancestor), which a plain recursion followed until the stack
// overflowed (found by fuzzing). Deeper than this, the description stops and the file is refused.
constexpr int kMaxGroupDepth = 16;

struct GroupWalk {
  nlohmann::json* out;
  int depth;
  bool* too_deep;
};

nlohmann::json DescribeGroup(hid_t group, int depth, bool* too_deep);

herr_t DescribeLink(hid_t group, const char* name, const H5L_info_t*, void* data) {
  const auto* walk = static_cast<GroupWalk*>(data);
  h5::Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (!object) return 0;
  const H5I_type_t type = H5Iget_type(object.get());
  if (type == H5I_GROUP) {
    if (walk->depth >= kMaxGroupDepth) {
      *walk->too_deep = true;
      return -1;  // stops the iteration; DescribeHdf5 refuses the file
    }
    (*walk->out)["groups"][ReplaceInvalidUtf8(name)] =
        DescribeGroup(object.get(), walk->depth + 1, walk->too_deep);
    if (*walk->too_deep) return -1;
  } else if (type == H5I_DATASET) {
    (*walk->out)["datasets"][ReplaceInvalidUtf8(name)] = DescribeDataset(object.get());
  }
  return 0;
}

nlohmann::json DescribeGroup(hid_t group, int depth, bool* too_deep) {
  nlohmann::json g = {{"attributes", Attributes(group)},
                      {"groups", nlohmann::json::object()},
                      {"datasets", nlohmann::json::object()}};
  hsize_t index = 0;
  GroupWalk walk{&g, depth, too_deep};
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, DescribeLink, &walk);
  return g;
}

}  // namespace

nlohmann::json DescribeHdf5(const std::string& path) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  h5::Handle file = h5::OpenFile(path);
  bool too_deep = false;
  nlohmann::json description = DescribeGroup(file.get(), 0, &too_deep);
  if (too_deep) {
    throw InputError(path, 0,
                     "has groups nested deeper than " + std::to_string(kMaxGroupDepth) +
                         " levels (a link cycle?); an idvo snippet store is 3 deep");
  }
  return description;
}

std::vector<std::string> ValidateStore(const std::string& path) {
  const nlohmann::json description = DescribeHdf5(path);
  const JsonSchema schema(nlohmann::json::parse(schemas::kSnippetStore));
  std::vector<std::string> errors = schema.Validate(description);
  if (!errors.empty()) return errors;
  // What the schema cannot say: sizes agree across datasets and with the attributes.
  const auto& root = description["attributes"];
  const int64_t height = root["height"]["value"], width = root["width"]["value"],
                window = root["window"]["value"];
  int64_t frames = 0;
  std::vector<int64_t> sizes;
  for (const auto& [name, shot] : description["groups"]["shots"]["groups"].items()) {
    const auto& ds = shot["datasets"];
    const auto& shape = ds["frames"]["shape"];
    const int64_t n = shape[0];
    if (shape[1] != height || shape[2] != width)
      errors.push_back("/shots/" + name + "/frames: size differs from the file's");
    for (const char* key : {"timestamps_s", "frame_ids", "flow_px"}) {
      if (ds[key]["shape"][0] != n)
        errors.push_back("/shots/" + name + "/" + key + ": length differs from frames");
    }
    if (ds.contains("poses") && ds["poses"]["shape"][0] != n)
      errors.push_back("/shots/" + name + "/poses: length differs from frames");
    if (ds.contains("depth")) {
      const auto& depth = ds["depth"]["shape"];
      if (depth[0] != n) errors.push_back("/shots/" + name + "/depth: length differs from frames");
      if (depth[1] != height || depth[2] != width)
        errors.push_back("/shots/" + name + "/depth: size differs from the file's");
    }
    if (shot["attributes"]["frame_count"]["value"] != n)
      errors.push_back("/shots/" + name + ": frame_count differs from frames");
    if (n < window) errors.push_back("/shots/" + name + ": shorter than a window");
    sizes.push_back(n);
    frames += n;
  }
  if (root["shot_count"]["value"] != static_cast<int64_t>(sizes.size()))
    errors.push_back("/: shot_count differs from /shots");
  if (root["frame_count"]["value"] != frames)
    errors.push_back("/: frame_count differs from the shots' frames");
  if (!errors.empty()) return errors;
  // The reader's own checks (finite poses and intrinsics, the snippet index inside its shots).
  std::optional<SnippetStore> opened;
  try {
    opened.emplace(path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    errors.push_back(message.rfind(path + ": ", 0) == 0 ? message.substr(path.size() + 2)
                                                        : message);
    return errors;
  }
  const SnippetStore& store = *opened;
  int64_t expected = 0;
  for (int64_t n : sizes) expected += std::max<int64_t>(0, n - window + 1);
  if (static_cast<int64_t>(store.snippets().size()) != expected)
    errors.push_back("/snippets: count differs from the shots");
  for (const auto& [shot, start] : store.snippets()) {
    if (shot >= sizes.size() || static_cast<int64_t>(start) + window > sizes[shot]) {
      errors.push_back("/snippets: entry (" + std::to_string(shot) + ", " + std::to_string(start) +
                       ") leaves its shot");
      break;
    }
  }
  return errors;
}

std::vector<std::string> CheckStoreData(const SnippetStore& store) {
  std::vector<std::string> errors;
  for (size_t shot = 0; shot < store.shots().size(); ++shot) {
    const ShotInfo& info = store.shots()[shot];
    for (size_t f = 0; f < info.size(); ++f) {
      try {
        store.ReadFrame(shot, f);
        if (store.has_depth(shot)) store.ReadDepth(shot, f);
      } catch (const InputError&) {
        errors.push_back("/shots/" + info.name + ": frame " + std::to_string(f) +
                         " (and its depth) cannot be decoded: a corrupted chunk");
        break;
      }
    }
  }
  return errors;
}

}  // namespace idvo::dataset
