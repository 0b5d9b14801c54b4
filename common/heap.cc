#include "common/heap.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

namespace idvo {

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

}  // namespace idvo
