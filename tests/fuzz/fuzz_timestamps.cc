// KITTI raw timestamps.txt (ingest::ReadKittiTimestamps) and single stamps
// (ingest::ParseKittiTimestamp, which must round-trip through FormatKittiTimestamp).

#include "ingest/kitti_raw.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string path = fuzz::WriteInput("timestamps.txt", bytes);
  fuzz::RunReader([&] {
    const std::vector<ingest::TimestampNs> stamps = ingest::ReadKittiTimestamps(path);
    ingest::SecondsFromStart(stamps);
  });
  const std::string_view first = bytes.substr(0, bytes.find('\n'));
  ingest::TimestampNs ns = 0;
  if (ingest::ParseKittiTimestamp(first, &ns)) {
    ingest::TimestampNs again = 0;
    if (!ingest::ParseKittiTimestamp(ingest::FormatKittiTimestamp(ns), &again) || again != ns)
      throw std::logic_error("a parsed timestamp does not round-trip through its KITTI form");
  }
  return 0;
}
