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

}  // namespace br
