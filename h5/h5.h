#pragma once

// Thin RAII wrappers over the HDF5 C API for the stores and caches of idvo (not a general
// binding). Every failure
// throws InputError naming the file and the object; HDF5's own error printing is switched
// off so that users see one line.

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::h5 {

// An HDF5 identifier closed with the right H5*close at scope exit.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { Reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      Reset();
      id_ = other.id_;
      close_ = other.close_;
      other.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void Reset();

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Silences HDF5's error stack printing on the calling thread (cheap after its first call).
void QuietErrors();

Handle CreateFile(const std::string& path);  // truncates
Handle OpenFile(const std::string& path);    // read only; InputError if not HDF5
Handle CreateGroup(hid_t parent, const std::string& name, const std::string& file);
Handle OpenGroup(hid_t parent, const std::string& name, const std::string& file);
bool Exists(hid_t parent, const std::string& name);

// Attributes (scalar or 1D).
void WriteString(hid_t object, const std::string& name, const std::string& value,
                 const std::string& file);
void WriteInt(hid_t object, const std::string& name, int64_t value, const std::string& file);
void WriteDouble(hid_t object, const std::string& name, double value, const std::string& file);
std::string ReadString(hid_t object, const std::string& name, const std::string& file);
int64_t ReadInt(hid_t object, const std::string& name, const std::string& file);
double ReadDouble(hid_t object, const std::string& name, const std::string& file);
bool HasAttribute(hid_t object, const std::string& name);

// Whole datasets of doubles or int64 with the given shape (written in one call, contiguous).
void WriteDoubles(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                  const std::vector<double>& values, const std::string& file);
void WriteInts(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               const std::vector<int64_t>& values, const std::string& file);
std::vector<double> ReadDoubles(hid_t parent, const std::string& name, const std::string& file,
                                std::vector<hsize_t>* shape = nullptr);
std::vector<int64_t> ReadInts(hid_t parent, const std::string& name, const std::string& file,
                              std::vector<hsize_t>* shape = nullptr);
std::vector<float> ReadFloats(hid_t parent, const std::string& name, const std::string& file,
                              std::vector<hsize_t>* shape = nullptr);
// 1D int32 datasets, deflate-compressed in chunks of 1M values (sparse maps, indices).
void WriteInt32s(hid_t parent, const std::string& name, const std::vector<int32_t>& values,
                 int deflate_level, const std::string& file);
std::vector<int32_t> ReadInt32s(hid_t parent, const std::string& name, const std::string& file);
// A float32 dataset, deflate-compressed in chunks of `chunk` (empty: contiguous).
void WriteFloats(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                 const std::vector<float>& values, const std::vector<hsize_t>& chunk,
                 int deflate_level, const std::string& file);

// An extendible uint8 image stack [N, H, W, C], one chunk per frame, deflate-compressed.
class FrameStack {
 public:
  FrameStack(hid_t parent, const std::string& name, int height, int width, int channels,
             int deflate_level, const std::string& file);
  void Append(const uint8_t* pixels);  // H * W * C bytes
  hsize_t size() const { return count_; }

 private:
  Handle dataset_;
  hsize_t count_ = 0;
  int height_, width_, channels_;
  std::string file_;
};

// Reads frame `index` of an image stack into `pixels` (height * width * channels bytes). Throws
// InputError when the stack's frames are of another size than the caller's buffer.
void ReadFrame(hid_t parent, const std::string& name, hsize_t index, int height, int width,
               int channels, uint8_t* pixels, const std::string& file);
// The shape of a dataset.
std::vector<hsize_t> Shape(hid_t parent, const std::string& name, const std::string& file);

}  // namespace idvo::h5
