// Value min/max per macrocell of a brick, and per frame which macrocells the transfer function
// can make visible; rays jump over the others without changing a single sample's result.
#pragma once
#include <cstdint>
#include <vector>

#include "render/Brick.h"

namespace br {

struct OpacityRangeQuery;

class MacrocellGrid {
 public:
  static constexpr int kCellsPerMacrocell = 8;
  MacrocellGrid() = default;
  MacrocellGrid(const Brick& b, const VolumeInfo& info);

  // Marks macrocells whose value range can produce non-zero opacity. `uScale, uBias` map stored
  // values to u (then clamped to [0,1]); `q` answers max table opacity over an index range.
  void classify(float uScale, float uBias, const OpacityRangeQuery& q);

  Vec3i counts;                   // macrocells per axis
  std::vector<float> minV, maxV;  // stored-value units; NaN-free (cells of only NaN: min > max)
  // Per frame: 0 where the transfer function makes the macrocell transparent; elsewhere the
  // chessboard distance to the nearest such macrocell (at most kFar), so that every macrocell
  // less than active[i] macrocells away on each axis may contribute too: a ray jumps across them.
  std::vector<uint8_t> active;
  static constexpr uint8_t kFar = 255;
  // Per frame: the macrocells [lo, hi) that hold every inactive one (empty when none is).
  Box3i inactive;

 private:
  void markReach();
};

// Maximum of the classified table's opacity over index ranges in O(1) (a sparse table).
struct OpacityRangeQuery {
  explicit OpacityRangeQuery(const std::vector<float>& alpha);
  float max(int lo, int hi) const;  // inclusive
  std::vector<std::vector<float>> levels;
};

}  // namespace br
