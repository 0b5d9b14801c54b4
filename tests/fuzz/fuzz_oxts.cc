// OXTS packets, oxts/data/%010d.txt (ingest::ReadOxtsPacket, ParseOxtsPacket), and the
// devkit's pose conversion of what was read (ingest::OxtsToPoses).

#include "ingest/kitti_raw.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string path = fuzz::WriteInput("0000000000.txt", bytes);
  fuzz::RunReader([&] {
    const ingest::OxtsPacket p = ingest::ReadOxtsPacket(path);
    ingest::OxtsToPoses({p, p});
    ingest::FormatOxtsPacket(p);
  });
  fuzz::RunReader([&] { ingest::ParseOxtsPacket(bytes, "packet"); });
  return 0;
}
