// The k-d decomposition of the volume's cells into near-cubic bricks, and the visibility
// order of those bricks from an eye (exact for disjoint convex boxes).
#pragma once
#include <vector>

#include "core/Camera.h"
#include "core/Volume.h"

namespace br {

struct Decomposition {
  struct Node {
    int axis = -1;               // split axis, -1 for a leaf
    int64_t split = 0;           // cell index of the split plane
    int lower = -1, upper = -1;  // children (node indices)
    int brick = -1;              // leaf: brick index
  };
  std::vector<Box3i> bricks;  // owned cells per brick, index = brick id
  std::vector<Node> nodes;    // nodes[0] is the root
  // Ranks own consecutive bricks: rank r holds bricks [r * perRank, (r + 1) * perRank), and
  // rankBoxes[r] (their union, a box of the tree) is what it reads.
  int perRank = 1;
  std::vector<Box3i> rankBoxes;
  int rankOf(int brick) const { return brick / perRank; }
};

// Splits info.cells() into `count` bricks by recursive bisection of the longest axis (in world
// units), dividing the brick count as evenly as possible. Throws UsageError when the volume
// has fewer cells than bricks along what can be split.
Decomposition kdDecompose(const VolumeInfo& info, int count);

// `ranks` boxes, each split into `perRank` bricks (first the ranks, then within each rank), so
// that a rank's bricks form one subtree and the ranks' boxes are convex and disjoint.
Decomposition kdDecompose(const VolumeInfo& info, int ranks, int perRank);

// Ranks front to back, from the bricks' visibility order (a rank's bricks are contiguous in it).
std::vector<int> rankOrder(const Decomposition& d, const std::vector<int>& brickOrder);

// Brick ids front to back as seen by the camera.
std::vector<int> visibilityOrder(const Decomposition& d, const VolumeInfo& info, const Camera& cam);

}  // namespace br
