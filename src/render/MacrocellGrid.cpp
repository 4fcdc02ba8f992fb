#include "render/MacrocellGrid.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/TransferFunction.h"

namespace br {
namespace {
// The range of the values in `values` (NaN skipped: every comparison with NaN is false). Integer
// values compare in their own type, so the inner loop vectorizes; no libm call per value.
template <typename T>
void cellRange(const T* v, const Brick& b, const Box3i& values, float& lo, float& hi) {
  Vec3i s = b.stored.size();
  if constexpr (std::is_integral_v<T>) {
    T l = std::numeric_limits<T>::max(), h = std::numeric_limits<T>::lowest();
    for (int64_t z = values.lo.z; z < values.hi.z; ++z)
      for (int64_t y = values.lo.y; y < values.hi.y; ++y) {
        const T* row = v + ((z - b.stored.lo.z) * s.y + (y - b.stored.lo.y)) * s.x - b.stored.lo.x;
        for (int64_t x = values.lo.x; x < values.hi.x; ++x) {
          l = std::min(l, row[x]);
          h = std::max(h, row[x]);
        }
      }
    lo = float(l), hi = float(h);
  } else {
    float l = std::numeric_limits<float>::infinity(), h = -l;
    for (int64_t z = values.lo.z; z < values.hi.z; ++z)
      for (int64_t y = values.lo.y; y < values.hi.y; ++y) {
        const T* row = v + ((z - b.stored.lo.z) * s.y + (y - b.stored.lo.y)) * s.x - b.stored.lo.x;
        for (int64_t x = values.lo.x; x < values.hi.x; ++x) {
          const float f = float(row[x]);
          l = f < l ? f : l;
          h = f > h ? f : h;
        }
      }
    lo = l, hi = h;
  }
}
}  // namespace

MacrocellGrid::MacrocellGrid(const Brick& b, const VolumeInfo&) {
  constexpr int M = kCellsPerMacrocell;
  Vec3i n = b.owned.size();
  for (int a = 0; a < 3; ++a) counts[a] = (n[a] + M - 1) / M;
  size_t total = size_t(counts.product());
  minV.resize(total);
  maxV.resize(total);
  active.assign(total, 1);
  // Macrocells are independent: z-slabs of them in parallel, each writing only its own entries.
  tbb::parallel_for(int64_t(0), counts.z, [&](int64_t mz) {
    size_t i = size_t(mz * counts.y * counts.x);
    for (int64_t my = 0; my < counts.y; ++my)
      for (int64_t mx = 0; mx < counts.x; ++mx, ++i) {
        Box3i v;
        int64_t m[3] = {mx, my, mz};
        for (int a = 0; a < 3; ++a) {
          int64_t c0 = b.owned.lo[a] + m[a] * M, c1 = std::min(c0 + M, b.owned.hi[a]);
          v.lo[a] = std::max(c0 - 1, b.stored.lo[a]);
          v.hi[a] = std::min(c1 + 2, b.stored.hi[a]);
        }
        const void* p = b.data.data();
        float lo = 0, hi = 0;
        visitScalarType(b.type, [&](auto zero) {
          cellRange(static_cast<const decltype(zero)*>(p), b, v, lo, hi);
        });
        minV[i] = lo;
        maxV[i] = hi;
      }
  });
}

void MacrocellGrid::classify(float uScale, float uBias, const OpacityRangeQuery& q) {
  constexpr int N = TransferFunction::kSize;
  for (size_t i = 0; i < active.size(); ++i) {
    if (!(minV[i] <= maxV[i])) {  // only NaN inside: NaN samples are transparent
      active[i] = 0;
      continue;
    }
    float a = minV[i] * uScale + uBias, b = maxV[i] * uScale + uBias;
    float u0 = std::clamp(std::fmin(a, b), 0.0f, 1.0f),
          u1 = std::clamp(std::fmax(a, b), 0.0f, 1.0f);
    // The kernel interpolates entries floor(u*(N-1)) and the next one; widen by one entry.
    int j0 = std::max(int(std::floor(u0 * (N - 1))) - 1, 0);
    int j1 = std::min(int(std::floor(u1 * (N - 1))) + 2, N - 1);
    active[i] = q.max(j0, j1) > 0.0f ? kFar : 0;
  }
  inactive = {};
  for (int64_t z = 0, i = 0; z < counts.z; ++z)
    for (int64_t y = 0; y < counts.y; ++y)
      for (int64_t x = 0; x < counts.x; ++x, ++i) {
        if (active[size_t(i)]) continue;
        const Vec3i m{x, y, z};
        if (inactive.empty()) inactive = {m, m};
        for (int a = 0; a < 3; ++a) {
          inactive.lo[a] = std::min(inactive.lo[a], m[a]);
          inactive.hi[a] = std::max(inactive.hi[a], m[a] + 1);
        }
      }
  markReach();
}

// Chessboard distance to the nearest inactive macrocell by two raster passes over the 26
// neighbours (exact for this metric); the grid's outside counts as active, since a ray leaves
// the brick there anyway.
void MacrocellGrid::markReach() {
  const int64_t nx = counts.x, ny = counts.y, nz = counts.z;
  auto at = [&](int64_t x, int64_t y, int64_t z) -> uint8_t& {
    return active[size_t((z * ny + y) * nx + x)];
  };
  for (int pass = 0; pass < 2; ++pass) {
    const int64_t s = pass == 0 ? 1 : -1;
    for (int64_t zi = 0; zi < nz; ++zi)
      for (int64_t yi = 0; yi < ny; ++yi)
        for (int64_t xi = 0; xi < nx; ++xi) {
          const int64_t x = s > 0 ? xi : nx - 1 - xi, y = s > 0 ? yi : ny - 1 - yi,
                        z = s > 0 ? zi : nz - 1 - zi;
          uint8_t& d = at(x, y, z);
          if (d == 0) continue;
          // The 13 neighbours before this one in the pass's raster order.
          for (int64_t dz = -1; dz <= 0; ++dz)
            for (int64_t dy = -1; dy <= 1; ++dy)
              for (int64_t dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int64_t qx = x + s * dx, qy = y + s * dy, qz = z + s * dz;
                if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
                d = std::min<uint8_t>(d, uint8_t(std::min(at(qx, qy, qz) + 1, int(kFar))));
              }
        }
  }
}

OpacityRangeQuery::OpacityRangeQuery(const std::vector<float>& alpha) {
  levels.push_back(alpha);
  for (size_t w = 1; 2 * w <= alpha.size(); w *= 2) {
    const auto& prev = levels.back();
    std::vector<float> next(alpha.size() - 2 * w + 1);
    for (size_t i = 0; i < next.size(); ++i) next[i] = std::max(prev[i], prev[i + w]);
    levels.push_back(std::move(next));
  }
}

float OpacityRangeQuery::max(int lo, int hi) const {
  int len = hi - lo + 1, k = 0;
  while ((2 << k) <= len) ++k;
  return std::max(levels[size_t(k)][size_t(lo)], levels[size_t(k)][size_t(hi - (1 << k) + 1)]);
}

}  // namespace br
