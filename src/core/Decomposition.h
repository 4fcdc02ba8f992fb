// The k-d decomposition of the volume's cells into near-cubic bricks, and the visibility
// order of those bricks from an eye (exact for disjoint convex boxes).
#pragma once
#include <vector>

#include "core/Camera.h"
#include "core/Volume.h"

namespace br {

struct Decomposition {
  struct Node {
    int axis = -1;      // split axis, -1 for a leaf
    int64_t split = 0;  // cell index of the split plane
    int lower = -1, upper = -1;  // children (node indices)
    int brick = -1;     // leaf: brick index
  };
  std::vector<Box3i> bricks;  // owned cells per brick, index = brick id
  std::vector<Node> nodes;    // nodes[0] is the root
};

// Splits info.cells() into `count` bricks by recursive bisection of the longest axis (in world
// units), dividing the brick count as evenly as possible. Throws UsageError when the volume
// has fewer cells than bricks along what can be split.
Decomposition kdDecompose(const VolumeInfo& info, int count);

// Brick ids front to back as seen by the camera.
std::vector<int> visibilityOrder(const Decomposition& d, const VolumeInfo& info, const Camera& cam);

}  // namespace br
