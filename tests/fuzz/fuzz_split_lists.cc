// Split lists: test_scenes_eigen.txt, test_files_eigen.txt, static_frames.txt
// (ingest::ReadSceneList, ReadImageList, ReadFrameList), odometry_to_raw.txt and drive lists
// (dataset::ReadOdometryToRaw, ReadDriveList). Every reader sees every input.

#include "dataset/leakage.h"
#include "ingest/kitti_raw.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("split.txt", data, size);
  fuzz::RunReader([&] { ingest::ReadSceneList(path); });
  fuzz::RunReader([&] {
    for (const ingest::ImageRef& ref : ingest::ReadImageList(path)) ingest::FormatImageRef(ref);
  });
  fuzz::RunReader([&] {
    for (const ingest::FrameRef& ref : ingest::ReadFrameList(path)) ingest::FormatFrameRef(ref);
  });
  fuzz::RunReader([&] {
    const dataset::OdometryToRaw map = dataset::ReadOdometryToRaw(path);
    dataset::StoreFrames none;
    std::vector<std::string> sequences;
    for (const auto& [seq, range] : map.sequences) {
      if (range.first > range.last) throw std::logic_error("a range with first > last accepted");
      sequences.push_back(seq);
    }
    dataset::OdometryOverlaps(none, map, sequences);
  });
  fuzz::RunReader([&] {
    for (const std::string& drive : dataset::ReadDriveList(path))
      dataset::DriveWithoutSuffix(drive);
  });
  return 0;
}
