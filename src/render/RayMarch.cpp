// The sampling kernel: trilinear reconstruction, classification by the 1024-entry table,
// optional gradient shading and front-to-back blending, on the global sampling lattice.
// SIMD across rays: a packet holds one ray per lane (neighbouring pixels), each lane on its own
// ray's lattice; empty macrocells are left out of each ray's active intervals (RayIntervals.h),
// whose ends are lattice points, so skipping never changes a sample.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/RayMarch.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/cache_control.h>
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <type_traits>
#include <vector>

#include "render/RayIntervals.h"
#include "render/RayMarch.h"

HWY_BEFORE_NAMESPACE();
namespace br {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_TARGET != HWY_SCALAR
// Lane i of the vector is the element at base + bytes[i]: one plain load per lane, the lanes
// joined by halves. On this project's x86 machine (AMD EPYC, docs/perf.md) a 16-lane 32-bit
// hardware gather costs 23 cycles and an 8-lane 64-bit one 10.5; the loads and joins take about
// half of that, and gathers were most of a sample's time.
template <class D>
HWY_INLINE hn::Vec<D> LoadLanes(D d, const uint8_t* base, const int32_t* bytes) {
  if constexpr (hn::MaxLanes(d) == 1) {
    return hn::LoadU(d, reinterpret_cast<const hn::TFromD<D>*>(base + bytes[0]));
  } else {
    const hn::Half<D> dh;
    return hn::Combine(d, LoadLanes(dh, base, bytes + hn::MaxLanes(dh)),
                       LoadLanes(dh, base, bytes));
  }
}

// Vector q of LoadRgba: 128-bit block c holds the 4 floats at base + bytes[4c + q].
template <class D>
HWY_INLINE hn::Vec<D> LoadBlocks(D d, const uint8_t* base, const int32_t* bytes) {
  if constexpr (hn::MaxLanes(d) == 4) {
    return hn::LoadU(d, reinterpret_cast<const float*>(base + bytes[0]));
  } else {
    const hn::Half<D> dh;
    return hn::Combine(d, LoadBlocks(dh, base, bytes + hn::MaxLanes(dh)),
                       LoadBlocks(dh, base, bytes));
  }
}

// The four floats (r, g, b, a) at base + bytes[i] for every lane i, as four vectors: one 16-byte
// load per lane and a 4x4 transpose inside each 128-bit block.
template <class D>
HWY_INLINE void LoadRgba(D d, const uint8_t* base, const int32_t* bytes, hn::Vec<D> ch[4]) {
  const hn::Repartition<double, D> d64;
  hn::Vec<D> q[4];
  for (int i = 0; i < 4; ++i) q[i] = LoadBlocks(d, base, bytes + i);
  const auto t0 = hn::BitCast(d64, hn::InterleaveLower(d, q[0], q[1]));  // r0 r1 g0 g1
  const auto t1 = hn::BitCast(d64, hn::InterleaveLower(d, q[2], q[3]));  // r2 r3 g2 g3
  const auto t2 = hn::BitCast(d64, hn::InterleaveUpper(d, q[0], q[1]));  // b0 b1 a0 a1
  const auto t3 = hn::BitCast(d64, hn::InterleaveUpper(d, q[2], q[3]));  // b2 b3 a2 a3
  ch[0] = hn::BitCast(d, hn::InterleaveLower(d64, t0, t1));
  ch[1] = hn::BitCast(d, hn::InterleaveUpper(d64, t0, t1));
  ch[2] = hn::BitCast(d, hn::InterleaveLower(d64, t2, t3));
  ch[3] = hn::BitCast(d, hn::InterleaveUpper(d64, t2, t3));
}
#endif

// The two values a 32-bit word holds at its first element of a 1- or 2-byte type T (x
// neighbours: the brick is padded so the word of the last value stays inside it), as floats.
template <typename T, class D, class VI>
HWY_INLINE void SplitPair(D d, VI w, hn::Vec<D>& v0, hn::Vec<D>& v1) {
  const hn::RebindToSigned<D> di;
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
}

// Types whose x neighbours come with one load per lane (a 32-bit word or a pair of floats).
template <typename T>
constexpr bool kPairLoads = sizeof(T) <= 2 || std::is_same_v<T, float>;

// Loads the values at element offsets `off` and `off + 1` (x neighbours) as floats, by the
// 1-lane kernel and the types without pair loads.
template <typename T, class D, class VI>
HWY_INLINE void LoadPair(D d, const void* base, VI off, hn::Vec<D>& v0, hn::Vec<D>& v1) {
  const hn::RebindToSigned<D> di;
  if constexpr (sizeof(T) == 1 || sizeof(T) == 2) {
    const auto* b32 = static_cast<const int32_t*>(base);
    SplitPair<T>(d, hn::GatherOffset(di, b32, sizeof(T) == 1 ? off : hn::ShiftLeft<1>(off)), v0,
                 v1);
  } else if constexpr (std::is_same_v<T, float>) {
    const auto* bf = static_cast<const float*>(base);
    v0 = hn::GatherIndex(d, bf, off);
    v1 = hn::GatherIndex(d, bf, hn::Add(off, hn::Set(di, 1)));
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

// x-neighbour pairs of values around each lane's element offset `off`: at(delta) loads the
// values at off + delta and off + delta + 1. The pair-load path stores the byte offsets once, so
// every further pair is plain loads from a shifted base.
template <typename T, class D>
class Pairs {
 public:
  using V = hn::Vec<D>;
  using VI = hn::Vec<hn::RebindToSigned<D>>;
  Pairs(D d, const MarchParams& p, VI off) : d_(d), p_(p), off_(off) {
#if HWY_TARGET != HWY_SCALAR
    if constexpr (kLoads) {
      const hn::RebindToSigned<D> di;
      hn::Store(hn::Mul(off, hn::Set(di, int32_t(sizeof(T)))), di, bytes_);
    }
#endif
  }
  void at(int32_t delta, V& v0, V& v1) const {
#if HWY_TARGET != HWY_SCALAR
    if constexpr (kLoads) {
      const uint8_t* row =
          static_cast<const uint8_t*>(p_.voxels) + ptrdiff_t(delta) * ptrdiff_t(sizeof(T));
      if constexpr (std::is_same_v<T, float>) {
        const hn::Repartition<uint64_t, D> d64;
        const auto lo = hn::BitCast(d_, LoadLanes(d64, row, bytes_));
        const auto hi = hn::BitCast(d_, LoadLanes(d64, row, bytes_ + N / 2));
        v0 = hn::ConcatEven(d_, hi, lo);
        v1 = hn::ConcatOdd(d_, hi, lo);
      } else {
        SplitPair<T>(d_, LoadLanes(hn::RebindToSigned<D>(), row, bytes_), v0, v1);
      }
      return;
    }
#endif
    const hn::RebindToSigned<D> di;
    LoadPair<T>(d_, p_.voxels, hn::Add(off_, hn::Set(di, delta)), v0, v1);
  }

 private:
  static constexpr size_t N = hn::MaxLanes(D());
  static constexpr bool kLoads = N >= 4 && kPairLoads<T>;
  D d_;
  const MarchParams& p_;
  VI off_;
  HWY_ALIGN int32_t bytes_[N];
};

// Each lane's cell: the weights inside it and its local first corner per axis (unclamped: lanes
// past the brick's end read clamped corners and are never blended).
template <class D>
struct Cell {
  hn::Vec<D> f[3];
  hn::Vec<hn::RebindToSigned<D>> l[3];
};

template <class D, class V = hn::Vec<D>>
HWY_INLINE Cell<D> Locate(D d, const MarchParams& p, V x, V y, V z) {
  const hn::RebindToSigned<D> di;
  Cell<D> c;
  const V pos[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) {
    V ca = hn::Min(hn::Max(pos[a], hn::Zero(d)), hn::Set(d, p.nMax[a]));
    const auto i = hn::Min(hn::ConvertTo(di, hn::Floor(ca)), hn::Set(di, p.iMax[a]));
    c.f[a] = hn::Sub(ca, hn::ConvertTo(d, i));
    c.l[a] = hn::Sub(i, hn::Set(di, p.storedLo[a]));
  }
  return c;
}

// Each lane's local first corner clamped into the brick ([0, lMax] per axis), and its element
// offset.
template <class VI>
HWY_INLINE VI CornerOffset(const MarchParams& p, const VI l[3], VI clamped[3]) {
  const hn::DFromV<VI> di;
  for (int a = 0; a < 3; ++a)
    clamped[a] = hn::Min(hn::Max(l[a], hn::Zero(di)), hn::Set(di, p.lMax[a]));
  return hn::Add(clamped[0], hn::Add(hn::Mul(clamped[1], hn::Set(di, p.size[0])),
                                     hn::Mul(clamped[2], hn::Set(di, p.size[0] * p.size[1]))));
}

// Linear interpolation a + f (b - a), the kernel's one form of it.
template <class V>
HWY_INLINE V Lerp(V f, V a, V b) {
  return hn::MulAdd(f, hn::Sub(b, a), a);
}

// Trilinear reconstruction at value-index coordinates (x, y, z) of the global lattice.
template <typename T, class D, class V = hn::Vec<D>>
HWY_INLINE V Sample(D d, const MarchParams& p, V x, V y, V z) {
  const Cell<D> c = Locate(d, p, x, y, z);
  hn::Vec<hn::RebindToSigned<D>> l[3];
  const Pairs<T, D> pairs(d, p, CornerOffset(p, c.l, l));
  V v[8];
  const int32_t rows[4] = {0, p.strideY, p.strideZ, p.strideY + p.strideZ};
  for (int r = 0; r < 4; ++r) pairs.at(rows[r], v[2 * r], v[2 * r + 1]);
  const V c00 = Lerp(c.f[0], v[0], v[1]), c10 = Lerp(c.f[0], v[2], v[3]);
  const V c01 = Lerp(c.f[0], v[4], v[5]), c11 = Lerp(c.f[0], v[6], v[7]);
  return Lerp(c.f[2], Lerp(c.f[1], c00, c10), Lerp(c.f[1], c01, c11));
}

// A sample and its gradient by central differences one value apart, in value units per value
// index: the trilinear values at +-1 on each axis.
template <class V>
struct Sampled {
  V v, g[3];
};

// The gradient from seven separate reconstructions, each clamping its own coordinate: the
// reference the shared form below is tested against (RenderSettings::separateGradients).
template <typename T, class D, class V = hn::Vec<D>>
HWY_INLINE Sampled<V> SampleGradientSeparately(D d, const MarchParams& p, V x, V y, V z) {
  const V one = hn::Set(d, 1.0f);
  Sampled<V> s;
  s.v = Sample<T>(d, p, x, y, z);
  s.g[0] = hn::Sub(Sample<T>(d, p, hn::Add(x, one), y, z), Sample<T>(d, p, hn::Sub(x, one), y, z));
  s.g[1] = hn::Sub(Sample<T>(d, p, x, hn::Add(y, one), z), Sample<T>(d, p, x, hn::Sub(y, one), z));
  s.g[2] = hn::Sub(Sample<T>(d, p, x, y, hn::Add(z, one)), Sample<T>(d, p, x, y, hn::Sub(z, one)));
  return s;
}

// The sample and its gradient from the 32 values around the cell, shared between the seven
// reconstructions (16 pair loads instead of 7 x 4), every reconstruction with the sample's own
// weights. A neighbour index outside the brick's stored values is clamped to them, which at the
// volume's faces is the volume's edge value (as clamping the coordinate does); inside the volume
// the ghost layers (2 when shading) keep every blended lane's neighbours stored.
template <typename T, class D, class V = hn::Vec<D>>
HWY_INLINE Sampled<V> SampleGradient(D d, const MarchParams& p, V x, V y, V z) {
  const hn::RebindToSigned<D> di;
  using VI = hn::Vec<decltype(di)>;
  const Cell<D> c = Locate(d, p, x, y, z);
  VI l[3], lo[3], hi[3];  // clamped first corner; whether a lower / upper neighbour is stored
  const VI off = CornerOffset(p, c.l, l);
  for (int a = 0; a < 3; ++a) {
    lo[a] = hn::VecFromMask(di, hn::Gt(l[a], hn::Zero(di)));                // -1 where l > 0
    hi[a] = hn::VecFromMask(di, hn::Lt(l[a], hn::Set(di, p.size[a] - 2)));  // -1 where l+2 stored
  }
  const VI sy = hn::Set(di, p.strideY), sz = hn::Set(di, p.strideZ);
  const V fx = c.f[0], fy = c.f[1], fz = c.f[2];
  // Along x, pairs from l - 1 and l + 1, each clamped into the row.
  const auto xLo = hn::RebindMask(d, hn::Lt(lo[0], hn::Zero(di)));
  const auto xHi = hn::RebindMask(d, hn::Lt(hi[0], hn::Zero(di)));
  const Pairs<T, D> xm(d, p, hn::Add(off, lo[0]));
  const Pairs<T, D> xp(d, p, hn::Sub(off, hi[0]));
  V cx[2][2], cxm[2][2], cxp[2][2];  // x-interpolated at x, x - 1, x + 1 for rows y+dy, z+dz
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const int32_t row = dy * p.strideY + dz * p.strideZ;
      V m0, m1, p0, p1;
      xm.at(row, m0, m1);
      xp.at(row, p0, p1);
      const V a0 = hn::IfThenElse(xLo, m1, m0), a1 = hn::IfThenElse(xHi, p0, p1);
      cx[dy][dz] = Lerp(fx, a0, a1);
      cxm[dy][dz] = Lerp(fx, m0, a0);
      cxp[dy][dz] = Lerp(fx, a1, p1);
    }
  // Rows at y - 1 and y + 2 (per z + e), and at z - 1 and z + 2 (per y + e), clamped likewise.
  const Pairs<T, D> ym(d, p, hn::Sub(off, hn::And(lo[1], sy)));
  const Pairs<T, D> yp(d, p, hn::Add(off, hn::Add(sy, hn::And(hi[1], sy))));
  const Pairs<T, D> zm(d, p, hn::Sub(off, hn::And(lo[2], sz)));
  const Pairs<T, D> zp(d, p, hn::Add(off, hn::Add(sz, hn::And(hi[2], sz))));
  V yM[2], yP[2], zM[2], zP[2];
  for (int e = 0; e < 2; ++e) {
    V a0, a1;
    ym.at(e * p.strideZ, a0, a1);
    yM[e] = Lerp(fx, a0, a1);
    yp.at(e * p.strideZ, a0, a1);
    yP[e] = Lerp(fx, a0, a1);
    zm.at(e * p.strideY, a0, a1);
    zM[e] = Lerp(fx, a0, a1);
    zp.at(e * p.strideY, a0, a1);
    zP[e] = Lerp(fx, a0, a1);
  }
  auto tri = [&](const V q[2][2]) {
    return Lerp(fz, Lerp(fy, q[0][0], q[1][0]), Lerp(fy, q[0][1], q[1][1]));
  };
  Sampled<V> s;
  s.v = tri(cx);
  s.g[0] = hn::Sub(tri(cxp), tri(cxm));
  const V yPlus = Lerp(fz, Lerp(fy, cx[1][0], yP[0]), Lerp(fy, cx[1][1], yP[1]));
  const V yMinus = Lerp(fz, Lerp(fy, yM[0], cx[0][0]), Lerp(fy, yM[1], cx[0][1]));
  s.g[1] = hn::Sub(yPlus, yMinus);
  const V zPlus = Lerp(fz, Lerp(fy, cx[0][1], cx[1][1]), Lerp(fy, zP[0], zP[1]));
  const V zMinus = Lerp(fz, Lerp(fy, zM[0], zM[1]), Lerp(fy, cx[0][0], cx[1][0]));
  s.g[2] = hn::Sub(zPlus, zMinus);
  // A coordinate clamped to the lattice (the outer half cell of zonal data) moves the sample but
  // not its neighbours at +-1: those lanes take the separate reconstructions, lane by lane.
  // Nodal positions leave the lattice only by rounding (the box is the lattice's), where both
  // forms agree to rounding too.
  if (!p.zonal) return s;
  const V pos[3] = {x, y, z};
  auto outside = hn::Or(hn::Lt(x, hn::Zero(d)), hn::Gt(x, hn::Set(d, p.nMax[0])));
  for (int a = 1; a < 3; ++a)
    outside =
        hn::Or(outside, hn::Or(hn::Lt(pos[a], hn::Zero(d)), hn::Gt(pos[a], hn::Set(d, p.nMax[a]))));
  if (!hn::AllFalse(d, outside)) {
    const Sampled<V> e = SampleGradientSeparately<T>(d, p, x, y, z);
    for (int a = 0; a < 3; ++a) s.g[a] = hn::IfThenElse(outside, e.g[a], s.g[a]);
  }
  return s;
}

// A classified sample per lane: premultiplied colour and 1 - alpha.
template <class V>
struct Classified {
  V r, g, b, clear;
};

// Classifies the samples at value-index coordinates (x, y, z), one per lane.
template <typename T, bool kShade, class D, class V = hn::Vec<D>>
HWY_INLINE Classified<V> Classify(D d, const MarchParams& p, V x, V y, V z, const V light[3]) {
  const hn::RebindToSigned<D> di;
  Sampled<V> s;
  if constexpr (kShade)
    s = p.separateGradients ? SampleGradientSeparately<T>(d, p, x, y, z)
                            : SampleGradient<T>(d, p, x, y, z);
  else
    s.v = Sample<T>(d, p, x, y, z);
  const V v = s.v;
  V u = hn::MulAdd(v, hn::Set(d, p.uScale), hn::Set(d, p.uBias));
  u = hn::Min(hn::Max(u, hn::Zero(d)), hn::Set(d, 1.0f));
  V j = hn::Mul(u, hn::Set(d, 1023.0f));
  auto idx = hn::Min(hn::Max(hn::ConvertTo(di, j), hn::Zero(di)), hn::Set(di, 1022));
  V w = hn::Sub(j, hn::ConvertTo(d, idx));
  const float* tb = p.table;
  V ch[4];
#if HWY_TARGET != HWY_SCALAR
  if constexpr (hn::MaxLanes(d) >= 4) {
    // Entries j and j+1 (16 bytes each): a 16-byte load of each per lane.
    HWY_ALIGN int32_t bytes[hn::MaxLanes(d)];
    hn::Store(hn::ShiftLeft<4>(idx), di, bytes);
    const auto* tb8 = reinterpret_cast<const uint8_t*>(tb);
    V e0[4], e1[4];
    LoadRgba(d, tb8, bytes, e0);
    LoadRgba(d, tb8 + 16, bytes, e1);
    for (int c = 0; c < 4; ++c) ch[c] = hn::MulAdd(w, hn::Sub(e1[c], e0[c]), e0[c]);
  } else
#endif
  {
    const auto i4 = hn::ShiftLeft<2>(idx);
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
    // The gradient in world units; Blinn-Phong with a headlight (light and view along -ray
    // direction), two-sided, with VisIt's default specular coefficient 0, so ambient plus
    // diffuse (no option sets specular).
    const V one = hn::Set(d, 1.0f);
    const V gx = hn::Mul(s.g[0], hn::Set(d, p.gradScale[0]));
    const V gy = hn::Mul(s.g[1], hn::Set(d, p.gradScale[1]));
    const V gz = hn::Mul(s.g[2], hn::Set(d, p.gradScale[2]));
    V len2 = hn::MulAdd(gx, gx, hn::MulAdd(gy, gy, hn::Mul(gz, gz)));
    auto flat = hn::Le(len2, hn::Set(d, 1e-20f));
    V inv = hn::Div(one, hn::Sqrt(hn::Max(len2, hn::Set(d, 1e-20f))));
    V ndl = hn::Mul(hn::MulAdd(gx, light[0], hn::MulAdd(gy, light[1], hn::Mul(gz, light[2]))), inv);
    ndl = hn::IfThenElse(flat, one, hn::Abs(ndl));
    V lit = hn::MulAdd(hn::Set(d, p.diffuse), ndl, hn::Set(d, p.ambient));
    for (int c = 0; c < 3; ++c) ch[c] = hn::Mul(ch[c], lit);
  }
  return {ch[0], ch[1], ch[2], hn::Sub(hn::Set(d, 1.0f), ch[3])};
}

// Prefetches the voxel rows of each lane's cell at sample k (its position o + k s): the rows at
// (y, z), (y + 1, z), (y, z + 1) and (y + 1, z + 1), from each row's first value. A prefetch never
// faults, so nothing is clamped. In a brick far larger than the caches a step's rows come from
// memory; asked for MarchParams::prefetch samples ahead they arrive in time (docs/perf.md).
template <typename T, class D, class V = hn::Vec<D>>
HWY_INLINE void Prefetch(D d, const MarchParams& p, V k, V ox, V oy, V oz, V sx, V sy, V sz) {
#if HWY_TARGET != HWY_SCALAR
  const hn::RebindToSigned<D> di;
  constexpr size_t N = hn::MaxLanes(d);
  const auto ix = hn::Sub(hn::ConvertTo(di, hn::MulAdd(k, sx, ox)), hn::Set(di, p.storedLo[0]));
  const auto iy = hn::Sub(hn::ConvertTo(di, hn::MulAdd(k, sy, oy)), hn::Set(di, p.storedLo[1]));
  const auto iz = hn::Sub(hn::ConvertTo(di, hn::MulAdd(k, sz, oz)), hn::Set(di, p.storedLo[2]));
  const auto off = hn::Add(
      ix, hn::Add(hn::Mul(iy, hn::Set(di, p.strideY)), hn::Mul(iz, hn::Set(di, p.strideZ))));
  HWY_ALIGN int32_t e[N];
  hn::Store(off, di, e);
  const T* v = static_cast<const T*>(p.voxels);
  const ptrdiff_t sY = p.strideY, sZ = p.strideZ;
  for (size_t i = 0; i < N; ++i) {
    const T* a = v + e[i];
    hwy::Prefetch(a);
    hwy::Prefetch(a + sY);
    hwy::Prefetch(a + sZ);
    hwy::Prefetch(a + sY + sZ);
  }
#else
  (void)d, (void)p, (void)k, (void)ox, (void)oy, (void)oz, (void)sx, (void)sy, (void)sz;
#endif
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

// The packet's rays between events, one per lane, in structure-of-arrays form: the sampling loop
// holds these in vectors and touches memory only when a lane's ray starts, changes interval or
// ends. Sample k of lane i is at value-index coordinates o + k s (k in float: exact below 2^24).
template <size_t N>
struct Packet {
  HWY_ALIGN float ox[N], oy[N], oz[N], sx[N], sy[N], sz[N];
  HWY_ALIGN float lx[N], ly[N], lz[N];  // headlight: towards the eye, -ray direction
  HWY_ALIGN float k[N], kEnd[N];        // next sample, end of the current interval
  HWY_ALIGN float r[N], g[N], b[N], tr[N];
  int px[N], py[N];       // px < 0: the lane holds no ray
  MacrocellWalk walk[N];  // the lane's further intervals
};

// Pixels of a tile in packet order: PW x PH blocks, row by row, lanes row-major inside a block.
struct PixelOrder {
  Rect tile;
  int pw, ph;
  int64_t at = 0, count;
  PixelOrder(const Rect& t, int w, int h) : tile(t), pw(w), ph(h) {
    const int64_t bw = (t.width() + w - 1) / w, bh = (t.height() + h - 1) / h;
    count = t.empty() ? 0 : bw * bh * w * h;
  }
  // The next position; false at the end. (x, y) may lie outside the tile (a hole).
  bool next(int& x, int& y) {
    if (at >= count) return false;
    const int64_t per = int64_t(pw) * ph, blocksX = (tile.width() + pw - 1) / pw;
    const int64_t blk = at / per, lane = at % per;
    x = tile.x0 + int((blk % blocksX) * pw + lane % pw);
    y = tile.y0 + int((blk / blocksX) * ph + lane / pw);
    ++at;
    return true;
  }
};

#ifndef BR_NO_CONTRACT
#if defined(__GNUC__) && !defined(__clang__)
// GCC fuses a multiply and an add of vectors into one FMA unless told not to (clang does not
// fuse across intrinsics).
#define BR_NO_CONTRACT __attribute__((optimize("fp-contract=off")))
#else
#define BR_NO_CONTRACT
#endif
#endif

// The tile's next rays in packet order, C at a time: the camera's rays through the pixel centres
// and their slabs through the owned box, computed in double vectors by the operations of
// Camera::ray and Slab in their order (no contraction: the same bits as those).
template <class D>
class TileRays {
 public:
  using DD = hn::CappedTag<double, hn::MaxLanes(D())>;
  static constexpr size_t C = 64;
  static_assert(C % hn::MaxLanes(DD()) == 0, "whole vectors of rays");
  TileRays(const MarchParams& p, const Rect& tile, int pw, int ph)
      : p_(p), tile_(tile), order_(tile, pw, ph) {}
  // The next position's pixel, ray and segment in the box (hit false: it misses the box, or the
  // position is outside the tile); false when the tile has no position left.
  bool next(int& x, int& y, Ray& r, double& t0, double& t1, bool& hit) {
    if (at_ == n_ && !fill()) return false;
    const size_t j = at_++;
    x = x_[j], y = y_[j];
    for (int a = 0; a < 3; ++a) r.o[a] = o_[a][j], r.d[a] = d_[a][j];
    r.tmin = tmin_[j], r.tmax = tmax_[j];
    t0 = t0_[j], t1 = t1_[j];
    hit = x < tile_.x1 && y < tile_.y1 && t0 < t1;
    return true;
  }

 private:
  BR_NO_CONTRACT bool fill() {
    n_ = at_ = 0;
    int x, y;
    while (n_ < C && order_.next(x, y)) x_[n_] = x, y_[n_] = y, ++n_;
    if (n_ == 0) return false;
    const DD dd;
    using VD = hn::Vec<DD>;
    const Camera& cam = *p_.camera;
    constexpr size_t K = hn::MaxLanes(dd);
    for (size_t b = 0; b < n_; b += K) {
      HWY_ALIGN double px[K], py[K];
      for (size_t l = 0; l < K; ++l) {
        const size_t j = std::min(b + l, n_ - 1);
        px[l] = x_[j] + 0.5, py[l] = y_[j] + 0.5;
      }
      const VD two = hn::Set(dd, 2.0), one = hn::Set(dd, 1.0);
      const VD sx =
          hn::Mul(hn::Sub(hn::Mul(hn::Div(hn::Sub(hn::Load(dd, px), hn::Set(dd, cam.panX)),
                                          hn::Set(dd, double(cam.width))),
                                  two),
                          one),
                  hn::Set(dd, cam.halfWidth));
      const VD sy =
          hn::Mul(hn::Sub(one, hn::Mul(hn::Div(hn::Add(hn::Load(dd, py), hn::Set(dd, cam.panY)),
                                               hn::Set(dd, double(cam.height))),
                                       two)),
                  hn::Set(dd, cam.halfHeight));
      VD o[3], dir[3], tmin, tmax;
      const double along = cam.perspective ? cam.distance : cam.zNear;
      for (int a = 0; a < 3; ++a) {
        // (eye + forward * along + right * sx + up * sy)[a], in Vec3's order
        const VD q = hn::Add(hn::Add(hn::Set(dd, cam.eye[a] + cam.forward[a] * along),
                                     hn::Mul(hn::Set(dd, cam.right[a]), sx)),
                             hn::Mul(hn::Set(dd, cam.up[a]), sy));
        if (cam.perspective)
          o[a] = hn::Set(dd, cam.eye[a]), dir[a] = hn::Sub(q, hn::Set(dd, cam.eye[a]));
        else
          o[a] = q, dir[a] = hn::Set(dd, cam.forward[a]);
      }
      if (cam.perspective) {
        // normalize(): v * (1 / |v|) where |v| > 0; then t to the clip planes along forward
        const VD len = hn::Sqrt(hn::Add(hn::Add(hn::Mul(dir[0], dir[0]), hn::Mul(dir[1], dir[1])),
                                        hn::Mul(dir[2], dir[2])));
        const auto pos = hn::Gt(len, hn::Zero(dd));
        const VD inv = hn::Div(one, len);
        for (auto& v : dir) v = hn::IfThenElse(pos, hn::Mul(v, inv), v);
        const VD c = hn::Add(hn::Add(hn::Mul(dir[0], hn::Set(dd, cam.forward[0])),
                                     hn::Mul(dir[1], hn::Set(dd, cam.forward[1]))),
                             hn::Mul(dir[2], hn::Set(dd, cam.forward[2])));
        tmin = hn::Div(hn::Set(dd, cam.zNear), c), tmax = hn::Div(hn::Set(dd, cam.zFar), c);
      } else {
        tmin = hn::Zero(dd), tmax = hn::Set(dd, cam.zFar - cam.zNear);
      }
      // Slab(): per axis, a ray parallel to the faces is in or out; std::max and std::min's
      // choice on ties is kept by selects.
      VD t0 = tmin, t1 = tmax;
      auto out = hn::Lt(t1, t0);  // false
      for (int a = 0; a < 3; ++a) {
        const VD lo = hn::Set(dd, p_.boxLo[a]), hi = hn::Set(dd, p_.boxHi[a]);
        const auto flat = hn::Eq(dir[a], hn::Zero(dd));
        out = hn::Or(out, hn::And(flat, hn::Or(hn::Lt(o[a], lo), hn::Ge(o[a], hi))));
        const VD inv = hn::Div(one, hn::IfThenElse(flat, one, dir[a]));
        VD ta = hn::Mul(hn::Sub(lo, o[a]), inv), tb = hn::Mul(hn::Sub(hi, o[a]), inv);
        const auto swap = hn::Gt(ta, tb);
        const VD ta2 = hn::IfThenElse(swap, tb, ta), tb2 = hn::IfThenElse(swap, ta, tb);
        t0 = hn::IfThenElse(flat, t0, hn::IfThenElse(hn::Lt(t0, ta2), ta2, t0));
        t1 = hn::IfThenElse(flat, t1, hn::IfThenElse(hn::Lt(tb2, t1), tb2, t1));
      }
      // A ray out of the box on a parallel axis: an empty segment.
      t0 = hn::IfThenElse(out, hn::Set(dd, 1.0), t0), t1 = hn::IfThenElse(out, hn::Zero(dd), t1);
      for (int a = 0; a < 3; ++a)
        hn::StoreU(o[a], dd, o_[a] + b), hn::StoreU(dir[a], dd, d_[a] + b);
      hn::StoreU(tmin, dd, tmin_ + b), hn::StoreU(tmax, dd, tmax_ + b);
      hn::StoreU(t0, dd, t0_ + b), hn::StoreU(t1, dd, t1_ + b);
    }
    return true;
  }
  const MarchParams& p_;
  Rect tile_;
  PixelOrder order_;
  size_t at_ = 0, n_ = 0;
  int x_[C], y_[C];
  double o_[3][C], d_[3][C], tmin_[C], tmax_[C], t0_[C], t1_[C];
};

// Starts lane i on pixel (px, py)'s ray r, whose segment in the box is [t0, t1), t0 < t1.
template <size_t N>
void StartLane(const MarchParams& p, Packet<N>& P, size_t i, int px, int py, const Ray& r,
               double t0, double t1) {
  P.k[i] = P.kEnd[i] = 0;
  double phi = p.jitter ? PixelPhase(px, py) : 0.0;
  if (p.localLattice) phi = t0 / p.dt - std::floor(t0 / p.dt);
  // With skipping, a segment that misses the inactive macrocells' box needs no walk.
  bool allActive = !p.active;
  if (!allActive && p.missInactive) {
    Ray seg = r;
    seg.tmin = t0, seg.tmax = t1;
    double s0, s1;
    allActive = !Slab(seg, p.inactiveLo, p.inactiveHi, s0, s1);
  }
  P.walk[i].start(p, r, t0, t1, phi, allActive);
  P.px[i] = px, P.py[i] = py;
  P.r[i] = P.g[i] = P.b[i] = 0, P.tr[i] = 1;
  LatticeInterval iv;
  if (P.walk[i].next(iv)) P.k[i] = float(iv.k0), P.kEnd[i] = float(iv.k1);
  const double pd = phi * p.dt;
  float* o[3] = {P.ox, P.oy, P.oz};
  float* s[3] = {P.sx, P.sy, P.sz};
  for (int a = 0; a < 3; ++a) {
    o[a][i] = float((r.o[a] + pd * r.d[a] - p.valueOrigin[a]) * p.invSpacing[a]);
    s[a][i] = float(r.d[a] * p.dt * p.invSpacing[a]);
  }
  P.lx[i] = float(-r.d.x), P.ly[i] = float(-r.d.y), P.lz[i] = float(-r.d.z);
}

template <size_t N>
void FinishLane(Packet<N>& P, size_t i, PartialImage& out) {
  float* o = out.pixel(P.px[i], P.py[i]);
  o[0] = P.r[i], o[1] = P.g[i], o[2] = P.b[i], o[3] = 1.0f - P.tr[i];
  P.px[i] = -1;
  P.k[i] = P.kEnd[i] = 0;
}

// Marches the tile's rays in M packets of neighbouring pixels, one ray per lane, each lane on its
// own ray's lattice. The M packets are independent chains in one loop iteration, for the loads of
// one to overlap the arithmetic of the other (M = 2 measured slower than 1, docs/perf.md); a lane
// computes the same operations in the same order whatever M, so the image is the same bit for bit.
// Once every lane has ended its interval or ray, each lane moves to its ray's next interval or
// takes the tile's next ray (waiting for the packet's others: +10-15% over refilling a lane at
// once, which the gathers of the first kernel had favoured by 5%, docs/perf.md).
template <typename T, bool kShade, size_t M, bool kPrefetch, class D>
void MarchTileT(D d, const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  using V = hn::Vec<D>;
  using Mask = hn::Mask<D>;
  constexpr size_t N = hn::MaxLanes(d), L = M * N;
  constexpr int PW = N >= 16 ? 4 : (N >= 4 ? 2 : 1), PH = int(N) / PW;
  static_assert(PW * PH == int(N), "packets are PW x PH pixels");
  // With termination off, stop only once T is exactly 0: nothing after it can contribute.
  const float tEnd = p.ert >= 1.0f ? 0.0f : 1.0f - p.ert;
  Packet<L> P{};
  TileRays<D> rays(p, tile, PW, PH);
  int x, y;
  Ray ray;
  double t0, t1;
  bool hit;
  auto take = [&](size_t i) {  // the lane's next ray: false when the tile has none left
    while (rays.next(x, y, ray, t0, t1, hit)) {
      if (!hit) continue;
      StartLane(p, P, i, x, y, ray, t0, t1);
      ++st.rays;
      if (P.k[i] < P.kEnd[i]) return true;
      FinishLane(P, i, out);  // met the box, but no sample to take
    }
    P.px[i] = -1;
    P.k[i] = P.kEnd[i] = 0;
    return false;
  };
  bool more = true;
  for (size_t i = 0; i < L; ++i) more = take(i) && more;
  const V one = hn::Set(d, 1.0f), tEndV = hn::Set(d, tEnd);
  const V pfAhead = hn::Set(d, float(p.prefetch));
  for (;;) {
    V ox[M], oy[M], oz[M], sx[M], sy[M], sz[M], k[M], kEnd[M], R[M], G[M], B[M], Tr[M];
    V light[M][3];
    Mask live[M];
    bool any = false;
    size_t idle = 0;  // lanes without a live ray (only once the tile has no ray left)
    for (size_t j = 0; j < M; ++j) {
      const size_t o = j * N;
      ox[j] = hn::Load(d, P.ox + o), oy[j] = hn::Load(d, P.oy + o), oz[j] = hn::Load(d, P.oz + o);
      sx[j] = hn::Load(d, P.sx + o), sy[j] = hn::Load(d, P.sy + o), sz[j] = hn::Load(d, P.sz + o);
      k[j] = hn::Load(d, P.k + o), kEnd[j] = hn::Load(d, P.kEnd + o);
      R[j] = hn::Load(d, P.r + o), G[j] = hn::Load(d, P.g + o), B[j] = hn::Load(d, P.b + o);
      Tr[j] = hn::Load(d, P.tr + o);
      light[j][0] = hn::Load(d, P.lx + o), light[j][1] = hn::Load(d, P.ly + o);
      light[j][2] = hn::Load(d, P.lz + o);
      live[j] = hn::And(hn::Lt(k[j], kEnd[j]), hn::Gt(Tr[j], tEndV));
      any = any || !hn::AllFalse(d, live[j]);
      idle += N - hn::CountTrue(d, live[j]);
    }
    // While the tile has rays left, the packets march until all their lanes have ended: the
    // lanes then start together on neighbouring pixels, whose samples share cache lines (a lane
    // refilled at once goes its own way; docs/perf.md). After the tile's last ray, every end is
    // an event, for a lane to move on to its next interval.
    const size_t batch = more ? L : idle + 1;
    uint64_t samples = 0;
    while (any) {
      size_t ended = 0;
      any = false;
      for (size_t j = 0; j < M; ++j) {
        const V px = hn::MulAdd(k[j], sx[j], ox[j]), py = hn::MulAdd(k[j], sy[j], oy[j]),
                pz = hn::MulAdd(k[j], sz[j], oz[j]);
        if constexpr (kPrefetch)
          Prefetch<T>(d, p, hn::Add(k[j], pfAhead), ox[j], oy[j], oz[j], sx[j], sy[j], sz[j]);
        const Classified<V> c = Classify<T, kShade>(d, p, px, py, pz, light[j]);
        R[j] = hn::IfThenElse(live[j], hn::MulAdd(Tr[j], c.r, R[j]), R[j]);
        G[j] = hn::IfThenElse(live[j], hn::MulAdd(Tr[j], c.g, G[j]), G[j]);
        B[j] = hn::IfThenElse(live[j], hn::MulAdd(Tr[j], c.b, B[j]), B[j]);
        Tr[j] = hn::IfThenElse(live[j], hn::Mul(Tr[j], c.clear), Tr[j]);
        samples += hn::CountTrue(d, live[j]);
        k[j] = hn::Add(k[j], one);
        const Mask still = hn::And(hn::Lt(k[j], kEnd[j]), hn::Gt(Tr[j], tEndV));
        live[j] = still;
        const size_t n = hn::CountTrue(d, still);
        ended += N - n;
        any = any || n > 0;
      }
      if (ended >= batch) break;
    }
    st.samples += samples;
    for (size_t j = 0; j < M; ++j) {
      const size_t o = j * N;
      hn::Store(k[j], d, P.k + o);
      hn::Store(R[j], d, P.r + o), hn::Store(G[j], d, P.g + o), hn::Store(B[j], d, P.b + o);
      hn::Store(Tr[j], d, P.tr + o);
    }
    bool anyLive = false;
    for (size_t i = 0; i < L; ++i) {
      if (P.px[i] < 0 || (P.k[i] < P.kEnd[i] && P.tr[i] > tEnd)) {
        anyLive = anyLive || P.px[i] >= 0;
        continue;
      }
      LatticeInterval n;
      if (P.tr[i] > tEnd && P.walk[i].next(n)) {
        P.k[i] = float(n.k0), P.kEnd[i] = float(n.k1);
        anyLive = true;
        continue;
      }
      FinishLane(P, i, out);
      if (more) more = take(i);
      anyLive = anyLive || P.px[i] >= 0;
    }
    if (anyLive) continue;
    if (!more) return;
  }
}
template <class D>
void Dispatch(D d, const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  visitScalarType(p.type, [&](auto value) {
    using T = decltype(value);
    auto run = [&](auto shade) {
      constexpr bool kShade = decltype(shade)::value;
      if (p.packets >= 2)
        MarchTileT<T, kShade, 2, false>(d, p, tile, out, st);
      else if (p.prefetch > 0)
        MarchTileT<T, kShade, 1, true>(d, p, tile, out, st);
      else
        MarchTileT<T, kShade, 1, false>(d, p, tile, out, st);
    };
    if (p.shade)
      run(std::true_type());
    else
      run(std::false_type());
  });
}

void MarchTileNative(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  Dispatch(hn::ScalableTag<float>(), p, tile, out, st);
}
void MarchTileScalar(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  Dispatch(hn::CappedTag<float, 1>(), p, tile, out, st);
}
// The positions of `tile` whose ray or segment from TileRays differs in a bit from Camera::ray
// and Slab, whose operations it repeats in vectors.
template <class D>
int TileRaysMismatches(D, const MarchParams& p, const Rect& tile) {
  TileRays<D> rays(p, tile, 4, 4);
  int x, y, bad = 0;
  Ray r;
  double t0, t1;
  bool hit;
  auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  while (rays.next(x, y, r, t0, t1, hit)) {
    if (x >= tile.x1 || y >= tile.y1) continue;
    const Ray c = p.camera->ray(x + 0.5, y + 0.5);
    double c0, c1;
    bool ok =
        Slab(c, p.boxLo, p.boxHi, c0, c1) == hit && same(c.tmin, r.tmin) && same(c.tmax, r.tmax);
    for (int a = 0; a < 3; ++a) ok = ok && same(c.o[a], r.o[a]) && same(c.d[a], r.d[a]);
    if (hit) ok = ok && same(c0, t0) && same(c1, t1);
    bad += !ok;
  }
  return bad;
}
int TileRaysMismatchesNative(const MarchParams& p, const Rect& tile) {
  return TileRaysMismatches(hn::ScalableTag<float>(), p, tile);
}
int TileRaysMismatchesScalar(const MarchParams& p, const Rect& tile) {
  return TileRaysMismatches(hn::CappedTag<float, 1>(), p, tile);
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
HWY_EXPORT(TileRaysMismatchesNative);
HWY_EXPORT(TileRaysMismatchesScalar);
HWY_EXPORT(NativeTarget);

void marchTile(const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& stats,
               SimdMode mode) {
  if (mode == SimdMode::Scalar)
    HWY_DYNAMIC_DISPATCH(MarchTileScalar)(p, tile, out, stats);
  else
    HWY_DYNAMIC_DISPATCH(MarchTileNative)(p, tile, out, stats);
}

int tileRaysMismatches(const MarchParams& p, const Rect& tile, SimdMode mode) {
  return mode == SimdMode::Scalar ? HWY_DYNAMIC_DISPATCH(TileRaysMismatchesScalar)(p, tile)
                                  : HWY_DYNAMIC_DISPATCH(TileRaysMismatchesNative)(p, tile);
}

const char* simdTargetName() {
  return HWY_DYNAMIC_DISPATCH(NativeTarget)();
}
int simdLanes() {
  return HWY_DYNAMIC_DISPATCH(NativeLanes)();
}
}  // namespace br
#endif
