// SfMLearner 5-frame snippet folders (evaluate::ReadSnippetFolder): the input holds several
// files, each started by a line "=== NAME" (fuzz_support.h SplitFiles), e.g. "=== 000000.txt".

#include "evaluate/trajectory_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  if (fuzz::TooLarge(size)) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string folder = fuzz::WriteFiles("snippets", fuzz::SplitFiles(bytes, 16));
  fuzz::RunReader([&] {
    const evaluate::SnippetSet set = evaluate::ReadSnippetFolder(folder);
    for (const evaluate::Snippet& s : set.snippets) {
      if (s.timestamps_s.size() != s.first_from_cam.size())
        throw std::logic_error("snippet with a stamp count unlike its pose count");
    }
  });
  // A single file is no folder: refused.
  fuzz::RunReader([&] { evaluate::ReadSnippetFolder(fuzz::WriteInput("not_a_folder", bytes)); });
  return 0;
}
