// The sampling kernel on one brick built in memory: what its speed-ups must leave unchanged
// (skipping, packets in flight, how the screen is cut into tiles) and the shading gradient's
// shared loads against seven separate reconstructions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "render/Raycaster.h"

namespace br {
namespace {

struct OneBrick {
  VolumeInfo info;
  Brick brick;
  TransferFunction tf;
};

// One brick holding the whole volume (ghost 2, as shading loads it), values f(x, y, z).
OneBrick makeBrick(Vec3i dims, Centering c, ScalarType type,
                   const std::function<double(int64_t, int64_t, int64_t)>& f) {
  OneBrick s;
  s.info.dims = dims;
  s.info.type = type;
  s.info.centering = c;
  s.info.spacing = {1, 1, 1};
  Brick& b = s.brick;
  b.owned = {{0, 0, 0}, s.info.cells()};
  b.stored = storedBox(s.info, b.owned, 2);
  b.world = cellsToWorld(s.info, b.owned);
  b.type = type;
  b.allocate();
  size_t i = 0;
  for (int64_t z = b.stored.lo.z; z < b.stored.hi.z; ++z)
    for (int64_t y = b.stored.lo.y; y < b.stored.hi.y; ++y)
      for (int64_t x = b.stored.lo.x; x < b.stored.hi.x; ++x, ++i) {
        const double v = f(x, y, z);
        if (type == ScalarType::UInt8) {
          const uint8_t q = uint8_t(std::clamp(v, 0.0, 255.0));
          std::memcpy(b.data.data() + i, &q, 1);
        } else {
          const float q = float(v);
          std::memcpy(b.data.data() + 4 * i, &q, 4);
        }
      }
  computeValueRange(b, s.info);
  // Transparent below u = 0.3 (the empty space skipping leaves out), two bumps above.
  for (int k = 0; k < TransferFunction::kSize; ++k) {
    const double u = double(k) / (TransferFunction::kSize - 1);
    const double a = u < 0.3 ? 0.0
                             : 0.5 * std::exp(-std::pow((u - 0.5) / 0.08, 2)) +
                                   0.3 * std::exp(-std::pow((u - 0.85) / 0.1, 2));
    s.tf.table[size_t(k)] = {float(u), float(1 - u), 0.5f, float(a)};
  }
  s.tf.lo = 0, s.tf.hi = type == ScalarType::UInt8 ? 255 : 1, s.tf.hasRange = true;
  return s;
}

// Concentric shells around a point off the centre, zero (empty) in the volume's upper part:
// runs of active and empty macrocells of every length along the rays.
double shells(int64_t x, int64_t y, int64_t z, Vec3i n) {
  if (z > 2 * n.z / 3) return 0.0;
  const double dx = double(x) - 0.4 * double(n.x), dy = double(y) - 0.55 * double(n.y),
               dz = double(z) - 0.3 * double(n.z);
  const double r = std::sqrt(dx * dx + dy * dy + dz * dz) / double(n.x);
  return 0.55 + 0.45 * std::cos(14.0 * r);
}

// The shells as a brick of type t, over the type's range (0..1 for float32, 0..255 for uint8).
OneBrick shellsBrick(Vec3i n, Centering c, ScalarType t) {
  const double top = t == ScalarType::UInt8 ? 255 : 1;
  return makeBrick(n, c, t,
                   [&](int64_t x, int64_t y, int64_t z) { return top * shells(x, y, z, n); });
}

struct Shot {
  RenderSettings rs;
  double azimuth = 30, elevation = 20;
  bool perspective = true;
  int width = 61, height = 47;  // odd: packets and tiles end part-way
};

// The four shots the skipping tests take in turn (mode 0-3: plain, shaded, orthographic, with
// termination), each from its own angle.
Shot skippingShot(int mode, double azimuth, double elevation) {
  Shot shot;
  shot.rs.shade = mode == 1;
  shot.perspective = mode != 2;
  shot.rs.ert = mode == 3 ? 0.99 : 1.0;
  shot.azimuth = azimuth, shot.elevation = elevation;
  return shot;
}

struct Result {
  PartialImage image;
  MarchStats stats;
};

Camera cameraFor(const OneBrick& s, const Shot& shot) {
  View3D view = orbit(defaultView(s.info.domain()), shot.azimuth, shot.elevation);
  view.perspective = shot.perspective;
  return Camera(view, shot.width, shot.height);
}

Result render(const OneBrick& s, const Shot& shot) {
  const FrameSampling fs = prepareSampling(s.tf, s.tf.lo, s.tf.hi, s.info, shot.rs);
  MacrocellGrid cells(s.brick, s.info);
  classifyMacrocells(cells, fs);
  const Camera cam = cameraFor(s, shot);
  Result r;
  r.stats =
      renderBrick(s.brick, shot.rs.skipEmpty ? &cells : nullptr, s.info, cam, fs, shot.rs, r.image);
  return r;
}

// Two images of the same rectangle: bit-identical, and the largest channel difference.
struct Comparison {
  bool same = false;
  double maxDiff = 1e9;
};
Comparison compare(const PartialImage& a, const PartialImage& b) {
  Comparison c;
  if (!(a.rect == b.rect) || a.rgba.size() != b.rgba.size()) return c;
  c.same = std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
  c.maxDiff = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    c.maxDiff = std::max(c.maxDiff, double(std::abs(a.rgba[i] - b.rgba[i])));
  return c;
}

// Expects a and b bit-identical, naming the shot's mode and the centering where they are not.
void expectSame(const PartialImage& a, const PartialImage& b, int mode, Centering c) {
  const Comparison cmp = compare(a, b);
  EXPECT_TRUE(cmp.same) << "mode " << mode << " " << centeringName(c) << ": differs by up to "
                        << cmp.maxDiff;
}

// The largest opacity: the tests' pictures must not be empty.
double maxAlpha(const PartialImage& a) {
  float m = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4) m = std::max(m, a.rgba[i]);
  return m;
}

// The kernel sets up a tile's rays in vectors (TileRays) by Camera::ray's and the slab test's
// operations in their order: every ray and segment must be theirs bit for bit, perspective and
// orthographic, native and 1-lane, so that a change to one without the other shows here.
TEST(Kernel, VectorRaySetUpEqualsCameraRayBitForBit) {
  const Vec3i n{40, 44, 38};
  const OneBrick s = shellsBrick(n, Centering::Nodal, ScalarType::Float32);
  for (int mode = 0; mode < 4; ++mode) {
    Shot shot = skippingShot(mode, -20 + 40 * mode, 35 - 25 * mode);
    const FrameSampling fs = prepareSampling(s.tf, s.tf.lo, s.tf.hi, s.info, shot.rs);
    const Camera cam = cameraFor(s, shot);
    const MarchParams p = marchParams(s.brick, nullptr, s.info, cam, fs, shot.rs);
    const Rect whole{0, 0, shot.width, shot.height};
    for (SimdMode m : {SimdMode::Native, SimdMode::Scalar})
      EXPECT_EQ(tileRaysMismatches(p, whole, m), 0) << "mode " << mode;
  }
}

// Skipping (the macrocell walk and its jumps across cubes of active macrocells) must leave every
// bit of the image and leave out a good part of the samples (the empty upper third and the
// transparent shells): at most 80% of them may be taken.
TEST(Kernel, SkippingSavesSamplesAndKeepsEveryBit) {
  for (Centering c : {Centering::Nodal, Centering::Zonal}) {
    const Vec3i n{72, 66, 70};
    const OneBrick s = makeBrick(n, c, ScalarType::Float32, [n](int64_t x, int64_t y, int64_t z) {
      return shells(x, y, z, n);
    });
    for (int mode = 0; mode < 4; ++mode) {
      Shot shot = skippingShot(mode, 30 + 25 * mode, 20 - 15 * mode);
      shot.rs.skipEmpty = false;
      const Result all = render(s, shot);
      shot.rs.skipEmpty = true;
      const Result skipped = render(s, shot);
      ASSERT_GT(maxAlpha(all.image), 0.2) << "mode " << mode;
      expectSame(all.image, skipped.image, mode, c);
      EXPECT_LT(double(skipped.stats.samples), 0.8 * double(all.stats.samples)) << "mode " << mode;
      EXPECT_EQ(all.stats.rays, skipped.stats.rays);
    }
  }
}

// An empty ball in a volume that is visible everywhere else: the inactive macrocells' box is a
// small part of the grid, so most rays take their whole segment as one interval without the walk
// (MarchParams::inactiveLo) and the rays that pass near the ball walk around it. A ray that skips
// the walk only takes transparent samples more, so the image cannot tell: the samples must be the
// same as when every ray walks (the box widened to everything), which the box's margin of one
// macrocell guarantees. Against no skipping at all: the same image, fewer samples.
TEST(Kernel, RaysMissingTheInactiveMacrocellsNeedNoWalk) {
  const Vec3i n{70, 64, 68};
  auto ball = [n](int64_t x, int64_t y, int64_t z) {
    const double dx = double(x) - 0.6 * double(n.x), dy = double(y) - 0.45 * double(n.y),
                 dz = double(z) - 0.5 * double(n.z);
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz) / double(n.x);
    return r < 0.3 ? 0.0 : 0.65 + 0.3 * std::cos(11.0 * r);  // u >= 0.35 outside: active
  };
  for (Centering c : {Centering::Nodal, Centering::Zonal}) {
    const OneBrick s = makeBrick(n, c, ScalarType::Float32, ball);
    for (int mode = 0; mode < 4; ++mode) {
      Shot shot = skippingShot(mode, 10 + 35 * mode, 25 - 20 * mode);
      shot.width = 73, shot.height = 59;
      const FrameSampling fs = prepareSampling(s.tf, s.tf.lo, s.tf.hi, s.info, shot.rs);
      MacrocellGrid cells(s.brick, s.info);
      classifyMacrocells(cells, fs);
      ASSERT_FALSE(cells.inactive.empty());
      EXPECT_LT(cells.inactive.count(), cells.counts.product() / 8);
      const Camera cam = cameraFor(s, shot);
      MarchParams p = marchParams(s.brick, &cells, s.info, cam, fs, shot.rs);
      Result some, walked;
      some.image.reset(screenRect(s.brick.world, cam));
      walked.image.reset(some.image.rect);
      marchTile(p, some.image.rect, some.image, some.stats, shot.rs.simd);
      for (int a = 0; a < 3; ++a) p.inactiveLo[a] = -1e300, p.inactiveHi[a] = 1e300;
      marchTile(p, walked.image.rect, walked.image, walked.stats, shot.rs.simd);
      shot.rs.skipEmpty = false;
      const Result all = render(s, shot);
      ASSERT_GT(maxAlpha(all.image), 0.2) << "mode " << mode;
      expectSame(all.image, some.image, mode, c);
      EXPECT_TRUE(compare(walked.image, some.image).same) << "mode " << mode;
      EXPECT_EQ(walked.stats.samples, some.stats.samples) << "mode " << mode;
      EXPECT_LT(some.stats.samples, all.stats.samples) << "mode " << mode;
      EXPECT_EQ(all.stats.rays, some.stats.rays);
    }
  }
}

// A kernel setting that must not change a value: the shells volume (float32 and uint8) in
// three modes (raw, shaded, jittered or with termination), rendered with `a` and with `b` applied
// to the settings, gives the same image bit for bit and the same sample count.
void expectSettingChangesNothing(Centering c, bool jitterMode,
                                 const std::function<void(RenderSettings&)>& a,
                                 const std::function<void(RenderSettings&)>& b) {
  const Vec3i n{40, 44, 38};
  for (ScalarType t : {ScalarType::Float32, ScalarType::UInt8}) {
    const OneBrick s = shellsBrick(n, c, t);
    for (int mode = 0; mode < 3; ++mode) {
      Shot shot;
      shot.rs.shade = mode == 1;
      shot.rs.jitter = jitterMode && mode == 2;
      shot.rs.ert = mode == 0 ? 1.0 : 0.99;
      shot.azimuth = -40 + 30 * mode;
      a(shot.rs);
      Result one = render(s, shot);
      b(shot.rs);
      Result two = render(s, shot);
      ASSERT_GT(maxAlpha(one.image), 0.2);
      const Comparison cmp = compare(one.image, two.image);
      EXPECT_TRUE(cmp.same) << scalarName(t) << " mode " << mode << ": up to " << cmp.maxDiff;
      EXPECT_EQ(one.stats.samples, two.stats.samples);
    }
  }
}

// Two packets interleaved per loop iteration compute each lane's operations in the same order as
// one packet: the same image bit for bit, every type and mode.
TEST(Kernel, InterleavedPacketsEqualOnePacket) {
  expectSettingChangesNothing(
      Centering::Nodal, true, [](RenderSettings&) {}, [](RenderSettings& r) { r.packets = 2; });
}

// Software prefetch (forced on: by default only bricks of 512 MiB and more take it) touches no
// value the kernel computes with: the same image bit for bit, raw, shaded and with termination.
TEST(Kernel, PrefetchChangesNothing) {
  expectSettingChangesNothing(
      Centering::Zonal, false, [](RenderSettings& r) { r.prefetch = 0; },
      [](RenderSettings& r) { r.prefetch = 1; });
}

// A pixel's ray is the same whichever tile marches it: tiles of odd sizes (not multiples of the
// packet's 4x4 or 2x4 pixels, single rows and columns) give the brick's image bit for bit, in the
// native and the 1-lane kernel.
TEST(Kernel, OddTilesEqualTheWholeRectangle) {
  const Vec3i n{33, 29, 31};
  const OneBrick s = makeBrick(n, Centering::Zonal, ScalarType::Float32,
                               [n](int64_t x, int64_t y, int64_t z) { return shells(x, y, z, n); });
  for (SimdMode mode : {SimdMode::Native, SimdMode::Scalar}) {
    Shot shot;
    shot.rs.simd = mode;
    shot.rs.shade = true;
    const Result whole = render(s, shot);
    ASSERT_GT(maxAlpha(whole.image), 0.2);
    const FrameSampling fs = prepareSampling(s.tf, s.tf.lo, s.tf.hi, s.info, shot.rs);
    MacrocellGrid cells(s.brick, s.info);
    classifyMacrocells(cells, fs);
    const Camera cam = cameraFor(s, shot);
    const MarchParams p = marchParams(s.brick, &cells, s.info, cam, fs, shot.rs);
    for (auto [tw, th] : {std::pair{5, 3}, {1, 7}, {13, 1}, {7, 9}}) {
      PartialImage tiled;
      tiled.brick = whole.image.brick;
      tiled.reset(whole.image.rect);
      const Rect R = whole.image.rect;
      MarchStats st;
      for (int y = R.y0; y < R.y1; y += th)
        for (int x = R.x0; x < R.x1; x += tw)
          marchTile(p, {x, y, std::min(x + tw, R.x1), std::min(y + th, R.y1)}, tiled, st, mode);
      const Comparison cmp = compare(whole.image, tiled);
      EXPECT_TRUE(cmp.same) << tw << "x" << th << " tiles: up to " << cmp.maxDiff;
      EXPECT_EQ(st.samples, whole.stats.samples) << tw << "x" << th;
    }
  }
}

// The gradient from the 32 values around the cell against seven separate reconstructions: the
// same trilinear values at +-1 on each axis, the separate ones from a coordinate rounded by the
// addition of 1 (weights a few ulps apart), and at the volume's faces the same edge values.
// Measured worst: 2e-7 over these cases; tolerance 2e-6, still 2000 times below one 8-bit level.
TEST(Kernel, SharedGradientEqualsSeparateReconstructions) {
  const Vec3i n{36, 30, 34};
  for (Centering c : {Centering::Nodal, Centering::Zonal})
    for (ScalarType t : {ScalarType::Float32, ScalarType::UInt8}) {
      const OneBrick s = shellsBrick(n, c, t);
      for (int mode = 0; mode < 3; ++mode) {
        Shot shot;
        shot.rs.shade = true;
        shot.perspective = mode != 1;
        shot.azimuth = 20 + 50 * mode, shot.elevation = 35 - 30 * mode;
        const Result shared = render(s, shot);
        shot.rs.separateGradients = true;
        const Result separate = render(s, shot);
        shot.rs.shade = false;
        const Result flat = render(s, shot);
        ASSERT_GT(maxAlpha(shared.image), 0.2);
        EXPECT_LE(compare(shared.image, separate.image).maxDiff, 2e-6)
            << centeringName(c) << " " << scalarName(t) << " mode " << mode;
        // and the test can fail: shading changes the image far more than that
        EXPECT_GT(compare(shared.image, flat.image).maxDiff, 0.05);
      }
    }
}

}  // namespace
}  // namespace br
