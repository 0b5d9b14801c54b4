// The odometry benchmark's sequences/NN/calib.txt (ingest::ReadOdometryCalibration) and KITTI
// "key: values" files in general (ingest::ReadKeyValueFile).

#include "ingest/kitti_calibration.h"
#include "ingest/kitti_text.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("calib.txt", data, size);
  fuzz::RunReader([&] {
    const ingest::OdometryCalibration c = ingest::ReadOdometryCalibration(path);
    for (int cam = 0; cam < 4; ++cam) c.Intrinsics(cam);
  });
  fuzz::RunReader([&] {
    const ingest::KeyValueFile kv = ingest::ReadKeyValueFile(path);
    for (const ingest::KeyValueEntry& e : kv.entries) {
      if (kv.Find(e.key) == nullptr) throw std::logic_error("an entry Find does not find");
      fuzz::RunReader([&] { kv.Numbers(e.key, 12); });
      fuzz::RunReader([&] { kv.Numbers(e.key, 9); });
    }
    fuzz::RunReader([&] { kv.Numbers("Tr", 12); });
    fuzz::RunReader([&] { kv.Text("calib_time"); });
  });
  return 0;
}
