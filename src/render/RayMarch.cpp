// The sampling kernel: trilinear reconstruction, classification by the 1024-entry table,
// optional gradient shading and front-to-back blending, on the global sampling lattice.
// One ray at a time, SIMD across consecutive samples of that ray; empty macrocells are
// skipped by jumping to the next lattice point past them, which never changes a sample.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/RayMarch.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "render/RayMarch.h"

HWY_BEFORE_NAMESPACE();
namespace br {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_TARGET != HWY_SCALAR
// Gathers two adjacent floats per lane with one 64-bit load each (half as many gathered
// elements as two 32-bit gathers); `bytes` are byte offsets of the first float. Callers use it
// for vectors of 4 lanes or more only, so the 1-lane target has none.
template <class D, class VI>
HWY_INLINE void GatherPairs(D d, const float* base, VI bytes, hn::Vec<D>& first,
                            hn::Vec<D>& second) {
  const hn::Repartition<uint64_t, D> d64;
  const hn::RebindToSigned<decltype(d64)> di64;
  const hn::Half<hn::RebindToSigned<D>> dih;
  const auto* b64 = reinterpret_cast<const uint64_t*>(base);
  auto lo = hn::GatherOffset(d64, b64, hn::PromoteTo(di64, hn::LowerHalf(dih, bytes)));
  auto hi = hn::GatherOffset(d64, b64, hn::PromoteTo(di64, hn::UpperHalf(dih, bytes)));
  const auto flo = hn::BitCast(d, lo), fhi = hn::BitCast(d, hi);
  first = hn::ConcatEven(d, fhi, flo);
  second = hn::ConcatOdd(d, fhi, flo);
}
#endif

// Loads the values at element offsets `off` and `off + 1` (x neighbours) as floats. One- and
// two-byte types fetch both neighbours with one 32-bit gather (the brick is padded for it).
template <typename T, class D, class VI>
HWY_INLINE void LoadPair(D d, const void* base, VI off, hn::Vec<D>& v0, hn::Vec<D>& v1) {
  const hn::RebindToSigned<D> di;
  if constexpr (sizeof(T) == 1 || sizeof(T) == 2) {
    const auto* b32 = static_cast<const int32_t*>(base);
    VI w = hn::GatherOffset(di, b32, sizeof(T) == 1 ? off : hn::ShiftLeft<1>(off));
    VI a, c;
    if constexpr (std::is_same_v<T, uint8_t>) {
      a = hn::And(w, hn::Set(di, 0xFF));
      c = hn::And(hn::ShiftRight<8>(w), hn::Set(di, 0xFF));
    } else if constexpr (std::is_same_v<T, int8_t>) {
      a = hn::ShiftRight<24>(hn::ShiftLeft<24>(w));
      c = hn::ShiftRight<24>(hn::ShiftLeft<16>(w));
    } else if constexpr (std::is_same_v<T, uint16_t>) {
      a = hn::And(w, hn::Set(di, 0xFFFF));
      c = hn::And(hn::ShiftRight<16>(w), hn::Set(di, 0xFFFF));
    } else {
      a = hn::ShiftRight<16>(hn::ShiftLeft<16>(w));
      c = hn::ShiftRight<16>(w);
    }
    v0 = hn::ConvertTo(d, a);
    v1 = hn::ConvertTo(d, c);
  } else if constexpr (std::is_same_v<T, float>) {
    if constexpr (hn::MaxLanes(d) >= 4) {
      GatherPairs(d, static_cast<const float*>(base), hn::ShiftLeft<2>(off), v0, v1);
    } else {
      const auto* bf = static_cast<const float*>(base);
      v0 = hn::GatherIndex(d, bf, off);
      v1 = hn::GatherIndex(d, bf, hn::Add(off, hn::Set(di, 1)));
    }
  } else if constexpr (std::is_same_v<T, int32_t>) {
    const auto* bi = static_cast<const int32_t*>(base);
    v0 = hn::ConvertTo(d, hn::GatherIndex(di, bi, off));
    v1 = hn::ConvertTo(d, hn::GatherIndex(di, bi, hn::Add(off, hn::Set(di, 1))));
  } else {
    // uint32 and float64 have no exact lane-wise gather into float32 lanes: load per lane.
    HWY_ALIGN int32_t idx[hn::MaxLanes(d)];
    HWY_ALIGN float a[hn::MaxLanes(d)], c[hn::MaxLanes(d)];
    hn::Store(off, di, idx);
    const T* bt = static_cast<const T*>(base);
    for (size_t i = 0; i < hn::Lanes(d); ++i) {
      a[i] = float(bt[idx[i]]);
      c[i] = float(bt[idx[i] + 1]);
    }
    v0 = hn::Load(d, a);
    v1 = hn::Load(d, c);
  }
}

// Trilinear reconstruction at value-index coordinates (x, y, z) of the global lattice.
template <typename T, class D, class V = hn::Vec<D>>
HWY_INLINE V Sample(D d, const MarchParams& p, V x, V y, V z) {
  const hn::RebindToSigned<D> di;
  using VI = hn::Vec<decltype(di)>;
  V f[3];
  VI l[3];
  V c[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {
    V ca = hn::Min(hn::Max(c[a], hn::Zero(d)), hn::Set(d, p.nMax[a]));
    VI i = hn::Min(hn::ConvertTo(di, hn::Floor(ca)), hn::Set(di, p.iMax[a]));
    f[a] = hn::Sub(ca, hn::ConvertTo(d, i));
    // Lanes past the brick's end (never blended) are clamped so they read inside it.
    l[a] = hn::Min(hn::Max(hn::Sub(i, hn::Set(di, p.storedLo[a])), hn::Zero(di)),
                   hn::Set(di, p.lMax[a]));
  }
  VI off = hn::Add(l[0], hn::Add(hn::Mul(l[1], hn::Set(di, p.size[0])),
                                 hn::Mul(l[2], hn::Set(di, p.size[0] * p.size[1]))));
  VI dy = hn::Set(di, p.strideY), dz = hn::Set(di, p.strideZ);
  V v000, v100, v010, v110, v001, v101, v011, v111;
  LoadPair<T>(d, p.voxels, off, v000, v100);
  LoadPair<T>(d, p.voxels, hn::Add(off, dy), v010, v110);
  LoadPair<T>(d, p.voxels, hn::Add(off, dz), v001, v101);
  LoadPair<T>(d, p.voxels, hn::Add(off, hn::Add(dy, dz)), v011, v111);
  V c00 = hn::MulAdd(f[0], hn::Sub(v100, v000), v000);
  V c10 = hn::MulAdd(f[0], hn::Sub(v110, v010), v010);
  V c01 = hn::MulAdd(f[0], hn::Sub(v101, v001), v001);
  V c11 = hn::MulAdd(f[0], hn::Sub(v111, v011), v011);
  V c0 = hn::MulAdd(f[1], hn::Sub(c10, c00), c00);
  V c1 = hn::MulAdd(f[1], hn::Sub(c11, c01), c01);
  return hn::MulAdd(f[2], hn::Sub(c1, c0), c0);
}

// Classified samples of a run along one ray: premultiplied colour and 1 - alpha per sample.
struct Run {
  static constexpr size_t kMax = 2 * 64;  // two vectors of the widest target
  HWY_ALIGN float r[kMax], g[kMax], b[kMax], clear[kMax];
};

// Classifies samples k0 .. k0+Lanes-1 of one ray into run slots [at, at + Lanes).
template <typename T, bool kShade, class D>
HWY_INLINE void Classify(D d, const MarchParams& p, int64_t k0, double phi, const float ax[3],
                         const float bx[3], const float lightDir[3], Run& run, size_t at) {
  using V = hn::Vec<D>;
  const hn::RebindToSigned<D> di;
  const float dtf = float(p.dt);
  V t = hn::Mul(hn::Add(hn::Add(hn::Iota(d, 0.0f), hn::Set(d, float(k0))), hn::Set(d, float(phi))),
                hn::Set(d, dtf));
  V x = hn::MulAdd(t, hn::Set(d, bx[0]), hn::Set(d, ax[0]));
  V y = hn::MulAdd(t, hn::Set(d, bx[1]), hn::Set(d, ax[1]));
  V z = hn::MulAdd(t, hn::Set(d, bx[2]), hn::Set(d, ax[2]));
  V v = Sample<T>(d, p, x, y, z);
  V u = hn::MulAdd(v, hn::Set(d, p.uScale), hn::Set(d, p.uBias));
  u = hn::Min(hn::Max(u, hn::Zero(d)), hn::Set(d, 1.0f));
  V j = hn::Mul(u, hn::Set(d, 1023.0f));
  auto idx = hn::Min(hn::Max(hn::ConvertTo(di, j), hn::Zero(di)), hn::Set(di, 1022));
  V w = hn::Sub(j, hn::ConvertTo(d, idx));
  auto i4 = hn::ShiftLeft<2>(idx);
  const float* tb = p.table;
  V ch[4];
  if constexpr (hn::MaxLanes(d) >= 4) {
    // Entries j and j+1 as (r,g) and (b,a) pairs: four 64-bit gathers of pairs.
    auto b = hn::ShiftLeft<2>(i4);
    V e0[4], e1[4];
    GatherPairs(d, tb, b, e0[0], e0[1]);
    GatherPairs(d, tb, hn::Add(b, hn::Set(di, 8)), e0[2], e0[3]);
    GatherPairs(d, tb, hn::Add(b, hn::Set(di, 16)), e1[0], e1[1]);
    GatherPairs(d, tb, hn::Add(b, hn::Set(di, 24)), e1[2], e1[3]);
    for (int c = 0; c < 4; ++c) ch[c] = hn::MulAdd(w, hn::Sub(e1[c], e0[c]), e0[c]);
  } else {
    for (int c = 0; c < 4; ++c) {
      V e0 = hn::GatherIndex(d, tb + c, i4);
      V e1 = hn::GatherIndex(d, tb + 4 + c, i4);
      ch[c] = hn::MulAdd(w, hn::Sub(e1, e0), e0);
    }
  }
  if constexpr (std::is_floating_point_v<T>) {
    // NaN samples (missing data) are transparent.
    auto nan = hn::IsNaN(v);
    for (auto& cv : ch) cv = hn::IfThenZeroElse(nan, cv);
  }
  if constexpr (kShade) {
    // Gradient by central differences one value apart, in world units; Blinn-Phong with a
    // headlight (light and view along -ray direction), two-sided, with VisIt's default specular
    // coefficient 0, so ambient plus diffuse (no option sets specular).
    const V one = hn::Set(d, 1.0f);
    V gx = hn::Mul(
        hn::Sub(Sample<T>(d, p, hn::Add(x, one), y, z), Sample<T>(d, p, hn::Sub(x, one), y, z)),
        hn::Set(d, p.gradScale[0]));
    V gy = hn::Mul(
        hn::Sub(Sample<T>(d, p, x, hn::Add(y, one), z), Sample<T>(d, p, x, hn::Sub(y, one), z)),
        hn::Set(d, p.gradScale[1]));
    V gz = hn::Mul(
        hn::Sub(Sample<T>(d, p, x, y, hn::Add(z, one)), Sample<T>(d, p, x, y, hn::Sub(z, one))),
        hn::Set(d, p.gradScale[2]));
    V len2 = hn::MulAdd(gx, gx, hn::MulAdd(gy, gy, hn::Mul(gz, gz)));
    auto flat = hn::Le(len2, hn::Set(d, 1e-20f));
    V inv = hn::Div(one, hn::Sqrt(hn::Max(len2, hn::Set(d, 1e-20f))));
    V ndl = hn::Mul(
        hn::MulAdd(gx, hn::Set(d, lightDir[0]),
                   hn::MulAdd(gy, hn::Set(d, lightDir[1]), hn::Mul(gz, hn::Set(d, lightDir[2])))),
        inv);
    ndl = hn::IfThenElse(flat, one, hn::Abs(ndl));
    V lit = hn::MulAdd(hn::Set(d, p.diffuse), ndl, hn::Set(d, p.ambient));
    for (int c = 0; c < 3; ++c) ch[c] = hn::Mul(ch[c], lit);
  }
  hn::Store(ch[0], d, run.r + at);
  hn::Store(ch[1], d, run.g + at);
  hn::Store(ch[2], d, run.b + at);
  hn::Store(hn::Sub(hn::Set(d, 1.0f), ch[3]), d, run.clear + at);
}

// Front-to-back blending of run slots [0, n) into the ray's colour C and transmittance T
// (A = 1 - T): C += T c, T *= (1 - a). Carrying T keeps one multiply per sample on the serial
// chain. Returns false once the ray is terminated (T <= 1 - ert).
HWY_INLINE bool Blend(const Run& run, size_t n, float tEnd, float rgbT[4], uint64_t& samples) {
  float R = rgbT[0], G = rgbT[1], B = rgbT[2], T = rgbT[3];
  size_t i = 0;
  bool alive = true;
  for (; i < n; ++i) {
    R += T * run.r[i];
    G += T * run.g[i];
    B += T * run.b[i];
    T *= run.clear[i];
    if (T <= tEnd) {
      alive = false;
      ++i;
      break;
    }
  }
  samples += i;
  rgbT[0] = R, rgbT[1] = G, rgbT[2] = B, rgbT[3] = T;
  return alive;
}

// Lattice offset phi in [0, 1) per pixel when jitter is on (a deterministic integer hash).
inline double PixelPhase(int x, int y) {
  uint32_t h = uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return double(h >> 8) / double(1u << 24);
}

// Parametric interval of a ray inside [lo, hi) per axis; a ray lying in a face plane belongs to
// the box on the plane's upper side only, so that neighbouring bricks never share a sample.
inline bool Slab(const Ray& r, const double lo[3], const double hi[3], double& t0, double& t1) {
  t0 = r.tmin, t1 = r.tmax;
  for (int a = 0; a < 3; ++a) {
    double o = r.o[a], dd = r.d[a];
    if (dd == 0) {
      if (o < lo[a] || o >= hi[a]) return false;
      continue;
    }
    double inv = 1.0 / dd;
    double ta = (lo[a] - o) * inv, tb = (hi[a] - o) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

template <typename T, bool kShade, class D>
void MarchTileT(D d, const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  const Camera& cam = *p.camera;
  const size_t lanes = hn::Lanes(d);
  // With termination off, stop only once T is exactly 0: nothing after it can contribute.
  const float tEnd = p.ert >= 1.0f ? 0.0f : 1.0f - p.ert;
  Run run;
  const int M = p.mcCells;
  for (int py = tile.y0; py < tile.y1; ++py)
    for (int px = tile.x0; px < tile.x1; ++px) {
      Ray r = cam.ray(px + 0.5, py + 0.5);
      double t0, t1;
      if (!Slab(r, p.boxLo, p.boxHi, t0, t1)) continue;
      ++st.rays;
      double phi = p.jitter ? PixelPhase(px, py) : 0.0;
      if (p.localLattice) phi = t0 / p.dt - std::floor(t0 / p.dt);
      // Samples t_k = (k + phi) dt with t0 <= t_k < t1, by the same integer rule in every brick.
      int64_t k = int64_t(std::ceil(t0 / p.dt - phi));
      const int64_t kEnd = int64_t(std::ceil(t1 / p.dt - phi));
      float ax[3], bx[3];
      for (int a = 0; a < 3; ++a) {
        ax[a] = float((r.o[a] - p.valueOrigin[a]) * p.invSpacing[a]);
        bx[a] = float(r.d[a] * p.invSpacing[a]);
      }
      float light[3] = {float(-r.d.x), float(-r.d.y), float(-r.d.z)};
      float rgbT[4] = {0, 0, 0, 1};
      while (k < kEnd) {
        if (p.active) {
          // Which macrocell holds sample k? (Split-cell coordinates: nodal cells start at
          // values, zonal cells half a value before them.)
          double t = (double(k) + phi) * p.dt;
          int64_t m[3];
          for (int a = 0; a < 3; ++a) {
            double w = r.o[a] + t * r.d[a];
            int64_t c = int64_t(std::floor((w - p.cellLo[a]) / p.spacing[a]));
            c = std::clamp(c, p.ownedLo[a], p.ownedHi[a] - 1);
            m[a] = (c - p.ownedLo[a]) / M;
          }
          size_t mi = size_t((m[2] * p.mcCount[1] + m[1]) * p.mcCount[0] + m[0]);
          if (!p.active[mi]) {
            // Leave the macrocell: next lattice point at or after its exit.
            double lo[3], hi[3];
            for (int a = 0; a < 3; ++a) {
              int64_t c0 = p.ownedLo[a] + m[a] * M, c1 = std::min(c0 + M, p.ownedHi[a]);
              lo[a] = p.cellLo[a] + double(c0) * p.spacing[a];
              hi[a] = p.cellLo[a] + double(c1) * p.spacing[a];
            }
            double texit = t1;
            for (int a = 0; a < 3; ++a) {
              if (r.d[a] > 0)
                texit = std::min(texit, (hi[a] - r.o[a]) / r.d[a]);
              else if (r.d[a] < 0)
                texit = std::min(texit, (lo[a] - r.o[a]) / r.d[a]);
            }
            int64_t kn = int64_t(std::ceil(texit / p.dt - phi));
            k = std::max(k + 1, kn);
            continue;
          }
        }
        // Two vectors of samples before blending, so their gathers overlap.
        size_t n = size_t(std::min<int64_t>(int64_t(2 * lanes), kEnd - k));
        Classify<T, kShade>(d, p, k, phi, ax, bx, light, run, 0);
        if (n > lanes)
          Classify<T, kShade>(d, p, k + int64_t(lanes), phi, ax, bx, light, run, lanes);
        if (!Blend(run, n, tEnd, rgbT, st.samples)) break;
        k += int64_t(n);
      }
      float* o = out.pixel(px, py);
      o[0] = rgbT[0], o[1] = rgbT[1], o[2] = rgbT[2], o[3] = 1.0f - rgbT[3];
    }
}

template <class D>
void Dispatch(D d, const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  visitScalarType(p.type, [&](auto value) {
    using T = decltype(value);
    if (p.shade)
      MarchTileT<T, true>(d, p, tile, out, st);
    else
      MarchTileT<T, false>(d, p, tile, out, st);
  });
}

void MarchTileNative(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  Dispatch(hn::ScalableTag<float>(), p, tile, out, st);
}
void MarchTileScalar(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  Dispatch(hn::CappedTag<float, 1>(), p, tile, out, st);
}
int NativeLanes() {
  return int(hn::Lanes(hn::ScalableTag<float>()));
}
const char* NativeTarget() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace HWY_NAMESPACE
}  // namespace br
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace br {
HWY_EXPORT(MarchTileNative);
HWY_EXPORT(MarchTileScalar);
HWY_EXPORT(NativeLanes);
HWY_EXPORT(NativeTarget);

void marchTile(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& stats,
               SimdMode mode) {
  if (mode == SimdMode::Scalar)
    HWY_DYNAMIC_DISPATCH(MarchTileScalar)(p, tile, out, stats);
  else
    HWY_DYNAMIC_DISPATCH(MarchTileNative)(p, tile, out, stats);
}

const char* simdTargetName() {
  return HWY_DYNAMIC_DISPATCH(NativeTarget)();
}
int simdLanes() {
  return HWY_DYNAMIC_DISPATCH(NativeLanes)();
}
}  // namespace br
#endif
