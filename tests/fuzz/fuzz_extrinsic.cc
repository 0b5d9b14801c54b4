// Extrinsics (evaluate::ParseExtrinsic): the input as the flag's text (12 numbers), and the
// input as a KITTI calib file read through FILE:KEY (Tr, P0, and the first key of the file).

#include "evaluate/pose_import.h"
#include "tests/fuzz/fuzz_support.h"

#include <algorithm>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // As flag text: a colon would make it FILE:KEY naming any file on this machine, so the text
  // form is fuzzed without colons (the FILE:KEY form below names the scratch file).
  std::string spec(bytes.substr(0, 4096));
  std::replace(spec.begin(), spec.end(), ':', ' ');
  while (!spec.empty() && (spec.back() == '\n' || spec.back() == '\r')) spec.pop_back();
  fuzz::RunReader([&] { evaluate::ParseExtrinsic(spec); });
  const std::string path = fuzz::WriteInput("calib.txt", bytes);
  std::string first_key(bytes.substr(0, std::min<size_t>(bytes.find(':'), 64)));
  for (const std::string& key : {std::string("Tr"), std::string("P0"), first_key}) {
    fuzz::RunReader([&] { evaluate::ParseExtrinsic(path + ":" + key); });
  }
  return 0;
}
