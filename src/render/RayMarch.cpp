// The sampling kernel: trilinear reconstruction, classification by the 1024-entry table,
// optional gradient shading and front-to-back blending, on the global sampling lattice.
// SIMD across rays: a packet holds one ray per lane (neighbouring pixels), each lane on its own
// ray's lattice; empty macrocells are left out of each ray's active intervals (RayIntervals.h),
// whose ends are lattice points, so skipping never changes a sample.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/RayMarch.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "render/RayIntervals.h"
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

// A classified sample per lane: premultiplied colour and 1 - alpha.
template <class V>
struct Classified {
  V r, g, b, clear;
};

// Classifies the samples at value-index coordinates (x, y, z), one per lane.
template <typename T, bool kShade, class D, class V = hn::Vec<D>>
HWY_INLINE Classified<V> Classify(D d, const MarchParams& p, V x, V y, V z, const V light[3]) {
  const hn::RebindToSigned<D> di;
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
    V ndl = hn::Mul(hn::MulAdd(gx, light[0], hn::MulAdd(gy, light[1], hn::Mul(gz, light[2]))), inv);
    ndl = hn::IfThenElse(flat, one, hn::Abs(ndl));
    V lit = hn::MulAdd(hn::Set(d, p.diffuse), ndl, hn::Set(d, p.ambient));
    for (int c = 0; c < 3; ++c) ch[c] = hn::Mul(ch[c], lit);
  }
  return {ch[0], ch[1], ch[2], hn::Sub(hn::Set(d, 1.0f), ch[3])};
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

template <size_t N>
void StartLane(const MarchParams& p, Packet<N>& P, size_t i, int px, int py) {
  P.px[i] = -1;
  P.k[i] = P.kEnd[i] = 0;
  P.ox[i] = P.oy[i] = P.oz[i] = P.sx[i] = P.sy[i] = P.sz[i] = 0;
  const Ray r = p.camera->ray(px + 0.5, py + 0.5);
  double t0, t1;
  if (!Slab(r, p.boxLo, p.boxHi, t0, t1)) return;
  double phi = p.jitter ? PixelPhase(px, py) : 0.0;
  if (p.localLattice) phi = t0 / p.dt - std::floor(t0 / p.dt);
  P.walk[i].start(p, r, t0, t1, phi);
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

// Marches the tile's rays in packets of neighbouring pixels, one ray per lane, each lane on its
// own ray's lattice. A lane whose interval ends moves to its ray's next interval; a lane whose
// ray ends takes the tile's next ray at once (refill: +5% over waiting for the packet's others,
// docs/perf.md).
template <typename T, bool kShade, class D>
void MarchTileT(D d, const MarchParams& p, const Rect& tile, PartialImage& out, MarchStats& st) {
  using V = hn::Vec<D>;
  constexpr size_t N = hn::MaxLanes(d);
  constexpr int PW = N >= 16 ? 4 : (N >= 4 ? 2 : 1), PH = int(N) / PW;
  static_assert(PW * PH == int(N), "packets are PW x PH pixels");
  // With termination off, stop only once T is exactly 0: nothing after it can contribute.
  const float tEnd = p.ert >= 1.0f ? 0.0f : 1.0f - p.ert;
  Packet<N> P{};
  PixelOrder order(tile, PW, PH);
  int x, y;
  auto take = [&](size_t i) {  // the lane's next ray: false when the tile has none left
    while (order.next(x, y)) {
      P.px[i] = -1;
      P.k[i] = P.kEnd[i] = 0;
      if (x < tile.x1 && y < tile.y1) {
        StartLane(p, P, i, x, y);
        if (P.px[i] >= 0) {
          ++st.rays;
          if (P.k[i] < P.kEnd[i]) return true;
          FinishLane(P, i, out);  // met the box, but no sample to take
        }
      }
    }
    P.px[i] = -1;
    P.k[i] = P.kEnd[i] = 0;
    return false;
  };
  bool more = true;
  for (size_t i = 0; i < N; ++i) more = take(i) && more;
  const V one = hn::Set(d, 1.0f), tEndV = hn::Set(d, tEnd);
  for (;;) {
    V ox = hn::Load(d, P.ox), oy = hn::Load(d, P.oy), oz = hn::Load(d, P.oz);
    V sx = hn::Load(d, P.sx), sy = hn::Load(d, P.sy), sz = hn::Load(d, P.sz);
    V k = hn::Load(d, P.k), kEnd = hn::Load(d, P.kEnd);
    V R = hn::Load(d, P.r), G = hn::Load(d, P.g), B = hn::Load(d, P.b), Tr = hn::Load(d, P.tr);
    V light[3] = {hn::Load(d, P.lx), hn::Load(d, P.ly), hn::Load(d, P.lz)};
    auto live = hn::And(hn::Lt(k, kEnd), hn::Gt(Tr, tEndV));
    uint64_t samples = 0;
    while (!hn::AllFalse(d, live)) {
      const V x = hn::MulAdd(k, sx, ox), y = hn::MulAdd(k, sy, oy), z = hn::MulAdd(k, sz, oz);
      const Classified<V> c = Classify<T, kShade>(d, p, x, y, z, light);
      R = hn::IfThenElse(live, hn::MulAdd(Tr, c.r, R), R);
      G = hn::IfThenElse(live, hn::MulAdd(Tr, c.g, G), G);
      B = hn::IfThenElse(live, hn::MulAdd(Tr, c.b, B), B);
      Tr = hn::IfThenElse(live, hn::Mul(Tr, c.clear), Tr);
      samples += hn::CountTrue(d, live);
      k = hn::Add(k, one);
      const auto still = hn::And(hn::Lt(k, kEnd), hn::Gt(Tr, tEndV));
      if (!hn::AllFalse(d, hn::AndNot(still, live))) {
        live = still;
        break;  // a lane's interval or ray ended
      }
      live = still;
    }
    st.samples += samples;
    hn::Store(k, d, P.k);
    hn::Store(R, d, P.r), hn::Store(G, d, P.g), hn::Store(B, d, P.b), hn::Store(Tr, d, P.tr);
    bool anyLive = false;
    for (size_t i = 0; i < N; ++i) {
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
