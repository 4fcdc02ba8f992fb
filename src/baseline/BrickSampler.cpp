#include "baseline/BrickSampler.h"

#include <utility>

namespace br::baseline {

BrickSampler::BrickSampler(const Brick& b, const VolumeInfo& info, const Camera& cam,
                           const FrameSampling& fs, const RenderSettings& rs)
    : camera(&cam),
      voxels(b.voxels()),
      type(b.type),
      rect(screenRect(b.world, cam)),
      dt(fs.dt),
      uScale(fs.uScale),
      uBias(fs.uBias),
      table(fs.table.data()),
      shade(rs.shade),
      localLattice(rs.localLattice),
      ambient(rs.ambient),
      diffuse(rs.diffuse) {
  const Vec3i sz = b.stored.size();
  size0 = sz.x, size01 = sz.x * sz.y;
  dx = sz.x > 1 ? 1 : 0, dy = sz.y > 1 ? sz.x : 0, dz = sz.z > 1 ? size01 : 0;
  const bool zonal = info.centering == Centering::Zonal;
  for (int a = 0; a < 3; ++a) {
    storedLo[a] = b.stored.lo[a];
    lMax[a] = std::max<int64_t>(sz[a] - 2, 0);
    iMax[a] = std::max<int64_t>(info.dims[a] - 2, 0);
    nMax[a] = double(info.dims[a] - 1);
    valueOrigin[a] = info.origin[a] + (zonal ? 0.5 * info.spacing[a] : 0.0);
    invSpacing[a] = 1.0 / info.spacing[a];
    gradScale[a] = 0.5 / info.spacing[a];
    boxLo[a] = b.world.lo[a];
    boxHi[a] = b.world.hi[a];
  }
}

bool clipToBox(const Ray& r, const double lo[3], const double hi[3], double& t0, double& t1) {
  t0 = r.tmin, t1 = r.tmax;
  for (int a = 0; a < 3; ++a) {
    const double o = r.o[a], d = r.d[a];
    if (d == 0) {
      if (o < lo[a] || o >= hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o) / d, tb = (hi[a] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

}  // namespace br::baseline
