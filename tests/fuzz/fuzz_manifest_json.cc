// Batch manifests in JSON (evaluate::ReadManifestJson, and cli::ReadManifestFile on a .json).

#include "cli/manifest_file.h"
#include "evaluate/batch.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("manifest.json", data, size);
  fuzz::RunReader([&] {
    const evaluate::Manifest m = evaluate::ReadManifestJson(path);
    m.Check();
    for (const evaluate::ManifestMethod& method : m.methods) {
      for (const std::string& run : evaluate::MethodRuns(m, method)) {
        for (const std::string& seq : m.sequences)
          evaluate::ExpandPattern(method.pattern, seq, run);
      }
    }
  });
  fuzz::RunReader([&] { cli::ReadManifestFile(path); });
  return 0;
}
