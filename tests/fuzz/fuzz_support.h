#pragma once

// Helpers shared by the fuzz targets of tests/fuzz (issue 17: every parser fuzzed).
//
// A target's contract: any input ends in success or an idvo::InputError. Only InputError is
// caught (RunReader); any other exception escapes LLVMFuzzerTestOneInput, which libFuzzer (and
// replay_main.cc) report as a crash, since an "internal error" on bad input is a bug.
//
// Readers that take a path read the fuzzer's bytes from one scratch folder per process under
// $TMPDIR (idvo-fuzz-<pid>), whose files are rewritten for every input and removed at exit.

#include "common/child_process.h"
#include "common/error.h"
#include "common/log.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

namespace idvo::fuzz {

// The targets' HDF5 and checkpoint probes fork (common/child_process.h, SetProbeStart), set once
// at start-up in every target that includes this header.
[[maybe_unused]] inline const bool kFuzzTargetsForkProbes =
    (SetProbeStart(ProbeStart::kFork), true);

// Inputs above this size are ignored (each input's work stays bounded; scripts/fuzz.sh also
// passes -max_len).
inline constexpr size_t kMaxInputBytes = size_t{1} << 20;

inline bool TooLarge(size_t size) { return size > kMaxInputBytes; }

// The per-process scratch folder, created on first use and removed at normal exit.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string base = (tmp != nullptr && *tmp != '\0') ? tmp : "/tmp";
    std::string path = base + "/idvo-fuzz-" + std::to_string(static_cast<long>(::getpid()));
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
    std::filesystem::create_directories(path);
    // Warnings of the readers would flood the fuzzer's output; errors still come as exceptions.
    SetLogLevel(LogLevel::kQuiet);
    static const std::string to_remove = path;
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(to_remove, ignored);
    });
    return path;
  }();
  return dir;
}

// Writes `content` to `path` (replacing it); aborts if the scratch file cannot be written (a
// broken harness, not a finding).
inline void WriteWhole(const std::string& path, std::string_view content) {
  // A fresh file each time: on ext4, truncating and rewriting a file flushes it to the disk at
  // close (auto_da_alloc), which made each input wait for the disk.
  ::unlink(path.c_str());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    std::abort();
  }
  if (!content.empty() && std::fwrite(content.data(), 1, content.size(), f) != content.size()) {
    std::perror(path.c_str());
    std::abort();
  }
  std::fclose(f);
}

// The scratch file `name` holding `content`; returns its path.
inline std::string WriteInput(const std::string& name, std::string_view content) {
  const std::string path = ScratchDir() + "/" + name;
  WriteWhole(path, content);
  return path;
}
inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  return WriteInput(name, std::string_view(reinterpret_cast<const char*>(data), size));
}

// An empty scratch folder `name` (its previous content removed); returns its path.
inline std::string FreshDir(const std::string& name) {
  const std::string path = ScratchDir() + "/" + name;
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
  std::filesystem::create_directories(path);
  return path;
}

// Multi-file inputs (a snippet folder, a calibration day): a line "=== NAME" starts the file
// NAME, the lines up to the next such line are its content (bytes before the first are
// dropped). NAME is kept only when it is a plain file name (no '/', no NUL, not "." or "..",
// at most 64 bytes); at most `max_files` files.
struct NamedFile {
  std::string name;
  std::string content;
};

inline std::vector<NamedFile> SplitFiles(std::string_view data, size_t max_files) {
  std::vector<NamedFile> files;
  NamedFile* current = nullptr;
  NamedFile dropped;
  size_t pos = 0;
  while (pos < data.size()) {
    size_t end = data.find('\n', pos);
    const bool last = end == std::string_view::npos;
    if (last) end = data.size();
    const std::string_view line = data.substr(pos, end - pos);
    if (line.substr(0, 4) == "=== ") {
      std::string name(line.substr(4));
      if (!name.empty() && name.back() == '\r') name.pop_back();
      const bool plain = !name.empty() && name.size() <= 64 && name != "." && name != ".." &&
                         name.find('/') == std::string::npos &&
                         name.find('\0') == std::string::npos;
      if (plain && files.size() < max_files) {
        files.push_back({name, ""});
        current = &files.back();
      } else {
        current = &dropped;
      }
    } else if (current != nullptr) {
      current->content.append(line);
      if (!last) current->content.push_back('\n');
    }
    pos = last ? data.size() : end + 1;
  }
  return files;
}

// Writes SplitFiles' files into the fresh scratch folder `dir_name`; returns its path.
inline std::string WriteFiles(const std::string& dir_name, const std::vector<NamedFile>& files) {
  const std::string dir = FreshDir(dir_name);
  for (const NamedFile& f : files) WriteWhole(dir + "/" + f.name, f.content);
  return dir;
}

// With IDVO_FUZZ_VERBOSE set, RunReader prints each reader's outcome (to see which seeds
// parse, e.g. `IDVO_FUZZ_VERBOSE=1 idvo_fuzz_replay_png corpus/png`).
inline bool Verbose() {
  static const bool verbose = std::getenv("IDVO_FUZZ_VERBOSE") != nullptr;
  return verbose;
}

// Runs one reader: success and InputError are fine; anything else escapes.
template <typename Fn>
void RunReader(Fn&& fn) {
  try {
    fn();
    if (Verbose()) std::fprintf(stderr, "  ok\n");
  } catch (const InputError& e) {
    if (Verbose()) std::fprintf(stderr, "  InputError: %.300s\n", e.what());
  }
}

// A few bits of the input that pick a reader's options (so options are fuzzed too without a
// header that would make real files invalid seeds): a hash of the last bytes.
inline uint32_t OptionBits(const uint8_t* data, size_t size) {
  uint32_t h = 2166136261u;
  for (size_t i = size > 8 ? size - 8 : 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  return h;
}

}  // namespace idvo::fuzz
