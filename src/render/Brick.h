// A brick as the ray caster holds it: its owned cells, its stored values (owned + ghosts) in
// the input's own scalar type, and their value range.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "core/Volume.h"

namespace br {

struct Brick {
  int id = 0;
  Box3i owned;   // cells this brick samples (split space, see VolumeInfo::cells)
  Box3i stored;  // value indices held, x fastest
  Box3d world;   // world box of the owned cells; faces shared with neighbours match bit for bit
  ScalarType type = ScalarType::Float32;
  // Stored values plus kPad bytes so that 4-byte gathers of 1- and 2-byte values never read
  // past the allocation.
  static constexpr size_t kPad = 16;
  std::vector<std::byte> data;
  double minValue = 0, maxValue = 0;  // physical range of the stored values, NaN excluded
  bool hasValues = false;             // false when every stored value is NaN

  Vec3i storedSize() const { return stored.size(); }
  const std::byte* voxels() const { return data.data(); }
  void allocate() { data.assign(size_t(stored.count()) * scalarSize(type) + kPad, std::byte{0}); }
};

// Scans the stored values for their range (NaN ignored) in physical units.
void computeValueRange(Brick& b, const VolumeInfo& info);

}  // namespace br
