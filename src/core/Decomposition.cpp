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

// The ray's parameter interval inside box [lo, hi] (closed), as the kernel's slab test.
bool meets(const Ray& r, const Box3d& box) {
  double t0 = r.tmin, t1 = r.tmax;
  for (int a = 0; a < 3; ++a) {
    const double o = r.o[a], dd = r.d[a], pad = 1e-6 * (box.hi[a] - box.lo[a]);
    const double lo = box.lo[a] - pad, hi = box.hi[a] + pad;
    if (dd == 0) {
      if (o < lo || o > hi) return false;
      continue;
    }
    double ta = (lo - o) / dd, tb = (hi - o) / dd;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

}  // namespace

bool shareAPixelRay(const Box3d& a, const Box3d& b, const Camera& cam, const Rect& area) {
  if (area.empty()) return false;
  auto both = [&](int x, int y) {
    const Ray r = cam.ray(x + 0.5, y + 0.5);
    return meets(r, a) && meets(r, b);
  };
  // A coarse pass finds most shared rays fast; the full pass proves there are none.
  for (int step : {8, 1})
    for (int y = area.y0; y < area.y1; y += step)
      for (int x = area.x0; x < area.x1; x += step)
        if (both(x, y)) return true;
  return false;
}

std::vector<int> groupedVisibilityOrder(const Decomposition& d, const VolumeInfo& info,
                                        const Camera& cam, const std::vector<int>& kdOrder,
                                        const std::vector<Rect>& rects) {
  const size_t n = kdOrder.size();
  if (n > kMaxRegrouped) return kdOrder;
  // before[j]: positions i < j (in kdOrder) whose brick must stay in front of kdOrder[j].
  std::vector<std::vector<size_t>> before(n);
  for (size_t j = 0; j < n; ++j) {
    const int b = kdOrder[j];
    for (size_t i = 0; i < j; ++i) {
      const int f = kdOrder[i];
      if (d.rankOf(f) == d.rankOf(b)) {
        before[j].push_back(i);  // a rank's own bricks keep their order: it costs nothing
        continue;
      }
      const Rect overlap = rects[size_t(f)].intersect(rects[size_t(b)]);
      if (shareAPixelRay(cellsToWorld(info, d.bricks[size_t(f)]),
                         cellsToWorld(info, d.bricks[size_t(b)]), cam, overlap))
        before[j].push_back(i);
    }
  }
  std::vector<int> out;
  std::vector<char> placed(n, 0);
  int rank = n ? d.rankOf(kdOrder[0]) : 0;
  while (out.size() < n) {
    size_t pick = n, first = n;
    for (size_t j = 0; j < n && pick == n; ++j) {
      if (placed[j]) continue;
      bool ready =
          std::all_of(before[j].begin(), before[j].end(), [&](size_t i) { return placed[i]; });
      if (!ready) continue;
      if (first == n) first = j;
      if (d.rankOf(kdOrder[j]) == rank) pick = j;
    }
    if (pick == n) pick = first;  // the k-d order's first placeable brick always exists
    placed[pick] = 1;
    rank = d.rankOf(kdOrder[pick]);
    out.push_back(kdOrder[pick]);
  }
  return out;
}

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
  d.owner.resize(d.bricks.size());
  for (size_t b = 0; b < d.bricks.size(); ++b) d.owner[b] = int(b) / perRank;
  return d;
}

Decomposition spreadDecompose(const VolumeInfo& info, int ranks, int perRank) {
  if (ranks < 1 || perRank < 1) throw UsageError("the number of bricks must be at least 1");
  Decomposition d = kdDecompose(info, ranks * perRank, 1);
  d.perRank = perRank;
  d.rankBoxes.clear();
  const size_t n = d.bricks.size();
  // Position of each brick along each axis: the rank of its lower face among all lower faces.
  std::vector<int64_t> diagonal(n, 0);
  for (int a = 0; a < 3; ++a) {
    std::vector<int64_t> faces;
    for (const Box3i& b : d.bricks) faces.push_back(b.lo[a]);
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    for (size_t b = 0; b < n; ++b)
      diagonal[b] +=
          std::lower_bound(faces.begin(), faces.end(), d.bricks[b].lo[a]) - faces.begin();
  }
  d.owner.resize(n);
  std::vector<int> count(size_t(ranks), 0);
  for (size_t b = 0; b < n; ++b) ++count[size_t(d.owner[b] = int(diagonal[b] % ranks))];
  // Even out: a rank over its share gives its last bricks to the ranks under theirs, in turn.
  for (size_t b = n; b-- > 0;) {
    int& r = d.owner[b];
    if (count[size_t(r)] <= perRank) continue;
    int to = int(std::find_if(count.begin(), count.end(), [&](int c) { return c < perRank; }) -
                 count.begin());
    --count[size_t(r)], ++count[size_t(to)], r = to;
  }
  return d;
}

std::vector<int> rankOrder(const Decomposition& d, const std::vector<int>& brickOrder) {
  std::vector<int> out;
  for (const Fragment& f : fragmentsInOrder(d, brickOrder)) out.push_back(f.rank);
  return out;
}

std::vector<Fragment> fragmentsInOrder(const Decomposition& d, const std::vector<int>& brickOrder) {
  std::vector<Fragment> out;
  for (int b : brickOrder) {
    const int r = d.rankOf(b);
    if (out.empty() || out.back().rank != r) out.push_back({r, {}});
    out.back().bricks.push_back(b);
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
