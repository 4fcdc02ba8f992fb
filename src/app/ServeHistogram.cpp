// Counting owned values per scalar type, in parallel over z-slices with per-thread counts.
#include "app/ServeHistogram.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace br {
namespace {

template <typename T>
void countBrick(const Brick& b, const VolumeInfo& info, const Box3i& own, int bins, double lo,
                double hi, tbb::enumerable_thread_specific<std::vector<double>>& counts) {
  const Vec3i s = b.stored.size();
  const double scale = hi > lo ? bins / (hi - lo) : 0;
  tbb::parallel_for(own.lo.z, own.hi.z, [&](int64_t z) {
    std::vector<double>& c = counts.local();
    for (int64_t y = own.lo.y; y < own.hi.y; ++y) {
      const int64_t row = ((z - b.stored.lo.z) * s.y + (y - b.stored.lo.y)) * s.x - b.stored.lo.x;
      for (int64_t x = own.lo.x; x < own.hi.x; ++x) {
        T raw;
        std::memcpy(&raw, b.voxels() + size_t(row + x) * sizeof(T), sizeof(T));
        const double v = double(raw) * info.valueScale + info.valueOffset;
        if (std::isnan(v)) continue;
        const double u = (v - lo) * scale;
        const int bin = u >= bins ? bins - 1 : (u > 0 ? int(u) : 0);
        c[size_t(std::min(bin, bins - 1))] += 1;
      }
    }
  });
}

}  // namespace

Box3i ownedValues(const VolumeInfo& info, const Box3i& cells) {
  Box3i v = cells;
  const Vec3i n = info.cells();
  for (int a = 0; a < 3; ++a) {
    if (info.centering == Centering::Nodal && cells.hi[a] == n[a]) v.hi[a] = cells.hi[a] + 1;
    v.hi[a] = std::min(v.hi[a], info.dims[a]);
  }
  return v;
}

std::vector<double> ownedValueCounts(const Scene& scene, int bins, double lo, double hi) {
  tbb::enumerable_thread_specific<std::vector<double>> counts(
      std::vector<double>(static_cast<size_t>(bins)));
  for (const Brick& b : scene.bricks) {
    const Box3i own = ownedValues(scene.info, b.owned);
    visitScalarType(scene.info.type, [&](auto v) {
      countBrick<decltype(v)>(b, scene.info, own, bins, lo, hi, counts);
    });
  }
  std::vector<double> total(static_cast<size_t>(bins));
  for (const auto& c : counts)
    for (size_t i = 0; i < total.size(); ++i) total[i] += c[i];
  return total;
}

}  // namespace br
