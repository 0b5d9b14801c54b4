#include "evaluate/npy.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace idvo::evaluate {
namespace {

// The value of `key` in the header dict, e.g. 'descr': '<f4' -> "<f4" (quotes removed) or
// 'shape': (697, 128, 416) -> "(697, 128, 416)". A quote or parenthesis left open, or a key
// without a value, is a malformed header.
std::string HeaderValue(const std::string& header, const std::string& key,
                        const std::string& path) {
  const size_t at = header.find("'" + key + "'");
  if (at == std::string::npos) throw InputError(path, 0, "the .npy header has no '" + key + "'");
  const auto malformed = [&] {
    return InputError(path, 0, "malformed .npy header (the value of '" + key + "')");
  };
  size_t start = header.find(':', at);
  if (start == std::string::npos) throw malformed();
  ++start;
  while (start < header.size() && header[start] == ' ') ++start;
  if (start >= header.size()) throw malformed();
  if (header[start] == '\'') {
    const size_t end = header.find('\'', start + 1);
    if (end == std::string::npos) throw malformed();
    return header.substr(start + 1, end - start - 1);
  }
  if (header[start] == '(') {
    const size_t end = header.find(')', start);
    if (end == std::string::npos) throw malformed();
    return header.substr(start, end - start + 1);
  }
  const size_t end = header.find_first_of(",}", start);
  if (end == std::string::npos) throw malformed();
  return header.substr(start, end - start);
}

// The dimensions of a shape tuple "(a, b, c)", "(n,)" or "()" (a scalar). Each is a
// non-negative integer; their product, the number of values, must not exceed `max_values`, so
// that neither it nor its size in bytes wraps around.
std::vector<size_t> ParseShape(const std::string& shape, size_t max_values,
                               const std::string& path) {
  const auto malformed = [&](const std::string& why) {
    return InputError(path, 0, "malformed .npy shape " + shape.substr(0, 80) + " (" + why + ")");
  };
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')') {
    throw malformed("expected a tuple of integers");
  }
  // The items between the commas, spaces trimmed; "()" has none, "(5,)" one.
  std::vector<std::string> items;
  const std::string inner = shape.substr(1, shape.size() - 2);
  for (size_t start = 0; start <= inner.size();) {
    size_t end = inner.find(',', start);
    if (end == std::string::npos) end = inner.size();
    std::string item = inner.substr(start, end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    items.push_back(item);
    start = end + 1;
  }
  if (items.size() == 1 && items[0].empty()) items.clear();        // "()"
  if (items.size() > 1 && items.back().empty()) items.pop_back();  // "(5,)"
  std::vector<size_t> dims;
  size_t count = 1;
  for (const std::string& item : items) {
    int64_t dim = 0;
    if (!TryParseInt64(item, &dim) || dim < 0) throw malformed("expected non-negative integers");
    const auto d = static_cast<size_t>(dim);
    if (d != 0 && count > max_values / d) {
      throw malformed("more values than any file can hold");
    }
    count *= d;
    dims.push_back(d);
  }
  return dims;
}

}  // namespace

size_t NpyHeader::count() const {
  size_t n = 1;
  for (size_t d : shape) n *= d;
  return n;
}

NpyHeader ReadNpyHeader(const std::string& path) {
  CheckRegularFile(path);
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw InputError(path, 0, "cannot open");
  NoteInput(path);
  unsigned char prefix[12] = {};
  const size_t got = std::fread(prefix, 1, sizeof(prefix), file);
  if (got < 10 || std::memcmp(prefix, "\x93NUMPY", 6) != 0) {
    std::fclose(file);
    throw InputError(path, 0, "is not a NumPy .npy file (no \\x93NUMPY magic)");
  }
  const int major = prefix[6];
  size_t header_length = 0, offset = 0;
  if (major == 1) {
    header_length = prefix[8] | (static_cast<size_t>(prefix[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (got < 12) {
      std::fclose(file);
      throw InputError(path, 0, "truncated .npy header");
    }
    header_length = prefix[8] | (static_cast<size_t>(prefix[9]) << 8) |
                    (static_cast<size_t>(prefix[10]) << 16) |
                    (static_cast<size_t>(prefix[11]) << 24);
    offset = 12;
  } else {
    std::fclose(file);
    throw InputError(path, 0, "unsupported .npy format version " + std::to_string(major));
  }
  std::fseek(file, 0, SEEK_END);
  const long file_size = std::ftell(file);
  // The header's length comes from the file: checked against the file's size before it sizes
  // an allocation (4 bytes can claim 4 GB).
  if (file_size < 0 || offset + header_length > static_cast<size_t>(file_size)) {
    std::fclose(file);
    throw InputError(path, 0,
                     "truncated .npy header (it claims " + std::to_string(header_length) +
                         " bytes, the file holds " + std::to_string(std::max(0L, file_size)) + ")");
  }
  std::string header(header_length, '\0');
  std::fseek(file, static_cast<long>(offset), SEEK_SET);
  const size_t read = std::fread(header.data(), 1, header_length, file);
  std::fclose(file);
  if (read != header_length) throw InputError(path, 0, "truncated .npy header");
  NpyHeader h;
  h.dtype = HeaderValue(header, "descr", path);
  if (h.dtype != "<f4" && h.dtype != "<f8") {
    throw InputError(path, 0,
                     "has dtype '" + h.dtype + "', expected float32 '<f4' (or float64 '<f8')");
  }
  if (HeaderValue(header, "fortran_order", path).find("True") != std::string::npos) {
    throw InputError(path, 0, "is in Fortran order, expected C order (np.ascontiguousarray)");
  }
  h.data_offset = offset + header_length;
  const size_t element = h.dtype == "<f4" ? 4 : 8;
  const size_t available = static_cast<size_t>(std::max(0L, file_size)) -
                           std::min(static_cast<size_t>(std::max(0L, file_size)), h.data_offset);
  h.shape = ParseShape(HeaderValue(header, "shape", path), SIZE_MAX / element, path);
  if (available < h.count() * element) {
    throw InputError(path, 0,
                     "is truncated: the header promises " + std::to_string(h.count() * element) +
                         " data bytes, the file holds " + std::to_string(available));
  }
  return h;
}

void ReadNpyData(const std::string& path, const NpyHeader& header, float* out) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw InputError(path, 0, "cannot open");
  std::fseek(file, static_cast<long>(header.data_offset), SEEK_SET);
  const size_t n = header.count();
  size_t read = 0;
  if (header.dtype == "<f4") {
    read = std::fread(out, 4, n, file);
  } else {
    std::vector<double> chunk(1 << 16);
    while (read < n) {
      const size_t want = std::min(chunk.size(), n - read);
      const size_t got = std::fread(chunk.data(), 8, want, file);
      for (size_t i = 0; i < got; ++i) out[read + i] = static_cast<float>(chunk[i]);
      read += got;
      if (got < want) break;
    }
  }
  std::fclose(file);
  if (read != n) throw InputError(path, 0, "read error (the file changed or is truncated)");
}

NpyFloatArray ReadNpyFloat(const std::string& path) {
  const NpyHeader header = ReadNpyHeader(path);
  NpyFloatArray array;
  array.shape = header.shape;
  array.dtype = header.dtype;
  array.values.resize(header.count());
  ReadNpyData(path, header, array.values.data());
  return array;
}

namespace {

std::string NpyHeaderBytes(const std::vector<size_t>& shape) {
  std::string dims;
  for (size_t d : shape) dims += std::to_string(d) + ", ";
  if (shape.size() > 1) dims.resize(dims.size() - 2);
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Pad so that the data starts on a 64-byte boundary, ending the header with '\n'.
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(1);
  out += static_cast<char>(0);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  return out;
}

}  // namespace

void WriteNpyFloat(const std::string& path, const std::vector<size_t>& shape,
                   const std::vector<float>& values, Replace replace) {
  std::string out = NpyHeaderBytes(shape);
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  WriteFileAtomic(path, out, replace);
}

void WriteNpyFloatItems(const std::string& path, const std::vector<size_t>& shape,
                        const std::function<void(size_t, float*)>& fill, Replace replace) {
  StagedFile staged(path, replace);
  std::FILE* file = std::fopen(staged.temporary().c_str(), "wb");
  if (file == nullptr) throw InputError(path, 0, "cannot write");
  const std::string header = NpyHeaderBytes(shape);
  bool ok = std::fwrite(header.data(), 1, header.size(), file) == header.size();
  size_t item_size = 1;
  for (size_t k = 1; k < shape.size(); ++k) item_size *= shape[k];
  std::vector<float> item(item_size);
  const size_t items = shape.empty() ? 0 : shape[0];
  try {
    for (size_t i = 0; i < items && ok; ++i) {
      std::fill(item.begin(), item.end(), 0.0f);
      fill(i, item.data());
      ok = std::fwrite(item.data(), sizeof(float), item.size(), file) == item.size();
    }
  } catch (...) {
    std::fclose(file);
    throw;
  }
  ok = std::fflush(file) == 0 && ok;
  ok = std::fclose(file) == 0 && ok;
  if (!ok) throw InputError(path, 0, "write failed (disk full?)");
  staged.Commit();
}

}  // namespace idvo::evaluate
