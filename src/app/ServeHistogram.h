// The histogram of the data for brickray serve's transfer-function editor: each rank counts the
// values it owns (never a ghost, and a nodal value shared by two bricks only once) and the ranks
// sum their counts; the volume is never gathered.
#pragma once
#include <vector>

#include "app/Frame.h"

namespace br {

// This rank's counts of its owned values in `bins` equal bins over [lo, hi] (values outside are
// clamped into the end bins; NaN is not counted). Runs its loops in the caller's oneTBB arena.
std::vector<double> ownedValueCounts(const Scene& scene, int bins, double lo, double hi);

// The value indices brick `owned` (cells) owns: [lo, hi) per axis; for nodal data the last
// value of an axis belongs to the brick whose cells end there.
Box3i ownedValues(const VolumeInfo& info, const Box3i& ownedCells);

}  // namespace br
