// A brick as the ray caster holds it: its owned cells, its stored values (owned + ghosts) in
// the input's own scalar type, and their value range.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "core/Volume.h"

namespace br {

// Memory for large arrays (brick values): 2 MiB-aligned and advised for transparent huge pages
// when at least 4 MiB, as numpy does for large arrays. On the 2-core VM of docs/perf.md, reading
// 1 GiB from the page cache into freshly zeroed 4 KiB pages took 1.5 s (0.15 s into the same
// pages a second time), into huge pages 0.17 s; fewer TLB misses help the gathers of the
// ray caster too. Small arrays come from malloc.
void* allocateLarge(size_t bytes);
void freeLarge(void* p);
template <typename T>
struct LargeAllocator {
  using value_type = T;
  LargeAllocator() = default;
  template <typename U>
  LargeAllocator(const LargeAllocator<U>&) {}
  T* allocate(size_t n) { return static_cast<T*>(allocateLarge(n * sizeof(T))); }
  void deallocate(T* p, size_t) { freeLarge(p); }
  friend bool operator==(const LargeAllocator&, const LargeAllocator&) { return true; }
};

struct Brick {
  int id = 0;
  Box3i owned;   // cells this brick samples (split space, see VolumeInfo::cells)
  Box3i stored;  // value indices held, x fastest
  Box3d world;   // world box of the owned cells; faces shared with neighbours match bit for bit
  ScalarType type = ScalarType::Float32;
  // Stored values plus kPad bytes so that 4-byte gathers of 1- and 2-byte values never read
  // past the allocation.
  static constexpr size_t kPad = 16;
  std::vector<std::byte, LargeAllocator<std::byte>> data;
  double minValue = 0, maxValue = 0;  // physical range of the stored values, NaN excluded
  bool hasValues = false;             // false when every stored value is NaN

  const std::byte* voxels() const { return data.data(); }
  void allocate() { data.assign(size_t(stored.count()) * scalarSize(type) + kPad, std::byte{0}); }
};

// Scans the stored values for their range (NaN ignored) in physical units.
void computeValueRange(Brick& b, const VolumeInfo& info);

}  // namespace br
