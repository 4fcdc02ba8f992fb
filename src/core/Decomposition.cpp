#include "core/Decomposition.h"

#include <string>

#include "core/Error.h"

namespace br {
namespace {

int build(Decomposition& d, const VolumeInfo& info, const Box3i& cells, int count) {
  int id = int(d.nodes.size());
  d.nodes.emplace_back();
  if (count == 1) {
    d.nodes[id].brick = int(d.bricks.size());
    d.bricks.push_back(cells);
    return id;
  }
  // Split the axis that is longest in world units among those with at least two cells, so
  // bricks stay close to cubes.
  int axis = -1;
  double best = -1;
  for (int a = 0; a < 3; ++a) {
    int64_t n = cells.hi[a] - cells.lo[a];
    double len = double(n) * info.spacing[a];
    if (n >= 2 && len > best) best = len, axis = a;
  }
  if (axis < 0)
    throw UsageError("the volume has too few cells to split into " + std::to_string(count) +
                     " bricks");
  int lowerCount = count / 2, upperCount = count - lowerCount;
  int64_t n = cells.hi[axis] - cells.lo[axis];
  int64_t cut = cells.lo[axis] + (n * lowerCount) / count;
  if (cut <= cells.lo[axis]) cut = cells.lo[axis] + 1;
  if (cut >= cells.hi[axis]) cut = cells.hi[axis] - 1;
  Box3i lo = cells, hi = cells;
  lo.hi[axis] = cut;
  hi.lo[axis] = cut;
  if (lo.count() < lowerCount || hi.count() < upperCount)
    throw UsageError("the volume has too few cells to split into " + std::to_string(count) +
                     " bricks");
  d.nodes[id].axis = axis;
  d.nodes[id].split = cut;
  int l = build(d, info, lo, lowerCount);
  int u = build(d, info, hi, upperCount);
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
  if (count < 1) throw UsageError("the number of bricks must be at least 1");
  Decomposition d;
  Box3i all{{0, 0, 0}, info.cells()};
  if (all.count() < count)
    throw UsageError("the volume has " + std::to_string(all.count()) + " cells, fewer than the " +
                     std::to_string(count) + " bricks asked for");
  build(d, info, all, count);
  return d;
}

std::vector<int> visibilityOrder(const Decomposition& d, const VolumeInfo& info, const Camera& cam) {
  std::vector<int> out;
  out.reserve(d.bricks.size());
  if (!d.nodes.empty()) order(d, info, cam, 0, out);
  return out;
}

}  // namespace br
