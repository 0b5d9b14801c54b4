#include "h5/h5.h"

#include "common/child_process.h"
#include "common/error.h"
#include "common/file_io.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <vector>

namespace idvo::h5 {
namespace {

[[noreturn]] void Fail(const std::string& file, const std::string& what) {
  throw InputError(file, 0, "HDF5: " + what);
}

hid_t Check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) Fail(file, what);
  return id;
}

void Check(herr_t status, const std::string& file, const std::string& what, int) {
  if (status < 0) Fail(file, what);
}

}  // namespace

void Handle::Reset() {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
  id_ = -1;
}

void QuietErrors() {
  static std::once_flag once;
  std::call_once(once, [] {
    // No clean-up at exit: after a failed close (a full disk) the library's exit handler would
    // close the broken file again and crash. Every file is closed by its Handle anyway.
    H5dont_atexit();
  });
  // The library is thread-safe, so its error printing is set per thread: every thread that
  // reads (the trainer's loader, TBB workers) silences its own, or a failure would print
  // HDF5's error stack before our one-line error.
  thread_local bool quiet = false;
  if (!quiet) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    quiet = true;
  }
}

Handle CreateFile(const std::string& path) {
  QuietErrors();
  return Handle(Check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), path,
                      "cannot create the file"),
                H5Fclose);
}

namespace {

// Reads every attribute of `object` (values included: a variable-length string is read from
// the file's global heap) — what a corrupted file can crash libhdf5 with.
herr_t ReadEveryAttribute(hid_t object, const char* name, const H5A_info_t*, void*) {
  const hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
  if (attribute < 0) return 0;
  const hid_t type = H5Aget_type(attribute);
  const hid_t space = H5Aget_space(attribute);
  const hid_t native = type < 0 ? -1 : H5Tget_native_type(type, H5T_DIR_DEFAULT);
  const hssize_t points = space < 0 ? -1 : H5Sget_simple_extent_npoints(space);
  if (native >= 0 && points > 0 && points < (1 << 20)) {
    std::vector<unsigned char> buffer(static_cast<size_t>(points) * H5Tget_size(native) + 64);
    H5Aread(attribute, native, buffer.data());
  }
  // A variable-length string also as ReadString reads it (C string, the file's character set):
  // the conversion differs from the native type's, and libhdf5 crashed in it on a corrupted
  // global heap entry that the native read passed (found by fuzzing).
  if (type >= 0 && H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) > 0 && points > 0 &&
      points < (1 << 20)) {
    const hid_t memory = H5Tcopy(H5T_C_S1);
    H5Tset_size(memory, H5T_VARIABLE);
    H5Tset_cset(memory, H5Tget_cset(type));
    std::vector<char*> values(static_cast<size_t>(points), nullptr);
    H5Aread(attribute, memory, values.data());
    H5Tclose(memory);
  }
  if (native >= 0) H5Tclose(native);
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
  H5Aclose(attribute);
  return 0;
}

// The probe child's exit status when an object's attributes cannot be listed.
constexpr int kUnlistableAttributes = 71;

herr_t ReadObjectMetadata(hid_t root, const char* name, const H5O_info_t*, void* unlistable) {
  const hid_t object = H5Oopen(root, name, H5P_DEFAULT);
  if (object < 0) return 0;
  hsize_t index = 0;
  if (H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, &ReadEveryAttribute, nullptr) < 0)
    *static_cast<bool*>(unlistable) = true;
  if (H5Iget_type(object) == H5I_DATASET) {
    const hid_t space = H5Dget_space(object);
    if (space >= 0) H5Sclose(space);
  }
  H5Oclose(object);
  return 0;
}

// Reads every object's metadata in `path`: 0, or kUnlistableAttributes. Runs in the probe's
// child process.
int ReadAllMetadata(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  // An attribute table that cannot be listed, although single attributes of it can still be
  // opened by name: this probe would read none of them, and one such read crashed libhdf5 in
  // the command (found by fuzzing). No intact file has one.
  bool unlistable = false;
  if (file >= 0) {
    // Every object's attributes, the root's first (H5Ovisit starts at the root, ".").
    H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, &ReadObjectMetadata, &unlistable);
    // Closing flushes the metadata cache, which frees what was read: on some corrupted
    // attribute tables that is where libhdf5 crashes (found by fuzzing), so it happens here too
    // rather than first in the command.
    H5Fclose(file);
  }
  return unlistable ? kUnlistableAttributes : 0;
}

IDVO_PROBE_SERVER(ServeMetadataProbe, "hdf5-metadata", &ReadAllMetadata)

// libhdf5 (1.10) can crash or loop forever on a corrupted file while reading its metadata: a
// variable-length string whose heap entry is garbage, an attribute table that frees twice
// (found by fuzzing; not ours to fix). So the metadata is first read in a child process
// (RunProbe: a fresh start of the executable where it can): if the child dies or runs over
// IDVO_HDF5_PROBE_MS (default 5 s), the file is refused with one line instead of taking the
// command down. Costs a fork (a fresh start when the process is threaded) and one extra metadata
// pass.
void ProbeMetadata(const std::string& path) {
  const long limit_ms = ChildLimitMs("IDVO_HDF5_PROBE_MS", 5000);
  const ChildOutcome outcome = RunProbe("hdf5-metadata", &ReadAllMetadata, path, limit_ms);
  if (outcome.ran && outcome.signal == 0 && outcome.exit_status == kUnlistableAttributes) {
    throw InputError(path, 0,
                     "is a corrupted HDF5 file: the HDF5 library cannot list the attributes of "
                     "one of its objects");
  }
  if (outcome.failed()) {
    throw InputError(path, 0,
                     "is a corrupted HDF5 file: the HDF5 library " + outcome.Describe() +
                         " reading its metadata");
  }
}

}  // namespace

Handle OpenFile(const std::string& path) {
  QuietErrors();
  CheckRegularFile(path);
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError(path, 0, "is not an HDF5 file (or cannot be read)");
  ProbeMetadata(path);
  NoteInput(path);
  return Handle(
      Check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path, "cannot open the file"),
      H5Fclose);
}

Handle CreateGroup(hid_t parent, const std::string& name, const std::string& file) {
  return Handle(Check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file,
                      "cannot create group " + name),
                H5Gclose);
}

Handle OpenGroup(hid_t parent, const std::string& name, const std::string& file) {
  QuietErrors();
  return Handle(Check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), file, "missing group " + name),
                H5Gclose);
}

bool Exists(hid_t parent, const std::string& name) {
  return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0;
}

bool HasAttribute(hid_t object, const std::string& name) {
  return H5Aexists(object, name.c_str()) > 0;
}

void WriteString(hid_t object, const std::string& name, const std::string& value,
                 const std::string& file) {
  // Variable-length UTF-8: h5py returns these as str (fixed-length ones come back as bytes).
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(
      Check(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
            file, "cannot create attribute " + name),
      H5Aclose);
  const char* text = value.c_str();
  Check(H5Awrite(attribute.get(), type.get(), &text), file, "cannot write attribute " + name, 0);
}

namespace {

template <typename T>
void WriteScalar(hid_t object, const std::string& name, const T& value, hid_t file_type,
                 hid_t memory_type, const std::string& file) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(
      Check(H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
            file, "cannot create attribute " + name),
      H5Aclose);
  Check(H5Awrite(attribute.get(), memory_type, &value), file, "cannot write attribute " + name, 0);
}

}  // namespace

void WriteInt(hid_t object, const std::string& name, int64_t value, const std::string& file) {
  WriteScalar(object, name, value, H5T_STD_I64LE, H5T_NATIVE_INT64, file);
}

void WriteDouble(hid_t object, const std::string& name, double value, const std::string& file) {
  WriteScalar(object, name, value, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, file);
}

namespace {

// An attribute holding one value: a scalar (or one-element) dataspace. An attribute of many
// values read into one would write past the variable.
Handle OpenAttribute(hid_t object, const std::string& name, const std::string& file) {
  QuietErrors();
  if (!HasAttribute(object, name)) Fail(file, "missing attribute " + name);
  Handle attribute(
      Check(H5Aopen(object, name.c_str(), H5P_DEFAULT), file, "cannot open attribute " + name),
      H5Aclose);
  const Handle space(H5Aget_space(attribute.get()), H5Sclose);
  if (!space || H5Sget_simple_extent_npoints(space.get()) != 1)
    Fail(file, "attribute " + name + " does not hold one value");
  return attribute;
}

// The most elements a dataset this project reads may claim (a corrupted shape could ask for
// exabytes): 2^32, 16 GiB of doubles, beyond any store or cache idvo writes.
constexpr hsize_t kMaxElements = hsize_t{1} << 32;

template <typename T>
T ReadScalar(hid_t object, const std::string& name, hid_t memory_type, const std::string& file) {
  const Handle attribute = OpenAttribute(object, name, file);
  T value{};
  Check(H5Aread(attribute.get(), memory_type, &value), file, "cannot read attribute " + name, 0);
  return value;
}

}  // namespace

std::string ReadString(hid_t object, const std::string& name, const std::string& file) {
  const Handle attribute = OpenAttribute(object, name, file);
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) Fail(file, "attribute " + name + " is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* value = nullptr;
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    Check(H5Aread(attribute.get(), memory.get(), &value), file, "cannot read attribute " + name, 0);
    std::string out = value == nullptr ? "" : value;
    H5free_memory(value);
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  if (size == 0 || size > (size_t{1} << 26))
    Fail(file, "attribute " + name + " has an implausible string size " + std::to_string(size));
  std::string value(size, '\0');
  Check(H5Aread(attribute.get(), type.get(), value.data()), file, "cannot read attribute " + name,
        0);
  const size_t end = value.find('\0');
  if (end != std::string::npos) value.resize(end);
  return value;
}

int64_t ReadInt(hid_t object, const std::string& name, const std::string& file) {
  return ReadScalar<int64_t>(object, name, H5T_NATIVE_INT64, file);
}

double ReadDouble(hid_t object, const std::string& name, const std::string& file) {
  return ReadScalar<double>(object, name, H5T_NATIVE_DOUBLE, file);
}

namespace {

template <typename T>
void WriteArray(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                const std::vector<T>& values, hid_t file_type, hid_t memory_type,
                const std::string& file) {
  Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  Handle dataset(Check(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                       file, "cannot create dataset " + name),
                 H5Dclose);
  if (!values.empty()) {
    Check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), file,
          "cannot write dataset " + name, 0);
  }
}

Handle OpenDataset(hid_t parent, const std::string& name, const std::string& file) {
  QuietErrors();
  if (!Exists(parent, name)) Fail(file, "missing dataset " + name);
  return Handle(
      Check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), file, "cannot open dataset " + name),
      H5Dclose);
}

std::vector<hsize_t> DatasetShape(hid_t dataset) {
  const Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

template <typename T>
std::vector<T> ReadArray(hid_t parent, const std::string& name, hid_t memory_type,
                         const std::string& file, std::vector<hsize_t>* shape) {
  const Handle dataset = OpenDataset(parent, name, file);
  const std::vector<hsize_t> dims = DatasetShape(dataset.get());
  hsize_t count = 1;
  for (hsize_t d : dims) {
    if (d != 0 && count > kMaxElements / d) Fail(file, "dataset " + name + " is implausibly large");
    count *= d;
  }
  std::vector<T> values(count);
  if (count > 0) {
    // A compact dataset keeps its bytes in the object header; libhdf5 copies count elements out
    // of them without checking that the header holds that many (a corrupted file read past the
    // library's buffer, found by fuzzing).
    const Handle plist(Check(H5Dget_create_plist(dataset.get()), file,
                             "cannot read the layout of dataset " + name),
                       H5Pclose);
    const H5D_layout_t layout = H5Pget_layout(plist.get());
    if (layout == H5D_CHUNKED) {
      // Every chunk written: the project's writers store all of a dataset, and a missing chunk
      // reads as the fill value, which libhdf5 copies without checking its size (a corrupted fill
      // value read past the library's buffer, found by fuzzing).
      std::vector<hsize_t> chunk(dims.size(), 1);
      const int rank = H5Pget_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data());
      hsize_t expected = 1, stored = 0;
      for (size_t d = 0; d < dims.size(); ++d) {
        if (rank != static_cast<int>(dims.size()) || chunk[d] == 0)
          Fail(file, "dataset " + name + " has a malformed chunk layout");
        expected *= (dims[d] + chunk[d] - 1) / chunk[d];
      }
      // libhdf5 1.10 cannot count the chunks of every index type (it fails on some of the
      // project's own caches); then at least one must be stored.
      if (H5Dget_num_chunks(dataset.get(), H5S_ALL, &stored) < 0)
        stored = H5Dget_storage_size(dataset.get()) > 0 ? expected : 0;
      if (stored < expected) {
        Fail(file, "dataset " + name + " has " + std::to_string(stored) + " of its " +
                       std::to_string(expected) + " chunks stored (incomplete or corrupted)");
      }
    } else if (layout == H5D_COMPACT) {
      const Handle type(
          Check(H5Dget_type(dataset.get()), file, "cannot read the type of dataset " + name),
          H5Tclose);
      const size_t element = H5Tget_size(type.get());
      if (element == 0 || H5Dget_storage_size(dataset.get()) < count * element) {
        Fail(file, "dataset " + name + " holds fewer bytes than its shape needs (corrupted)");
      }
    }
    Check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), file,
          "cannot read dataset " + name, 0);
  }
  if (shape != nullptr) *shape = dims;
  return values;
}

}  // namespace

void WriteDoubles(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                  const std::vector<double>& values, const std::string& file) {
  WriteArray(parent, name, shape, values, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, file);
}

void WriteInts(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
               const std::vector<int64_t>& values, const std::string& file) {
  WriteArray(parent, name, shape, values, H5T_STD_I64LE, H5T_NATIVE_INT64, file);
}

std::vector<double> ReadDoubles(hid_t parent, const std::string& name, const std::string& file,
                                std::vector<hsize_t>* shape) {
  return ReadArray<double>(parent, name, H5T_NATIVE_DOUBLE, file, shape);
}

std::vector<int64_t> ReadInts(hid_t parent, const std::string& name, const std::string& file,
                              std::vector<hsize_t>* shape) {
  return ReadArray<int64_t>(parent, name, H5T_NATIVE_INT64, file, shape);
}

void WriteInt32s(hid_t parent, const std::string& name, const std::vector<int32_t>& values,
                 int deflate_level, const std::string& file) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (n > 0) {
    const hsize_t chunk = std::min<hsize_t>(n, 1 << 20);
    H5Pset_chunk(properties.get(), 1, &chunk);
    if (deflate_level > 0) H5Pset_deflate(properties.get(), static_cast<unsigned>(deflate_level));
  }
  Handle dataset(Check(H5Dcreate2(parent, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT,
                                  properties.get(), H5P_DEFAULT),
                       file, "cannot create dataset " + name),
                 H5Dclose);
  if (n > 0) {
    Check(H5Dwrite(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          file, "cannot write dataset " + name, 0);
  }
}

std::vector<int32_t> ReadInt32s(hid_t parent, const std::string& name, const std::string& file) {
  return ReadArray<int32_t>(parent, name, H5T_NATIVE_INT32, file, nullptr);
}

std::vector<float> ReadFloats(hid_t parent, const std::string& name, const std::string& file,
                              std::vector<hsize_t>* shape) {
  return ReadArray<float>(parent, name, H5T_NATIVE_FLOAT, file, shape);
}

void WriteFloats(hid_t parent, const std::string& name, const std::vector<hsize_t>& shape,
                 const std::vector<float>& values, const std::vector<hsize_t>& chunk,
                 int deflate_level, const std::string& file) {
  Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!chunk.empty()) {
    H5Pset_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data());
    if (deflate_level > 0) H5Pset_deflate(properties.get(), static_cast<unsigned>(deflate_level));
  }
  Handle dataset(Check(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT,
                                  properties.get(), H5P_DEFAULT),
                       file, "cannot create dataset " + name),
                 H5Dclose);
  if (!values.empty()) {
    Check(H5Dwrite(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          file, "cannot write dataset " + name, 0);
  }
}

FrameStack::FrameStack(hid_t parent, const std::string& name, int height, int width, int channels,
                       int deflate_level, const std::string& file)
    : height_(height), width_(width), channels_(channels), file_(file) {
  const hsize_t dims[4] = {0, static_cast<hsize_t>(height), static_cast<hsize_t>(width),
                           static_cast<hsize_t>(channels)};
  const hsize_t max_dims[4] = {H5S_UNLIMITED, dims[1], dims[2], dims[3]};
  const hsize_t chunk[4] = {1, dims[1], dims[2], dims[3]};
  Handle space(H5Screate_simple(4, dims, max_dims), H5Sclose);
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(properties.get(), 4, chunk);
  if (deflate_level > 0) H5Pset_deflate(properties.get(), static_cast<unsigned>(deflate_level));
  dataset_ = Handle(Check(H5Dcreate2(parent, name.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT,
                                     properties.get(), H5P_DEFAULT),
                          file, "cannot create dataset " + name),
                    H5Dclose);
}

void FrameStack::Append(const uint8_t* pixels) {
  const hsize_t new_dims[4] = {count_ + 1, static_cast<hsize_t>(height_),
                               static_cast<hsize_t>(width_), static_cast<hsize_t>(channels_)};
  Check(H5Dset_extent(dataset_.get(), new_dims), file_, "cannot extend the frame stack", 0);
  Handle space(H5Dget_space(dataset_.get()), H5Sclose);
  const hsize_t start[4] = {count_, 0, 0, 0};
  const hsize_t count[4] = {1, new_dims[1], new_dims[2], new_dims[3]};
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memory(H5Screate_simple(4, count, nullptr), H5Sclose);
  Check(H5Dwrite(dataset_.get(), H5T_NATIVE_UINT8, memory.get(), space.get(), H5P_DEFAULT, pixels),
        file_, "cannot write a frame", 0);
  ++count_;
}

std::vector<hsize_t> Shape(hid_t parent, const std::string& name, const std::string& file) {
  return DatasetShape(OpenDataset(parent, name, file).get());
}

void ReadFrame(hid_t parent, const std::string& name, hsize_t index, int height, int width,
               int channels, uint8_t* pixels, const std::string& file) {
  const Handle dataset = OpenDataset(parent, name, file);
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  hsize_t dims[4] = {0, 0, 0, 0};
  if (H5Sget_simple_extent_ndims(space.get()) != 4)
    Fail(file, name + " is not an image stack [N, H, W, C]");
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (index >= dims[0]) Fail(file, name + ": frame " + std::to_string(index) + " out of range");
  if (dims[1] != static_cast<hsize_t>(height) || dims[2] != static_cast<hsize_t>(width) ||
      dims[3] != static_cast<hsize_t>(channels)) {
    Fail(file, name + " holds " + std::to_string(dims[2]) + "x" + std::to_string(dims[1]) + "x" +
                   std::to_string(dims[3]) + " frames, the file's attributes say " +
                   std::to_string(width) + "x" + std::to_string(height) + "x" +
                   std::to_string(channels));
  }
  const hsize_t start[4] = {index, 0, 0, 0};
  const hsize_t count[4] = {1, dims[1], dims[2], dims[3]};
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memory(H5Screate_simple(4, count, nullptr), H5Sclose);
  Check(H5Dread(dataset.get(), H5T_NATIVE_UINT8, memory.get(), space.get(), H5P_DEFAULT, pixels),
        file, "cannot read a frame of " + name, 0);
}

}  // namespace idvo::h5
