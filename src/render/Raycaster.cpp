#include "render/Raycaster.h"

#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/Error.h"

namespace br {

FrameSampling prepareSampling(const TransferFunction& tf, double lo, double hi,
                              const VolumeInfo& info, const RenderSettings& s) {
  FrameSampling fs;
  double minSp = info.minSpacing();
  fs.dt = minSp / (s.samplingRate > 0 ? s.samplingRate : 1.0);
  double unit = s.opacityUnit > 0 ? s.opacityUnit : minSp;
  double expo = fs.dt / unit;
  if (!(hi > lo)) lo -= 0.5, hi = lo + 1.0;  // constant data: every value maps to u = 0.5
  double inv = 1.0 / (hi - lo);
  fs.uScale = float(info.valueScale * inv);
  fs.uBias = float((info.valueOffset - lo) * inv);
  const int N = TransferFunction::kSize;
  fs.table.resize(size_t(N) * 4);
  fs.alpha.resize(size_t(N));
  for (int i = 0; i < N; ++i) {
    const auto& e = tf.table[size_t(i)];
    double a = std::clamp(double(e[3]), 0.0, 1.0);
    // Opacity correction: the table's alpha is per opacity unit distance.
    float ac = float(1.0 - std::pow(1.0 - a, expo));
    if (a >= 1.0) ac = 1.0f;
    fs.alpha[size_t(i)] = ac;
    for (int c = 0; c < 3; ++c)
      fs.table[size_t(i) * 4 + c] = std::clamp(e[size_t(c)], 0.0f, 1.0f) * ac;
    fs.table[size_t(i) * 4 + 3] = ac;
  }
  return fs;
}

Rect screenRect(const Box3d& w, const Camera& cam) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int c = 0; c < 8; ++c) {
    Vec3 p{(c & 1) ? w.hi.x : w.lo.x, (c & 2) ? w.hi.y : w.lo.y, (c & 4) ? w.hi.z : w.lo.z};
    double x, y;
    if (!cam.project(p, x, y)) return {0, 0, cam.width, cam.height};  // box reaches behind the eye
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  // A pixel is inside when its centre's ray meets the box, i.e. its centre lies in the hull of
  // the projected corners; one pixel of margin absorbs rounding.
  Rect r{int(std::max(std::floor(x0) - 1, -1.0)), int(std::max(std::floor(y0) - 1, -1.0)),
         int(std::min(std::ceil(x1) + 1, double(cam.width) + 1)),
         int(std::min(std::ceil(y1) + 1, double(cam.height) + 1))};
  r = r.intersect({0, 0, cam.width, cam.height});
  if (r.empty()) r = {0, 0, 0, 0};
  return r;
}

void classifyMacrocells(MacrocellGrid& cells, const FrameSampling& fs) {
  cells.classify(fs.uScale, fs.uBias, OpacityRangeQuery(fs.alpha));
}

MarchParams marchParams(const Brick& b, const MacrocellGrid* cells, const VolumeInfo& info,
                        const Camera& cam, const FrameSampling& fs, const RenderSettings& s) {
  MarchParams p;
  p.camera = &cam;
  p.voxels = b.voxels();
  p.type = b.type;
  Vec3i sz = b.stored.size();
  BR_CHECK_LT(b.stored.count(), int64_t(1) << 31);
  Box3d dom = info.domain();
  for (int a = 0; a < 3; ++a) {
    p.size[a] = int32_t(sz[a]);
    p.storedLo[a] = int32_t(b.stored.lo[a]);
    p.lMax[a] = int32_t(std::max<int64_t>(sz[a] - 2, 0));
    bool zonal = info.centering == Centering::Zonal;
    p.valueOrigin[a] = info.origin[a] + (zonal ? 0.5 * info.spacing[a] : 0.0);
    p.invSpacing[a] = 1.0 / info.spacing[a];
    p.nMax[a] = float(info.dims[a] - 1);
    p.iMax[a] = int32_t(std::max<int64_t>(info.dims[a] - 2, 0));
    p.gradScale[a] = float(0.5 / info.spacing[a]);
    p.boxLo[a] = b.world.lo[a];
    p.boxHi[a] = b.world.hi[a];
    p.cellLo[a] = dom.lo[a];
    p.spacing[a] = info.spacing[a];
    p.ownedLo[a] = b.owned.lo[a];
    p.ownedHi[a] = b.owned.hi[a];
    p.mcCount[a] = cells ? int32_t(cells->counts[a]) : 0;
  }
  p.strideY = sz.y > 1 ? int32_t(sz.x) : 0;
  p.strideZ = sz.z > 1 ? int32_t(sz.x * sz.y) : 0;
  p.zonal = info.centering == Centering::Zonal;
  p.mcCells = MacrocellGrid::kCellsPerMacrocell;
  if (cells && !cells->inactive.empty()) {
    p.active = cells->active.data();
    for (int a = 0; a < 3; ++a) {
      const int64_t M = p.mcCells;
      const int64_t c0 = p.ownedLo[a] + (cells->inactive.lo[a] - 1) * M,
                    c1 = p.ownedLo[a] + (cells->inactive.hi[a] + 1) * M;
      p.inactiveLo[a] = p.cellLo[a] + double(c0) * p.spacing[a];
      p.inactiveHi[a] = p.cellLo[a] + double(c1) * p.spacing[a];
      p.missInactive =
          p.missInactive || p.inactiveLo[a] > p.boxLo[a] || p.inactiveHi[a] < p.boxHi[a];
    }
  }
  p.dt = fs.dt;
  p.uScale = fs.uScale;
  p.uBias = fs.uBias;
  p.table = fs.table.data();
  p.ert = s.ert >= 1.0 ? 2.0f : float(s.ert);
  p.shade = s.shade;
  p.jitter = s.jitter;
  p.localLattice = s.localLattice;
  p.ambient = s.ambient, p.diffuse = s.diffuse;
  p.packets = s.packets;
  p.separateGradients = s.separateGradients;
  const bool large = double(b.data.size()) >= RenderSettings::kPrefetchBytes;
  p.prefetch = s.prefetch > 0 || (s.prefetch < 0 && large) ? 8 : 0;
  return p;
}

MarchStats renderBrick(const Brick& b, const MacrocellGrid* cells, const VolumeInfo& info,
                       const Camera& cam, const FrameSampling& fs, const RenderSettings& s,
                       PartialImage& out) {
  out.brick = b.id;
  out.reset(screenRect(b.world, cam));
  MarchStats total;
  if (out.rect.empty()) return total;
  const MarchParams p = marchParams(b, cells, info, cam, fs, s);

  constexpr int kTile = 16;
  const Rect R = out.rect;
  tbb::combinable<MarchStats> acc;
  tbb::parallel_for(tbb::blocked_range2d<int>(R.y0, R.y1, kTile, R.x0, R.x1, kTile),
                    [&](const tbb::blocked_range2d<int>& r) {
                      Rect tile{r.cols().begin(), r.rows().begin(), r.cols().end(), r.rows().end()};
                      marchTile(p, tile, out, acc.local(), s.simd);
                    });
  acc.combine_each([&](const MarchStats& m) {
    total.samples += m.samples;
    total.rays += m.rays;
  });
  return total;
}

}  // namespace br
