// The k-d decomposition of the volume's cells into near-cubic bricks, and the visibility
// order of those bricks from an eye (exact for disjoint convex boxes).
#pragma once
#include <vector>

#include "core/Camera.h"
#include "core/Image.h"
#include "core/Volume.h"

namespace br {

enum class BrickAssignment { Contiguous, Spread };

struct Decomposition {
  struct Node {
    int axis = -1;               // split axis, -1 for a leaf
    int64_t split = 0;           // cell index of the split plane
    int lower = -1, upper = -1;  // children (node indices)
    int brick = -1;              // leaf: brick index
  };
  std::vector<Box3i> bricks;  // owned cells per brick, index = brick id
  std::vector<Node> nodes;    // nodes[0] is the root
  int perRank = 1;
  // owner[b] is the rank that holds brick b. Contiguous decompositions give rank r the bricks
  // [r * perRank, (r + 1) * perRank), one subtree whose box rankBoxes[r] is convex; spread ones
  // give every rank bricks all over the volume (rankBoxes is then empty).
  std::vector<int> owner;
  std::vector<Box3i> rankBoxes;
  int rankOf(int brick) const { return owner[size_t(brick)]; }
};

// A maximal run of the visibility order whose bricks one rank holds: that rank composites the
// run in shared memory, and the compositors blend the runs as they blend ranks (design.md §5).
struct Fragment {
  int rank = 0;
  std::vector<int> bricks;  // front to back
};

// Splits info.cells() into `count` bricks by recursive bisection of the longest axis (in world
// units), dividing the brick count as evenly as possible. Throws UsageError when the volume
// has fewer cells than bricks along what can be split.
Decomposition kdDecompose(const VolumeInfo& info, int count);

// `ranks` boxes, each split into `perRank` bricks (first the ranks, then within each rank), so
// that a rank's bricks form one subtree and the ranks' boxes are convex and disjoint.
Decomposition kdDecompose(const VolumeInfo& info, int ranks, int perRank);

// `ranks * perRank` bricks of one k-d tree, dealt so that every rank's bricks spread over the
// volume: brick b goes to rank (i + j + k) mod ranks, (i, j, k) its position along each axis
// among the bricks' lower faces (a checkerboard on a 2 x 2 x 2 grid), then ranks with more than
// their share hand bricks to ranks with fewer, so each holds perRank. From any side a rank's
// bricks then sit at every depth and all over the screen (design.md §2).
Decomposition spreadDecompose(const VolumeInfo& info, int ranks, int perRank);

// Ranks front to back, from the bricks' visibility order (a rank's bricks are contiguous in it).
std::vector<int> rankOrder(const Decomposition& d, const std::vector<int>& brickOrder);

// The visibility order cut into maximal runs of one rank's bricks, front to back. A contiguous
// decomposition gives one fragment per rank (in rankOrder's order); a spread one more.
std::vector<Fragment> fragmentsInOrder(const Decomposition& d, const std::vector<int>& brickOrder);

// Brick ids front to back as seen by the camera.
std::vector<int> visibilityOrder(const Decomposition& d, const VolumeInfo& info, const Camera& cam);

// Whether the centre ray of some pixel of `area` meets both world boxes (each widened by a
// millionth of its size, so that no ray the kernel samples in both is missed). Two bricks no
// pixel's ray meets together never blend into one pixel, so their order is free.
bool shareAPixelRay(const Box3d& a, const Box3d& b, const Camera& cam, const Rect& area);

// A visibility order with as few changes of rank as the view allows (so fewer fragments): the
// bricks of `kdOrder` re-sorted so that only pairs sharing a pixel ray (shareAPixelRay over their
// rectangles' overlap) keep their k-d order, each step taking the first brick in k-d order of
// the current rank whose front bricks are all placed. Every pixel still sees its bricks front to
// back. Above kMaxRegrouped bricks the pair test costs too much and kdOrder is returned.
constexpr size_t kMaxRegrouped = 32;
std::vector<int> groupedVisibilityOrder(const Decomposition& d, const VolumeInfo& info,
                                        const Camera& cam, const std::vector<int>& kdOrder,
                                        const std::vector<Rect>& rects);

}  // namespace br
