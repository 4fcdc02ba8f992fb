// The baselines' own sampler: one ray at a time, one sample at a time, in double precision,
// as VisIt's ray casters sample (no SIMD, no macrocells). It takes the same lattice
// t_k = (k + phi) dt, the same half-open brick intervals and the same classification table as
// brickray's kernel (docs/design.md §4), so the samples it classifies are brickray's samples.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "core/Camera.h"
#include "core/Image.h"
#include "render/Brick.h"
#include "render/Raycaster.h"
#include "render/RenderSettings.h"

namespace br::baseline {

// One brick's geometry and the frame's classification, flattened for the sample loop.
struct BrickSampler {
  BrickSampler(const Brick& b, const VolumeInfo& info, const Camera& cam, const FrameSampling& fs,
               const RenderSettings& rs);

  const Camera* camera;
  const void* voxels;
  ScalarType type;
  Rect rect;                       // the brick's screen rectangle (screenRect)
  int64_t size0 = 1, size01 = 1;   // stored values along x, and per z slice
  int64_t dx = 1, dy = 1, dz = 1;  // element strides of the x, y, z neighbours (0: one value)
  int64_t storedLo[3], lMax[3], iMax[3];
  double valueOrigin[3], invSpacing[3], nMax[3], gradScale[3];
  double boxLo[3], boxHi[3];  // world box of the owned cells
  double dt;
  double uScale, uBias;
  const float* table;  // 1024 premultiplied, opacity-corrected RGBA entries
  bool shade, localLattice;
  double ambient, diffuse;
};

// The ray's parameter interval in the owned box [lo, hi) per axis; a ray in a face plane
// belongs to the box on the plane's upper side only (so neighbouring bricks share no sample).
bool clipToBox(const Ray& r, const double lo[3], const double hi[3], double& t0, double& t1);

// Trilinear reconstruction at value-index coordinates c (clamped to the grid).
template <typename T>
double reconstruct(const BrickSampler& s, const double c[3]) {
  double f[3];
  int64_t l[3];
  for (int a = 0; a < 3; ++a) {
    const double ca = std::clamp(c[a], 0.0, s.nMax[a]);
    const int64_t i = std::min(int64_t(std::floor(ca)), s.iMax[a]);
    f[a] = ca - double(i);
    l[a] = std::clamp(i - s.storedLo[a], int64_t(0), s.lMax[a]);
  }
  const T* v = static_cast<const T*>(s.voxels) + l[0] + l[1] * s.size0 + l[2] * s.size01;
  auto at = [&](int64_t o) { return double(v[o]); };
  const double c00 = at(0) + f[0] * (at(s.dx) - at(0));
  const double c10 = at(s.dy) + f[0] * (at(s.dy + s.dx) - at(s.dy));
  const double c01 = at(s.dz) + f[0] * (at(s.dz + s.dx) - at(s.dz));
  const double c11 = at(s.dz + s.dy) + f[0] * (at(s.dz + s.dy + s.dx) - at(s.dz + s.dy));
  const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
  return c0 + f[2] * (c1 - c0);
}

// Classified colour (premultiplied) and opacity of the sample at value-index coordinates c on a
// ray with direction d; shading as brickray's kernel does it (headlight, two-sided diffuse).
template <typename T>
void classify(const BrickSampler& s, const double c[3], const Vec3& d, float rgba[4]) {
  const double v = reconstruct<T>(s, c);
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(v)) {  // missing data is transparent
      rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0;
      return;
    }
  }
  const double u = std::clamp(v * s.uScale + s.uBias, 0.0, 1.0);
  const double j = u * 1023.0;
  const int idx = std::clamp(int(j), 0, 1022);
  const double w = j - idx;
  const float* e = s.table + size_t(idx) * 4;
  for (int ch = 0; ch < 4; ++ch) rgba[ch] = float(e[ch] + w * (e[ch + 4] - e[ch]));
  if (!s.shade) return;
  double g[3];
  for (int a = 0; a < 3; ++a) {
    double p[3] = {c[0], c[1], c[2]}, m[3] = {c[0], c[1], c[2]};
    p[a] += 1, m[a] -= 1;
    g[a] = (reconstruct<T>(s, p) - reconstruct<T>(s, m)) * s.gradScale[a];
  }
  const double len2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
  const double ndl =
      len2 <= 1e-20 ? 1.0 : std::abs(-(g[0] * d.x + g[1] * d.y + g[2] * d.z)) / std::sqrt(len2);
  const double lit = s.ambient + s.diffuse * ndl;
  for (int ch = 0; ch < 3; ++ch) rgba[ch] = float(rgba[ch] * lit);
}

// Casts every pixel ray of the brick's rectangle and hands each lattice sample in the brick to
// the visitor, front to back: v.begin(px, py), then v.sample(t, rgba) until it returns false or
// the ray leaves the brick, then v.end(px, py). Returns the samples classified.
template <typename T, class Visitor>
uint64_t castBrick(const BrickSampler& s, Visitor& v) {
  uint64_t samples = 0;
  for (int py = s.rect.y0; py < s.rect.y1; ++py)
    for (int px = s.rect.x0; px < s.rect.x1; ++px) {
      const Ray r = s.camera->ray(px + 0.5, py + 0.5);
      double t0, t1;
      if (!clipToBox(r, s.boxLo, s.boxHi, t0, t1)) continue;
      // phi = 0 on the global lattice; the testing-only local lattice starts at the brick.
      const double phi = s.localLattice ? t0 / s.dt - std::floor(t0 / s.dt) : 0.0;
      const int64_t kEnd = int64_t(std::ceil(t1 / s.dt - phi));
      v.begin(px, py);
      for (int64_t k = int64_t(std::ceil(t0 / s.dt - phi)); k < kEnd; ++k) {
        const double t = (double(k) + phi) * s.dt;
        double c[3];
        for (int a = 0; a < 3; ++a)
          c[a] = (r.o[a] + t * r.d[a] - s.valueOrigin[a]) * s.invSpacing[a];
        float rgba[4];
        classify<T>(s, c, r.d, rgba);
        ++samples;
        if (!v.sample(float(t), rgba)) break;
      }
      v.end(px, py);
    }
  return samples;
}

// castBrick for the brick's scalar type.
template <class Visitor>
uint64_t castBrick(const BrickSampler& s, Visitor& v) {
  return visitScalarType(s.type, [&](auto value) { return castBrick<decltype(value)>(s, v); });
}

}  // namespace br::baseline
