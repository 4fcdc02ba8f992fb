#include "core/Decomposition.h"

#include <algorithm>
#include <string>

#include "core/Error.h"

namespace br {
namespace {

// Splits `cells` into `count` parts of `unit` bricks each. A part with unit > 1 is a rank's
// box, split again into its `unit` bricks, so a rank's bricks are one subtree and consecutive
// ids.
int build(Decomposition& d, const VolumeInfo& info, const Box3i& cells, int count, int unit) {
  if (count == 1 && unit > 1) {
    d.rankBoxes.push_back(cells);
    return build(d, info, cells, unit, 1);
  }
  int id = int(d.nodes.size());
  d.nodes.emplace_back();
  if (count == 1) {
    if (d.perRank == 1) d.rankBoxes.push_back(cells);  // one brick per rank: it is the rank's box
    d.nodes[id].brick = int(d.bricks.size());
    d.bricks.push_back(cells);
    return id;
  }
  // Prefer the axis that is longest in world units and an even split of the brick count, so
  // bricks stay close to cubes; fall back to other axes and uneven counts when the cells do
  // not allow it (a box with at least `count` cells always has some feasible split). Between
  // axes of equal length the slower one (z, then y) wins: a brick cut across z keeps whole rows,
  // so its values are one contiguous run of an x-fastest file (one large read per brick).
  int axes[3] = {2, 1, 0};
  std::stable_sort(axes, axes + 3, [&](int a, int b) {
    return double(cells.hi[a] - cells.lo[a]) * info.spacing[a] >
           double(cells.hi[b] - cells.lo[b]) * info.spacing[b];
  });
  int axis = -1, lowerCount = 0;
  int64_t cut = 0;
  for (int step = 0; step < count && axis < 0; ++step) {
    // Candidate lower counts by distance from count / 2: c, c+1, c-1, c+2, ...
    int half = count / 2;
    int lc = half + ((step % 2) ? (step + 1) / 2 : -(step / 2));
    if (lc < 1 || lc >= count) continue;
    for (int a : axes) {
      int64_t n = cells.hi[a] - cells.lo[a];
      if (n < 2) continue;
      int64_t c = cells.lo[a] + (n * lc + count / 2) / count;
      c = std::clamp(c, cells.lo[a] + 1, cells.hi[a] - 1);
      Box3i lo = cells, hi = cells;
      lo.hi[a] = c;
      hi.lo[a] = c;
      if (lo.count() >= int64_t(lc) * unit && hi.count() >= int64_t(count - lc) * unit) {
        axis = a, lowerCount = lc, cut = c;
        break;
      }
    }
  }
  if (axis < 0)
    throw UsageError("the volume has too few cells to split into " + std::to_string(count) +
                     " bricks");
  int upperCount = count - lowerCount;
  Box3i lo = cells, hi = cells;
  lo.hi[axis] = cut;
  hi.lo[axis] = cut;
  d.nodes[id].axis = axis;
  d.nodes[id].split = cut;
  int l = build(d, info, lo, lowerCount, unit);
  int u = build(d, info, hi, upperCount, unit);
  d.nodes[id].lower = l;
  d.nodes[id].upper = u;
  return id;
}

void order(const Decomposition& d, const VolumeInfo& info, const Camera& cam, int node,
           std::vector<int>& out) {
  const auto& n = d.nodes[size_t(node)];
  if (n.brick >= 0) {
    out.push_back(n.brick);
    return;
  }
  double plane = info.domain().lo[n.axis] + double(n.split) * info.spacing[n.axis];
  // Perspective: the half-space holding the eye is in front. Orthographic: the side the rays
  // enter first (the eye may be anywhere on the ray line).
  bool lowerFirst = cam.perspective ? cam.eye[n.axis] < plane : cam.forward[n.axis] > 0;
  order(d, info, cam, lowerFirst ? n.lower : n.upper, out);
  order(d, info, cam, lowerFirst ? n.upper : n.lower, out);
}

}  // namespace

Decomposition kdDecompose(const VolumeInfo& info, int count) {
  return kdDecompose(info, count, 1);
}

Decomposition kdDecompose(const VolumeInfo& info, int ranks, int perRank) {
  if (ranks < 1 || perRank < 1) throw UsageError("the number of bricks must be at least 1");
  Decomposition d;
  d.perRank = perRank;
  Box3i all{{0, 0, 0}, info.cells()};
  int64_t count = int64_t(ranks) * perRank;
  if (all.count() < count)
    throw UsageError("the volume has " + std::to_string(all.count()) + " cells, fewer than the " +
                     std::to_string(count) + " bricks asked for");
  build(d, info, all, ranks, perRank);
  return d;
}

std::vector<int> rankOrder(const Decomposition& d, const std::vector<int>& brickOrder) {
  std::vector<int> out;
  for (int b : brickOrder) {
    int r = b / d.perRank;
    if (out.empty() || out.back() != r) out.push_back(r);
  }
  return out;
}

std::vector<int> visibilityOrder(const Decomposition& d, const VolumeInfo& info,
                                 const Camera& cam) {
  std::vector<int> out;
  out.reserve(d.bricks.size());
  if (!d.nodes.empty()) order(d, info, cam, 0, out);
  return out;
}

}  // namespace br
