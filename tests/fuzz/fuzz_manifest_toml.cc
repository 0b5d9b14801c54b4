// Batch manifests in TOML (cli::ReadManifestFile on a .toml file: toml11, then the JSON form).

#include "cli/manifest_file.h"
#include "evaluate/batch.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("manifest.toml", data, size);
  fuzz::RunReader([&] {
    const evaluate::Manifest m = cli::ReadManifestFile(path);
    m.Check();
  });
  return 0;
}
