#pragma once

#include "common/file_io.h"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace idvo::evaluate {

// A NumPy .npy array of floats (what SfMLearner and monodepth2 write with np.save):
// little-endian float32 ('<f4') or float64 ('<f8', converted), C order, format versions 1-3.
struct NpyFloatArray {
  std::vector<size_t> shape;
  std::vector<float> values;  // row-major
  std::string dtype;          // as in the file: "<f4" or "<f8"
};

// Throws InputError naming the file: not an .npy file, another dtype ("expected float32
// '<f4'"), Fortran order, or fewer data bytes than the header promises (truncated).
NpyFloatArray ReadNpyFloat(const std::string& path);

// The header of an .npy file: shape, dtype ("<f4" or "<f8") and the byte offset of the data.
// Checks dtype, order and that the file holds all the data the header promises.
struct NpyHeader {
  std::vector<size_t> shape;
  std::string dtype;
  size_t data_offset = 0;
  size_t count() const;
};
NpyHeader ReadNpyHeader(const std::string& path);
// Reads the data of `header` as float32 into `out` (count() values), converting '<f8'.
void ReadNpyData(const std::string& path, const NpyHeader& header, float* out);

// Writes float32 '<f4' in C order (version 1.0 header), atomically.
void WriteNpyFloat(const std::string& path, const std::vector<size_t>& shape,
                   const std::vector<float>& values, Replace replace = Replace::kNever);
// The same, item by item along the first dimension: `fill(i, out)` writes the i-th item (the
// product of the other dimensions, zero-initialised) into `out`, so the whole array is never
// held in memory.
void WriteNpyFloatItems(const std::string& path, const std::vector<size_t>& shape,
                        const std::function<void(size_t, float*)>& fill,
                        Replace replace = Replace::kNever);

}  // namespace idvo::evaluate
