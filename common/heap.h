#pragma once

namespace idvo {

// A first touch of a fresh page costs a fault, ~10 us each on a virtual machine: the
// evaluation of KITTI 00 touches ~6 MB of new heap, ~1300 faults, more than half its time, and
// `evaluate depth` on the Eigen split ~300 MB. So the heap grows in 32 MiB steps, blocks up to
// 32 MiB come from it (and are reused once freed, not unmapped and faulted in again), and its
// first step asks for transparent huge pages: one fault per 2 MiB where the kernel grants them
// (THP "madvise" or "always"; nothing changes where it is "never"). The binaries handed over
// to also get glibc's hugetlb tunable (cli/handover.h), which extends that to the whole heap.
// IDVO_NO_HUGE_HEAP=1 leaves glibc's defaults. Call first thing in main().
void PrepareHeap();

}  // namespace idvo
