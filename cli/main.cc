// `idvo`: the light binary (common + evaluate + the CLI, no OpenCV, HDF5, TBB, librsvg or
// LibTorch), so that `idvo evaluate pose` starts in milliseconds; every other command is
// handed over to idvo-data or idvo-model next to it (cli/handover.h).
#include "cli/cli.h"

#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <malloc.h>
#include <string>
#include <sys/mman.h>
#include <unistd.h>
#include <vector>

namespace {

// A first touch of a fresh page costs a fault, ~10 us each on a virtual machine: the
// evaluation of KITTI 00 touches ~6 MB of new heap, ~1300 faults, more than half its time.
// So the heap grows in 32 MiB steps, big blocks come from it (and are reused once freed, not
// unmapped), and it asks for transparent huge pages: one fault per 2 MiB where the kernel
// grants them (THP "madvise" or "always"; nothing changes where it is "never").
// IDVO_NO_HUGE_HEAP=1 leaves glibc's defaults.
void PrepareHeap() {
  if (std::getenv("IDVO_NO_HUGE_HEAP") != nullptr) return;
  constexpr size_t kMiB = size_t{1} << 20;
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(32 * kMiB));  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(256 * kMiB));
  mallopt(M_TOP_PAD, static_cast<int>(32 * kMiB));
  const auto before = reinterpret_cast<uintptr_t>(sbrk(0));
  void* volatile block = std::malloc(kMiB);  // the heap grows by it and the pad (volatile: a
  std::free(block);                          // malloc + free pair is otherwise elided)
  const auto after = reinterpret_cast<uintptr_t>(sbrk(0));
  constexpr uintptr_t kHuge = 2 * kMiB;
  const uintptr_t begin = (before + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = after & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace

int main(int argc, char** argv) {
  PrepareHeap();
  std::vector<std::string> args(argv + 1, argv + argc);
  return idvo::cli::RunCliWith(args, std::cout, std::cerr, nullptr);
}
