// KITTI raw calibration (ingest::ReadRawCalibration on a day folder): the input holds the three
// files, each started by a line "=== NAME" (calib_cam_to_cam.txt, calib_velo_to_cam.txt,
// calib_imu_to_velo.txt); each file alone also goes through ingest::ParseKeyValueFile.

#include "ingest/kitti_calibration.h"
#include "ingest/kitti_text.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::vector<fuzz::NamedFile> files = fuzz::SplitFiles(bytes, 4);
  const std::string day = fuzz::WriteFiles("2011_09_26", files);
  fuzz::RunReader([&] {
    const ingest::RawCalibration c = ingest::ReadRawCalibration(day);
    // The derived transforms the depth ground truth and the store use.
    c.RectFromVelo();
    c.RectFromImu();
    for (int cam = 0; cam < 4; ++cam) {
      c.RectCamFromRect(cam);
      c.Intrinsics(cam);
    }
  });
  for (const fuzz::NamedFile& f : files) {
    fuzz::RunReader([&] {
      const ingest::KeyValueFile kv = ingest::ParseKeyValueFile(f.content, f.name);
      for (const ingest::KeyValueEntry& e : kv.entries) {
        fuzz::RunReader([&] { kv.Numbers(e.key, 12); });
        kv.Text(e.key);
      }
    });
  }
  return 0;
}
