// Depth predictions (evaluate::ReadDepthPredictions): an .npy or .h5 array of N x H x W maps
// (also N x 1 x H x W and N x H x W x 1), as depth or disparity, with a file list of as many
// names as the array's first dimension (up to 64).

#include "evaluate/depth_evaluation.h"
#include "evaluate/npy.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const bool hdf5 = size >= 8 && std::memcmp(data, "\x89HDF\r\n\x1a\n", 8) == 0;
  const std::string path = fuzz::WriteInput(hdf5 ? "pred.h5" : "pred.npy", bytes);
  size_t maps = 1;
  if (!hdf5) {
    try {
      const evaluate::NpyHeader header = evaluate::ReadNpyHeader(path);
      if (!header.shape.empty()) maps = std::min<size_t>(header.shape[0], 64);
    } catch (const InputError&) {
    }
  } else {
    maps = 2;  // the h5 seeds hold two maps
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < maps; ++i) names.push_back("image " + std::to_string(i));
  const uint32_t bits = fuzz::OptionBits(data, size);
  const bool disparity = bits & 1, keep = (bits >> 1) & 1;
  fuzz::RunReader([&] {
    const std::vector<cv::Mat> m = evaluate::ReadDepthPredictions(path, names, disparity, keep);
    if (m.size() != names.size()) throw std::logic_error("not one prediction per name");
  });
  return 0;
}
