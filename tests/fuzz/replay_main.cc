// Replays a corpus through a fuzz target without libFuzzer (the gcc build and CI): every file of
// the folders (recursively, in name order) and files given on the command line goes to
// LLVMFuzzerTestOneInput once, as `fuzzer CORPUS_DIR -runs=0` would. An exception escaping the
// target (anything but the InputError it catches) fails the run, naming the input, and so does
// an input that runs longer than $IDVO_FUZZ_REPLAY_TIMEOUT seconds (default 10: a hang).
// LLVMFuzzerInitialize, where the target has one, runs first, as libFuzzer runs it.

#include <algorithm>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
// Optional, as in libFuzzer: called once before the first input when the target defines it.
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace fs = std::filesystem;

namespace {

const char* volatile g_current = nullptr;

void OnAlarm(int) {
  // Only async-signal-safe calls here.
  const char* what = "FAIL: input ran over the replay timeout (a hang): ";
  ssize_t ignored = ::write(2, what, std::strlen(what));
  if (g_current != nullptr) ignored = ::write(2, g_current, std::strlen(g_current));
  ignored = ::write(2, "\n", 1);
  (void)ignored;
  std::_Exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg = argv[i];
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg)) {
        if (entry.is_regular_file()) inputs.push_back(entry.path().string());
      }
    } else if (fs::is_regular_file(arg, ec)) {
      inputs.push_back(arg.string());
    } else {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (LLVMFuzzerInitialize != nullptr) LLVMFuzzerInitialize(&argc, &argv);
  const char* timeout_env = std::getenv("IDVO_FUZZ_REPLAY_TIMEOUT");
  const unsigned timeout_s =
      timeout_env != nullptr ? static_cast<unsigned>(std::atoi(timeout_env)) : 10;
  std::signal(SIGALRM, OnAlarm);
  size_t ran = 0, failed = 0;
  for (const std::string& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (std::getenv("IDVO_FUZZ_VERBOSE") != nullptr) std::fprintf(stderr, "%s\n", path.c_str());
    g_current = path.c_str();
    ::alarm(timeout_s);
    try {
      LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "FAIL %s: uncaught exception: %s\n", path.c_str(), e.what());
      ++failed;
    } catch (...) {
      std::fprintf(stderr, "FAIL %s: uncaught non-standard exception\n", path.c_str());
      ++failed;
    }
    ::alarm(0);
    ++ran;
  }
  std::printf("ran %zu inputs, %zu failed\n", ran, failed);
  if (ran == 0) {
    std::fprintf(stderr, "no inputs found\n");
    return 2;
  }
  return failed == 0 ? 0 : 1;
}
