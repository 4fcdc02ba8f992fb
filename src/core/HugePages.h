// Transparent huge pages for the large buffers compositing reuses frame after frame.
#pragma once
#include <cstddef>
#include <cstdint>
#ifdef __linux__
#include <sys/mman.h>
#endif

namespace br {

// Asks the kernel to back the 2 MiB-aligned part of [data, data + bytes) with huge pages (Linux
// madvise(MADV_HUGEPAGE); where transparent huge pages are off or "never", or elsewhere, nothing
// happens). A fresh 4 KiB page costs a fault of ~5 us or more on this VM: first writes of a
// 15 MB buffer took 53-87 ms without, 11-46 ms with (at load 5, docs/perf.md).
inline void adviseHugePages(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data, (void)bytes;
#endif
}

// How many buffers this thread has grown: a buffer that grows is a fresh allocation whose pages
// its first writes fault in, at a cost no later use of it pays (a 10 MB receive buffer grown in a
// P = 2 reduce frame doubled that frame's compositing work, 5 -> 11 ms); so is the first write
// of room a buffer reserved earlier (PartialImage::reset). The cost ledger marks an
// operation during which one grew (OpSample::grew), and the calibration leaves it out of its fit.
inline uint64_t& buffersGrown() {
  static thread_local uint64_t n = 0;
  return n;
}

// The buffer [data, data + bytes) was just allocated to grow: advised for huge pages and counted.
inline void adviseGrownBuffer(void* data, size_t bytes) {
  ++buffersGrown();
  adviseHugePages(data, bytes);
}

}  // namespace br
