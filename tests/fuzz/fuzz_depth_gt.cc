// The depth ground-truth cache (evaluate::ReadDepthGroundTruth): the sparse .h5 form written by
// `evaluate depth --export-gt`, and the dense .npy form with a file list of as many names as
// the array has maps (up to 64).

#include "evaluate/depth_evaluation.h"
#include "evaluate/npy.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto check = [](const evaluate::DepthGroundTruth& gt) {
    if (gt.maps.size() != gt.names.size() || gt.missing.size() != gt.names.size())
      throw std::logic_error("a cache whose maps, names and missing flags disagree in number");
    for (const evaluate::SparseDepth& m : gt.maps) {
      if (m.pixels.size() != m.values.size())
        throw std::logic_error("a sparse map with pixels and values of other lengths");
      for (int32_t p : m.pixels) {
        if (p < 0 || static_cast<int64_t>(p) >= static_cast<int64_t>(m.width) * m.height)
          throw std::logic_error("a sparse map pixel outside its map");
      }
    }
  };
  const std::string h5 = fuzz::WriteInput("gt.h5", bytes);
  fuzz::RunReader([&] { check(evaluate::ReadDepthGroundTruth(h5)); });
  const std::string npy = fuzz::WriteInput("gt.npy", bytes);
  size_t maps = 1;
  try {
    const evaluate::NpyHeader header = evaluate::ReadNpyHeader(npy);
    if (!header.shape.empty()) maps = std::min<size_t>(header.shape[0], 64);
  } catch (const InputError&) {
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < maps; ++i) names.push_back("image " + std::to_string(i));
  fuzz::RunReader([&] { check(evaluate::ReadDepthGroundTruth(npy, names)); });
  return 0;
}
