// The HDF5 training store (dataset::SnippetStore: open, validate the layout, read one window's
// frames and depth) and the leakage guard's reader of it (dataset::ReadStoreFrames).

#include "dataset/leakage.h"
#include "dataset/store.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("store.h5", data, size);
  fuzz::RunReader([&] {
    const dataset::SnippetStore store(path);
    if (store.snippets().empty()) return;
    // One window, as the sampler reads it: every frame, and the depth where the shot has it.
    const auto [shot, first] = store.snippets().front();
    for (int k = 0; k < store.window(); ++k) {
      fuzz::RunReader([&, shot = shot, first = first] {
        const cv::Mat frame = store.ReadFrame(shot, first + static_cast<size_t>(k));
        if (frame.rows != store.height() || frame.cols != store.width())
          throw std::logic_error("a frame of another size than the store's");
      });
      if (store.has_depth(shot)) {
        fuzz::RunReader([&, shot = shot, first = first] {
          store.ReadDepth(shot, first + static_cast<size_t>(k));
        });
      }
    }
  });
  fuzz::RunReader([&] { dataset::ReadStoreFrames(path); });
  return 0;
}
