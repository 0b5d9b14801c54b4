// PNG images (image::ReadPngColor, ReadPngUnchanged: libpng behind image_io's reader) and the
// header-only size read of the depth ground truth (evaluate::PngSize).

#include "evaluate/depth_ground_truth.h"
#include "image/image_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("image.png", data, size);
  fuzz::RunReader([&] {
    const cv::Mat m = image::ReadPngColor(path);
    if (m.type() != CV_8UC3) throw std::logic_error("ReadPngColor gave another type than 8UC3");
  });
  fuzz::RunReader([&] { image::ReadPngUnchanged(path); });
  fuzz::RunReader([&] {
    const cv::Size s = evaluate::PngSize(path);
    if (s.width < 0 || s.height < 0) throw std::logic_error("PngSize gave a negative size");
  });
  return 0;
}
