// NumPy .npy arrays (evaluate/npy.h): ReadNpyFloat, and ReadNpyHeader + ReadNpyData as the
// depth evaluation streams them.

#include "evaluate/npy.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("array.npy", data, size);
  fuzz::RunReader([&] {
    const evaluate::NpyFloatArray a = evaluate::ReadNpyFloat(path);
    size_t n = 1;
    for (size_t d : a.shape) n *= d;
    if (n != a.values.size()) throw std::logic_error("values do not match the shape");
  });
  fuzz::RunReader([&] {
    const evaluate::NpyHeader h = evaluate::ReadNpyHeader(path);
    // The header was checked against the file's size, so count() values fit in memory.
    std::vector<float> out(h.count());
    evaluate::ReadNpyData(path, h, out.data());
  });
  return 0;
}
