#include "dataset/store.h"

#include "common/error.h"
#include "common/json_schema.h"
#include "common/version.h"
#include "schemas/schemas.h"

#include "h5/h5.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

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

// Serialises HDF5 use within the process (the library is built without thread safety).
std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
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
  std::vector<cv::Mat> pending;  // frames not yet written (until the shot reaches `window`)
  std::vector<double> timestamps, flows;
  std::vector<int64_t> ids;
  std::vector<Pose> poses;
  bool has_poses = true;
  h5::Handle group;
  std::unique_ptr<h5::FrameStack> stack;

  void Materialise() {
    group = h5::CreateGroup(shots_group.get(), ShotName(shot_count), path);
    stack =
        std::make_unique<h5::FrameStack>(group.get(), "frames", height, width, 3, deflate, path);
    for (const cv::Mat& frame : pending) stack->Append(frame.ptr<uint8_t>());
    pending.clear();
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
  s.timestamps.clear();
  s.flows.clear();
  s.ids.clear();
  s.poses.clear();
  s.has_poses = true;
}

void StoreWriter::AddFrame(const cv::Mat& rgb, double timestamp_s, int64_t frame_id, double flow_px,
                           const Pose* world_from_cam) {
  Impl& s = *impl_;
  CV_Assert(s.open && rgb.type() == CV_8UC3 && rgb.rows == s.height && rgb.cols == s.width &&
            rgb.isContinuous());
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
    return;
  }
  s.pending.push_back(rgb.clone());
  if (static_cast<int>(s.pending.size()) >= s.window) s.Materialise();
}

bool StoreWriter::EndShot() {
  Impl& s = *impl_;
  if (!s.open) return false;
  s.open = false;
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  if (!s.stack) {  // fewer frames than a window: nothing to train on
    s.pending.clear();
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
  h5::WriteString(root, "options", options.dump(), f);
  h5::WriteString(root, "drives", drives.dump(), f);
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
  std::string path;
  h5::Handle file;
  int height = 0, width = 0, window = 0;
  std::vector<ShotInfo> shots;
  std::vector<std::pair<uint32_t, uint32_t>> snippets;
  nlohmann::json options;
  std::string tool_version;
};

SnippetStore::SnippetStore(const std::string& path) : impl_(std::make_unique<Impl>()) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  Impl& s = *impl_;
  s.path = path;
  s.file = h5::OpenFile(path);
  const hid_t root = s.file.get();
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
  s.height = static_cast<int>(h5::ReadInt(root, "height", path));
  s.width = static_cast<int>(h5::ReadInt(root, "width", path));
  s.window = static_cast<int>(h5::ReadInt(root, "window", path));
  s.options = nlohmann::json::parse(h5::ReadString(root, "options", path), nullptr, false);
  s.tool_version = h5::ReadString(root, "tool_version", path);
  const int64_t shot_count = h5::ReadInt(root, "shot_count", path);
  h5::Handle shots = h5::OpenGroup(root, "shots", path);
  for (int64_t i = 0; i < shot_count; ++i) {
    ShotInfo info;
    info.name = ShotName(static_cast<size_t>(i));
    h5::Handle group = h5::OpenGroup(shots.get(), info.name, path);
    info.meta.kind = h5::ReadString(group.get(), "kind", path);
    info.meta.date = h5::ReadString(group.get(), "date", path);
    info.meta.drive = h5::ReadString(group.get(), "drive", path);
    info.meta.camera = static_cast<int>(h5::ReadInt(group.get(), "camera", path));
    const std::vector<double> k = h5::ReadDoubles(group.get(), "intrinsics", path);
    if (k.size() != 9) throw InputError(path, 0, "shot " + info.name + ": intrinsics is not 3x3");
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) info.meta.intrinsics(r, c) = k[static_cast<size_t>(r * 3 + c)];
    }
    info.timestamps_s = h5::ReadDoubles(group.get(), "timestamps_s", path);
    info.frame_ids = h5::ReadInts(group.get(), "frame_ids", path);
    info.flow_px = h5::ReadDoubles(group.get(), "flow_px", path);
    if (h5::Exists(group.get(), "poses")) {
      const std::vector<double> p = h5::ReadDoubles(group.get(), "poses", path);
      for (size_t f = 0; f + 16 <= p.size(); f += 16) {
        Pose pose;
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) pose(r, c) = p[f + static_cast<size_t>(r * 4 + c)];
        }
        info.poses.push_back(pose);
      }
    }
    s.shots.push_back(std::move(info));
  }
  std::vector<hsize_t> shape;
  const std::vector<int64_t> flat = h5::ReadInts(root, "snippets", path, &shape);
  for (size_t i = 0; i + 1 < flat.size(); i += 2) {
    s.snippets.emplace_back(static_cast<uint32_t>(flat[i]), static_cast<uint32_t>(flat[i + 1]));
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
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  h5::Handle shots = h5::OpenGroup(s.file.get(), "shots", s.path);
  h5::Handle group = h5::OpenGroup(shots.get(), s.shots[shot].name, s.path);
  h5::ReadFrame(group.get(), "frames", index, frame.ptr<uint8_t>(), s.path);
  return frame;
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
      value = h5::ReadString(object, name, "");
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
  (*out)[name] = {{"type", type_name}, {"value", value}};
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
    filters.push_back(filter == H5Z_FILTER_DEFLATE ? "deflate" : std::to_string(filter));
  }
  d["filters"] = filters;
  return d;
}

nlohmann::json DescribeGroup(hid_t group);

herr_t DescribeLink(hid_t group, const char* name, const H5L_info_t*, void* data) {
  auto* out = static_cast<nlohmann::json*>(data);
  h5::Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (!object) return 0;
  const H5I_type_t type = H5Iget_type(object.get());
  if (type == H5I_GROUP) {
    (*out)["groups"][name] = DescribeGroup(object.get());
  } else if (type == H5I_DATASET) {
    (*out)["datasets"][name] = DescribeDataset(object.get());
  }
  return 0;
}

nlohmann::json DescribeGroup(hid_t group) {
  nlohmann::json g = {{"attributes", Attributes(group)},
                      {"groups", nlohmann::json::object()},
                      {"datasets", nlohmann::json::object()}};
  hsize_t index = 0;
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, DescribeLink, &g);
  return g;
}

}  // namespace

nlohmann::json DescribeHdf5(const std::string& path) {
  std::lock_guard<std::mutex> lock(Hdf5Mutex());
  h5::Handle file = h5::OpenFile(path);
  return DescribeGroup(file.get());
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
  const SnippetStore store(path);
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

}  // namespace idvo::dataset
