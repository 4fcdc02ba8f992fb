// The k-d decomposition (exact partition, near-cubic bricks, visibility order checked against
// ray segments) and the volume geometry it is built on (domain, cells, storedBox, cellsToWorld).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/Decomposition.h"
#include "core/Error.h"

namespace br {
namespace {

VolumeInfo volume(Vec3i dims, Centering c = Centering::Nodal, Vec3 spacing = {1, 1, 1},
                  Vec3 origin = {0, 0, 0}) {
  VolumeInfo v;
  v.dims = dims;
  v.centering = c;
  v.spacing = spacing;
  v.origin = origin;
  return v;
}

// ------------------------------------------------------------------ Volume geometry

TEST(Volume, NodalDomainSpansTheGridPoints) {
  // 5 points, spacing 2, origin 1: points at 1,3,5,7,9 -> domain [1, 9], 4 cells.
  VolumeInfo v = volume({5, 3, 2}, Centering::Nodal, {2, 1, 0.5}, {1, 0, -1});
  Box3d d = v.domain();
  EXPECT_DOUBLE_EQ(d.lo.x, 1);
  EXPECT_DOUBLE_EQ(d.hi.x, 9);
  EXPECT_DOUBLE_EQ(d.hi.y, 2);
  EXPECT_DOUBLE_EQ(d.lo.z, -1);
  EXPECT_DOUBLE_EQ(d.hi.z, -0.5);
  EXPECT_EQ(v.cells(), (Vec3i{4, 2, 1}));
  EXPECT_DOUBLE_EQ(v.minSpacing(), 0.5);
}

TEST(Volume, ZonalDomainSpansTheCells) {
  // 4 cells of spacing 2 from origin 1: domain [1, 9]; cell centres at 2, 4, 6, 8.
  VolumeInfo v = volume({4, 3, 1}, Centering::Zonal, {2, 1, 1}, {1, 0, 0});
  Box3d d = v.domain();
  EXPECT_DOUBLE_EQ(d.lo.x, 1);
  EXPECT_DOUBLE_EQ(d.hi.x, 9);
  EXPECT_DOUBLE_EQ(d.hi.y, 3);
  EXPECT_DOUBLE_EQ(d.hi.z, 1);  // one zonal cell is one spacing thick
  EXPECT_EQ(v.cells(), (Vec3i{4, 3, 1}));
}

TEST(Volume, OneVoxelThickNodalAxisBecomesASlab) {
  // One nodal value at z = 3 with spacing 2: a slab one spacing thick centred on it, [2, 4].
  VolumeInfo v = volume({4, 4, 1}, Centering::Nodal, {1, 1, 2}, {0, 0, 3});
  Box3d d = v.domain();
  EXPECT_DOUBLE_EQ(d.lo.z, 2);
  EXPECT_DOUBLE_EQ(d.hi.z, 4);
  EXPECT_EQ(v.cells().z, 1);
  Box3d w = cellsToWorld(v, {{0, 0, 0}, v.cells()});
  EXPECT_DOUBLE_EQ(w.lo.z, 2);
  EXPECT_DOUBLE_EQ(w.hi.z, 4);
  // Its stored box still holds the single value.
  Box3i s = storedBox(v, {{0, 0, 0}, v.cells()}, 1);
  EXPECT_EQ(s.lo.z, 0);
  EXPECT_EQ(s.hi.z, 1);
}

TEST(Volume, CellsToWorldSharesFacesExactly) {
  VolumeInfo v = volume({97, 45, 33}, Centering::Zonal, {0.1, 0.3, 0.7}, {-1.3, 2.1, 0.01});
  Box3d a = cellsToWorld(v, {{0, 0, 0}, {41, 45, 33}});
  Box3d b = cellsToWorld(v, {{41, 0, 0}, {97, 45, 33}});
  EXPECT_EQ(a.hi.x, b.lo.x);  // bit for bit: both computed as lo + 41 * spacing
  Box3d all = cellsToWorld(v, {{0, 0, 0}, v.cells()});
  EXPECT_EQ(all.lo.x, v.domain().lo.x);
  EXPECT_EQ(all.hi.z, v.domain().hi.z);
}

// The value indices trilinear sampling touches for positions in cells [c0, c1) along one axis,
// and the ones central differences one spacing away touch as well: found by sweeping positions,
// independently of storedBox's formula. A sample belongs to the brick by its ray parameter, but
// the kernel computes its position in float, so positions a little outside the owned cells
// (`slack`, far more than float rounding) must read the same values too.
std::pair<int64_t, int64_t> touched(Centering c, int64_t n, int64_t c0, int64_t c1, bool gradient) {
  constexpr double slack = 1.0 / 64;
  std::vector<double> positions{double(c0) - slack, double(c1) + slack};  // in cell units
  for (int64_t k = 0; k <= (c1 - c0) * 64; ++k) positions.push_back(double(c0) + double(k) / 64);
  int64_t lo = n, hi = -1;
  for (double p0 : positions) {
    for (double off : gradient ? std::vector<double>{-1, 0, 1} : std::vector<double>{0}) {
      // Value i sits at i (nodal) or i + 0.5 (zonal) in cell units; clamp at the domain edge.
      double q = (c == Centering::Nodal ? p0 : p0 - 0.5) + off;
      q = std::clamp(q, 0.0, double(n - 1));
      int64_t i0 = int64_t(std::floor(q)), i1 = std::min(i0 + 1, n - 1);
      if (q == double(i0)) i1 = i0;  // exactly on a value: no neighbour needed
      lo = std::min(lo, i0);
      hi = std::max(hi, i1);
    }
  }
  return {lo, hi + 1};
}

TEST(Volume, StoredBoxHoldsEverySampledValue) {
  for (Centering c : {Centering::Nodal, Centering::Zonal})
    for (int ghost : {1, 2, 3}) {
      VolumeInfo v = volume({17, 9, 5}, c);
      Vec3i cells = v.cells();
      for (int64_t c0 = 0; c0 < cells.x; c0 += 3)
        for (int64_t c1 = c0 + 1; c1 <= cells.x; c1 += 4) {
          Box3i owned{{c0, 0, 0}, {c1, cells.y, cells.z}};
          Box3i s = storedBox(v, owned, ghost);
          auto [lo, hi] = touched(c, v.dims.x, c0, c1, ghost >= 2);
          EXPECT_LE(s.lo.x, lo) << centeringName(c) << " g" << ghost << " " << c0 << ".." << c1;
          EXPECT_GE(s.hi.x, hi) << centeringName(c) << " g" << ghost << " " << c0 << ".." << c1;
          EXPECT_GE(s.lo.x, 0);
          EXPECT_LE(s.hi.x, v.dims.x);
          EXPECT_TRUE((Box3i{{0, 0, 0}, v.dims}).contains(s));
        }
    }
}

TEST(Volume, StoredBoxByHand) {
  // Nodal, 17 points, cells [4, 8): values 4..8 interpolated, 3 and 9 for positions that
  // rounding puts just outside, plus g - 1 more each side for gradients: g = 1 -> [3, 10),
  // g = 2 -> [2, 11). Zonal needs 3..8 (centres 3.5 .. 8.5 bracket positions 4..8, with half a
  // cell to spare): g = 1 -> [3, 9), g = 2 -> [2, 10). Clamped at the volume's edges.
  VolumeInfo n = volume({17, 17, 17});
  EXPECT_EQ(storedBox(n, {{4, 4, 4}, {8, 8, 8}}, 1), (Box3i{{3, 3, 3}, {10, 10, 10}}));
  EXPECT_EQ(storedBox(n, {{4, 4, 4}, {8, 8, 8}}, 2), (Box3i{{2, 2, 2}, {11, 11, 11}}));
  EXPECT_EQ(storedBox(n, {{0, 0, 0}, {16, 16, 16}}, 2), (Box3i{{0, 0, 0}, {17, 17, 17}}));
  VolumeInfo z = volume({16, 16, 16}, Centering::Zonal);
  EXPECT_EQ(storedBox(z, {{4, 4, 4}, {8, 8, 8}}, 1), (Box3i{{3, 3, 3}, {9, 9, 9}}));
  EXPECT_EQ(storedBox(z, {{0, 0, 0}, {16, 16, 16}}, 1), (Box3i{{0, 0, 0}, {16, 16, 16}}));
}

// ------------------------------------------------------------------ decomposition

double aspect(const VolumeInfo& v, const Box3i& b) {
  double mx = 0, mn = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (v.cells()[a] == 1) continue;  // a flat axis cannot be split and says nothing
    double len = double(b.hi[a] - b.lo[a]) * v.spacing[a];
    mx = std::max(mx, len);
    mn = std::min(mn, len);
  }
  return mx / mn;
}

void expectPartition(const VolumeInfo& v, const Decomposition& d, int count) {
  ASSERT_EQ(int(d.bricks.size()), count);
  Vec3i n = v.cells();
  std::vector<int> owner(size_t(n.product()), -1);
  for (int b = 0; b < count; ++b) {
    const Box3i& box = d.bricks[size_t(b)];
    ASSERT_FALSE(box.empty()) << "brick " << b;
    ASSERT_TRUE((Box3i{{0, 0, 0}, n}).contains(box));
    for (int64_t z = box.lo.z; z < box.hi.z; ++z)
      for (int64_t y = box.lo.y; y < box.hi.y; ++y)
        for (int64_t x = box.lo.x; x < box.hi.x; ++x) {
          int& o = owner[size_t((z * n.y + y) * n.x + x)];
          ASSERT_EQ(o, -1) << "cell owned twice";
          o = b;
        }
  }
  EXPECT_EQ(std::count(owner.begin(), owner.end(), -1), 0) << "cell owned by no brick";
}

TEST(Decomposition, PartitionsTheCellsForEveryCount) {
  const VolumeInfo vols[] = {volume({65, 65, 65}), volume({48, 31, 20}, Centering::Zonal),
                             volume({101, 40, 2}, Centering::Nodal, {1, 2, 1})};
  for (const auto& v : vols)
    for (int count = 1; count <= 64; ++count) {
      Decomposition d = kdDecompose(v, count);
      expectPartition(v, d, count);
      // The tree's leaves name each brick once.
      std::vector<int> seen;
      for (const auto& node : d.nodes)
        if (node.brick >= 0) seen.push_back(node.brick);
      std::sort(seen.begin(), seen.end());
      for (int b = 0; b < count; ++b) ASSERT_EQ(seen[size_t(b)], b);
    }
}

TEST(Decomposition, EveryCountUpToTheCellCountSplits) {
  // Small awkward boxes where an even split of the count does not fit the cells (3x3x1 into 9,
  // 3x2x1 into 6, 3x3x3 into 27): every count up to the number of cells must still split.
  for (Vec3i n : {Vec3i{3, 3, 1}, Vec3i{3, 2, 1}, Vec3i{3, 3, 3}, Vec3i{5, 1, 7}}) {
    VolumeInfo v = volume(n, Centering::Zonal);
    for (int count = 1; count <= int(n.product()); ++count) {
      Decomposition d = kdDecompose(v, count);
      expectPartition(v, d, count);
    }
    EXPECT_THROW(kdDecompose(v, int(n.product()) + 1), UsageError);
  }
}

TEST(Decomposition, BricksStayNearCubic) {
  // Halving the longest side gives aspect <= 2 for power-of-two counts. Other counts split the
  // longest side k : (n - k) with k = floor(n/2) bricks below, the worst case being n = 3: a
  // 1/3 slab of a cube, aspect 3 (3.05 here after rounding the cut to whole cells). The cell
  // counts of the bricks stay within 20 % of each other.
  VolumeInfo v = volume({129, 129, 129});
  for (int count = 1; count <= 64; ++count) {
    Decomposition d = kdDecompose(v, count);
    bool pow2 = (count & (count - 1)) == 0;
    int64_t mn = INT64_MAX, mx = 0;
    for (const auto& b : d.bricks) {
      EXPECT_LE(aspect(v, b), pow2 ? 2.0 : 3.1) << count << " bricks";
      mn = std::min(mn, b.count());
      mx = std::max(mx, b.count());
    }
    EXPECT_LE(double(mx) / double(mn), 1.2) << count << " bricks";
  }
  // Anisotropic spacing: splits follow world length, not cell count.
  VolumeInfo w = volume({65, 65, 65}, Centering::Nodal, {1, 1, 4});
  Decomposition d = kdDecompose(w, 2);
  EXPECT_EQ(d.nodes[0].axis, 2);
}

// Ray parameter interval [t0, t1] of a box, or false when the ray misses it.
bool slab(const Vec3& o, const Vec3& dir, const Box3d& b, double& t0, double& t1) {
  t0 = -1e300;
  t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-15) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    double ta = (b.lo[a] - o[a]) / dir[a], tb = (b.hi[a] - o[a]) / dir[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  return t1 > t0 + 1e-9;  // a proper segment, not a graze along an edge
}

void checkOrder(const VolumeInfo& v, const Decomposition& d, const Camera& cam, std::mt19937& rng,
                const std::string& what) {
  std::vector<int> order = visibilityOrder(d, v, cam);
  ASSERT_EQ(order.size(), d.bricks.size()) << what;
  std::vector<int> rank(order.size(), -1);
  for (size_t i = 0; i < order.size(); ++i) {
    ASSERT_GE(order[i], 0);
    ASSERT_LT(order[i], int(order.size()));
    ASSERT_EQ(rank[size_t(order[i])], -1) << what << ": brick listed twice";
    rank[size_t(order[i])] = int(i);
  }
  std::vector<Box3d> world;
  for (const auto& b : d.bricks) world.push_back(cellsToWorld(v, b));
  std::uniform_real_distribution<double> px(0, cam.width), py(0, cam.height);
  for (int r = 0; r < 300; ++r) {
    Ray ray = cam.ray(px(rng), py(rng));
    // Every pair of bricks the ray passes through: the one it enters first is listed first.
    std::vector<std::pair<double, int>> hits;
    for (size_t b = 0; b < world.size(); ++b) {
      double t0, t1;
      if (slab(ray.o, ray.d, world[b], t0, t1) && t1 > 0)
        hits.push_back({std::max(t0, 0.0), int(b)});
    }
    std::sort(hits.begin(), hits.end());
    for (size_t i = 1; i < hits.size(); ++i) {
      if (hits[i].first - hits[i - 1].first < 1e-9) continue;  // both start at the eye
      EXPECT_LT(rank[size_t(hits[i - 1].second)], rank[size_t(hits[i].second)])
          << what << ": brick " << hits[i - 1].second << " is in front of " << hits[i].second;
    }
  }
}

TEST(Decomposition, VisibilityOrderMatchesRaySegments) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  VolumeInfo v = volume({40, 33, 27}, Centering::Zonal, {1, 1.5, 2}, {-20, -25, -27});
  for (int count : {2, 3, 5, 8, 13, 27, 64}) {
    Decomposition d = kdDecompose(v, count);
    for (int trial = 0; trial < 12; ++trial) {
      Box3d dom = v.domain();
      View3D view = defaultView(dom);
      view.viewNormal = {u(rng), u(rng), u(rng)};
      view.viewUp = {u(rng), u(rng), u(rng)};
      view.perspective = trial % 3 != 2;
      // Eyes from far outside to inside the volume (small parallelScale brings it close).
      view.parallelScale *= trial % 4 == 3 ? 0.1 : 1 + (u(rng) + 1);
      view.focus = view.focus + Vec3{u(rng), u(rng), u(rng)} * 10;
      view.nearPlane = -1e3;
      Camera cam(view, 40, 30);
      checkOrder(v, d, cam, rng, std::to_string(count) + " bricks, trial " + std::to_string(trial));
    }
  }
}

TEST(Decomposition, RefusesMoreBricksThanCells) {
  // 2 nodal points per axis = one cell: one brick only.
  EXPECT_NO_THROW(kdDecompose(volume({2, 2, 2}), 1));
  EXPECT_THROW(kdDecompose(volume({2, 2, 2}), 2), UsageError);
  // Four zonal cells in a row split into four one-cell bricks, not five.
  Decomposition d = kdDecompose(volume({4, 1, 1}, Centering::Zonal), 4);
  for (const auto& b : d.bricks) EXPECT_EQ(b.count(), 1);
  EXPECT_THROW(kdDecompose(volume({4, 1, 1}, Centering::Zonal), 5), UsageError);
  EXPECT_THROW(kdDecompose(volume({8, 8, 8}), 0), UsageError);
  try {
    kdDecompose(volume({3, 3, 3}), 9);
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("9 bricks"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace br

namespace br {
namespace {

TEST(Decomposition, RanksOwnConsecutiveBricksInsideTheirBox) {
  VolumeInfo v = volume({65, 40, 33});
  for (int ranks : {1, 2, 3, 5, 8})
    for (int per : {1, 2, 3, 4}) {
      Decomposition d = kdDecompose(v, ranks, per);
      ASSERT_EQ(int(d.bricks.size()), ranks * per);
      ASSERT_EQ(int(d.rankBoxes.size()), ranks);
      expectPartition(v, d, ranks * per);
      for (int b = 0; b < ranks * per; ++b)
        EXPECT_TRUE(d.rankBoxes[size_t(d.rankOf(b))].contains(d.bricks[size_t(b)]));
      // The ranks' order from any eye lists every rank once, and a rank's bricks are
      // contiguous in the brick order.
      View3D view = orbit(defaultView(v.domain()), 37.0 * ranks, 11.0 * per);
      Camera cam(view, 32, 32);
      std::vector<int> order = visibilityOrder(d, v, cam);
      std::vector<int> ro = rankOrder(d, order);
      ASSERT_EQ(int(ro.size()), ranks);
      std::vector<int> sorted = ro;
      std::sort(sorted.begin(), sorted.end());
      for (int r = 0; r < ranks; ++r) EXPECT_EQ(sorted[size_t(r)], r);
    }
}

}  // namespace
}  // namespace br

namespace br {
namespace {

// Spread decompositions (design.md §2): every rank holds exactly its share, all over the volume.
TEST(Decomposition, SpreadGivesEveryRankItsShareAllOverTheVolume) {
  VolumeInfo v = volume({65, 40, 33});
  for (int ranks : {1, 2, 3, 4, 5, 8})
    for (int per : {1, 2, 4}) {
      Decomposition d = spreadDecompose(v, ranks, per);
      expectPartition(v, d, ranks * per);
      EXPECT_TRUE(d.rankBoxes.empty());
      std::vector<int> count(size_t(ranks), 0);
      for (size_t b = 0; b < d.bricks.size(); ++b) {
        ASSERT_GE(d.rankOf(int(b)), 0);
        ASSERT_LT(d.rankOf(int(b)), ranks);
        ++count[size_t(d.rankOf(int(b)))];
      }
      for (int r = 0; r < ranks; ++r) EXPECT_EQ(count[size_t(r)], per) << ranks << "x" << per;
    }
  // Two ranks of four bricks on a cube: a 2 x 2 x 2 checkerboard, no two face neighbours alike,
  // so from any side each rank has a brick in front and one behind.
  VolumeInfo cube = volume({33, 33, 33});
  Decomposition d = spreadDecompose(cube, 2, 4);
  ASSERT_EQ(d.bricks.size(), 8u);
  for (size_t a = 0; a < 8; ++a)
    for (size_t b = 0; b < a; ++b) {
      int touching = 0, apart = 0;
      for (int ax = 0; ax < 3; ++ax) {
        const Box3i &p = d.bricks[a], &q = d.bricks[b];
        if (p.hi[ax] == q.lo[ax] || q.hi[ax] == p.lo[ax]) ++touching;
        if (p.hi[ax] < q.lo[ax] || q.hi[ax] < p.lo[ax]) ++apart;
      }
      if (touching == 1 && apart == 0) {
        EXPECT_NE(d.rankOf(int(a)), d.rankOf(int(b))) << "face neighbours " << a << ", " << b;
      }
    }
}

TEST(Decomposition, FragmentsAreTheMaximalRunsOfOneRank) {
  VolumeInfo v = volume({65, 40, 33});
  Camera cam(orbit(defaultView(v.domain()), 30, 20), 32, 32);
  for (bool spread : {false, true}) {
    Decomposition d = spread ? spreadDecompose(v, 3, 4) : kdDecompose(v, 3, 4);
    std::vector<int> order = visibilityOrder(d, v, cam);
    std::vector<Fragment> fr = fragmentsInOrder(d, order);
    std::vector<int> joined;
    for (size_t i = 0; i < fr.size(); ++i) {
      for (int b : fr[i].bricks) {
        EXPECT_EQ(d.rankOf(b), fr[i].rank);
        joined.push_back(b);
      }
      if (i > 0) {
        EXPECT_NE(fr[i].rank, fr[i - 1].rank) << "runs must be maximal";
      }
    }
    EXPECT_EQ(joined, order);
    if (spread) {
      EXPECT_GT(fr.size(), 3u);  // bricks of a rank at several depths
    } else {
      EXPECT_EQ(fr.size(), 3u);  // one convex box per rank: one fragment each
    }
  }
}

// The regrouped order must still list, for every pixel centre's ray, the bricks it passes
// through in the order it enters them (the only order compositing needs), from random eyes.
TEST(Decomposition, GroupedOrderKeepsEveryPixelFrontToBack) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  VolumeInfo v = volume({40, 33, 27}, Centering::Zonal, {1, 1.5, 2}, {-20, -25, -27});
  const int W = 36, H = 28;
  for (auto [ranks, per] : std::vector<std::pair<int, int>>{{2, 4}, {3, 4}, {5, 2}}) {
    Decomposition d = spreadDecompose(v, ranks, per);
    std::vector<Box3d> world;
    for (const auto& b : d.bricks) world.push_back(cellsToWorld(v, b));
    for (int trial = 0; trial < 10; ++trial) {
      View3D view = defaultView(v.domain());
      view.viewNormal = {u(rng), u(rng), u(rng)};
      view.viewUp = {u(rng), u(rng), u(rng)};
      view.perspective = trial % 3 != 2;
      view.parallelScale *= 1 + (u(rng) + 1);
      Camera cam(view, W, H);
      std::vector<int> kd = visibilityOrder(d, v, cam);
      std::vector<int> order = groupedVisibilityOrder(
          d, v, cam, kd, std::vector<Rect>(d.bricks.size(), Rect{0, 0, W, H}));
      std::vector<int> pos(order.size(), -1);
      for (size_t i = 0; i < order.size(); ++i) pos[size_t(order[i])] = int(i);
      for (int p : pos) ASSERT_GE(p, 0) << "a permutation of the bricks";
      EXPECT_LE(fragmentsInOrder(d, order).size(), fragmentsInOrder(d, kd).size());
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          Ray ray = cam.ray(x + 0.5, y + 0.5);
          std::vector<std::pair<double, int>> hits;
          for (size_t b = 0; b < world.size(); ++b) {
            double t0, t1;
            if (slab(ray.o, ray.d, world[b], t0, t1) && t1 > 0)
              hits.push_back({std::max(t0, 0.0), int(b)});
          }
          std::sort(hits.begin(), hits.end());
          for (size_t i = 1; i < hits.size(); ++i)
            if (hits[i].first - hits[i - 1].first >= 1e-9) {
              EXPECT_LT(pos[size_t(hits[i - 1].second)], pos[size_t(hits[i].second)])
                  << ranks << "x" << per << " trial " << trial << " pixel " << x << "," << y;
            }
        }
    }
  }
  // The benchmark's views turn about X with the eye centred in x: bricks either side of the
  // x = centre plane share no ray, so the two ranks' bricks regroup into fewer runs.
  VolumeInfo cube = volume({33, 33, 33});
  Decomposition d = spreadDecompose(cube, 2, 4);
  View3D view = rotateAboutAxis(defaultView(cube.domain()), 0, 60);
  Camera cam(view, 64, 60);
  std::vector<int> kd = visibilityOrder(d, cube, cam);
  std::vector<int> order =
      groupedVisibilityOrder(d, cube, cam, kd, std::vector<Rect>(8, Rect{0, 0, 64, 60}));
  EXPECT_LT(fragmentsInOrder(d, order).size(), fragmentsInOrder(d, kd).size());
}

}  // namespace
}  // namespace br
