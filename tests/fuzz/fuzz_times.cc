// KITTI odometry times.txt (evaluate::ReadTimes, ingest::ReadOdometryTimes).

#include "evaluate/trajectory_io.h"
#include "ingest/kitti_dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("times.txt", data, size);
  fuzz::RunReader([&] {
    const std::vector<double> times = evaluate::ReadTimes(path);
    for (size_t i = 1; i < times.size(); ++i) {
      if (!(times[i] > times[i - 1])) throw std::logic_error("times accepted that do not increase");
    }
  });
  fuzz::RunReader([&] { ingest::ReadOdometryTimes(path); });
  return 0;
}
