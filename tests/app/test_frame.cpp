// Whole frames through read -> render -> composite, against analytic truths and against the
// undivided volume: the single-process half of "distributed equals single process".
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "app/Frame.h"
#include "core/Vec.h"
#include "MemoryVolume.h"

namespace br {
namespace {

using test::MemoryVolume;

VolumeInfo makeInfo(Vec3i dims, ScalarType t = ScalarType::Float32, Centering c = Centering::Nodal,
                    Vec3 spacing = {1, 1, 1}) {
  VolumeInfo i;
  i.dims = dims;
  i.type = t;
  i.centering = c;
  i.spacing = spacing;
  return i;
}

// A transfer function with colour varying over u and opacity from `alpha(u)`.
TransferFunction makeTf(double (*alpha)(double), double lo, double hi) {
  TransferFunction tf;
  for (int i = 0; i < TransferFunction::kSize; ++i) {
    double u = double(i) / (TransferFunction::kSize - 1);
    tf.table[size_t(i)] = {float(u), float(1 - u), 0.5f, float(alpha(u))};
  }
  tf.lo = lo, tf.hi = hi, tf.hasRange = true;
  return tf;
}

double bumps(double u) {
  // Zero below 0.35 (so macrocells are skipped), two bumps above.
  if (u < 0.35) return 0.0;
  return 0.6 * std::exp(-std::pow((u - 0.5) / 0.06, 2)) +
         0.3 * std::exp(-std::pow((u - 0.8) / 0.1, 2));
}
double constantAlpha(double) {
  return 0.2;
}

// A smooth field with structure at several scales: Marschner-Lobb-like radial rings.
double rings(int64_t x, int64_t y, int64_t z, Vec3i n) {
  double fx = 2.0 * double(x) / double(n.x - 1) - 1, fy = 2.0 * double(y) / double(n.y - 1) - 1,
         fz = 2.0 * double(z) / double(n.z - 1) - 1;
  double r = std::sqrt(fx * fx + fy * fy);
  return 0.5 * (1 - std::sin(kPi * fz / 2)) * 0.8 +
         0.2 * (1 + std::cos(2 * kPi * 3 * std::cos(kPi * r / 2)));
}

struct Shot {
  int bricks = 1;
  RenderSettings rs;
  int width = 64, height = 56;
  double azimuth = 0, elevation = 0;
  bool perspective = true;
};

Image render(VolumeSource& v, const TransferFunction& tf, const Shot& su) {
  SingleProcess comm;
  SceneOptions so;
  so.bricksPerRank = su.bricks;
  so.ghost = su.rs.shade ? 2 : 1;
  Scene s = loadScene(v, so, comm);
  s.transfer = tf;
  s.lo = tf.lo, s.hi = tf.hi;
  View3D view = orbit(defaultView(s.info.domain()), su.azimuth, su.elevation);
  view.perspective = su.perspective;
  Frame f;
  renderFrame(s, view, su.width, su.height, su.rs, f);
  return f.image;
}

double maxDiff(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  double m = 0;
  for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
    m = std::max(m, double(std::abs(a.rgba[i] - b.rgba[i])));
  return m;
}

double maxAlpha(const Image& a) {
  double m = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4) m = std::max(m, double(a.rgba[i]));
  return m;
}

MemoryVolume ringsVolume(Vec3i n, Centering c = Centering::Nodal) {
  return MemoryVolume(makeInfo(n, ScalarType::Float32, c),
                      [n](int64_t x, int64_t y, int64_t z) { return rings(x, y, z, n); });
}

TEST(Frame, ConstantSlabGivesAnalyticOpacity) {
  // 9 nodal values per axis span 8 world units; the centre ray crosses exactly 8 lattice steps.
  MemoryVolume v(makeInfo({9, 9, 9}), [](int64_t, int64_t, int64_t) { return 0.5; });
  TransferFunction tf = makeTf(constantAlpha, 0, 1);
  const double expected = 1 - std::pow(1 - 0.2, 8.0);
  for (bool persp : {false, true}) {
    Shot su;
    su.perspective = persp;
    su.rs.ert = 1.0;
    su.width = su.height = 33;  // odd: the centre pixel's ray runs along the axis
    Image img = render(v, tf, su);
    EXPECT_NEAR(img.pixel(16, 16)[3], expected, 1e-5) << (persp ? "perspective" : "ortho");
    // Colour is premultiplied: white-ish channel 2 is 0.5 * alpha.
    EXPECT_NEAR(img.pixel(16, 16)[2], 0.5 * expected, 1e-5);
    su.rs.samplingRate = 4;  // opacity correction keeps the slab's opacity
    Image img4 = render(v, tf, su);
    EXPECT_NEAR(img4.pixel(16, 16)[3], expected, 1.0 / 255);
    // Orthographic rays down the axis all cross exactly 8 units, so the whole image agrees;
    // oblique perspective rays cross lengths that are not whole steps (a step's opacity apart).
    if (!persp) {
      EXPECT_LE(maxDiff(img, img4), 1.0 / 255);
    }
  }
}

TEST(Frame, ZonalSlabSpansAllCells) {
  // 8 zonal cells span 8 world units, like 9 nodal values.
  MemoryVolume v(makeInfo({8, 8, 8}, ScalarType::Float32, Centering::Zonal),
                 [](int64_t, int64_t, int64_t) { return 0.5; });
  Shot su;
  su.rs.ert = 1.0;
  su.width = su.height = 33;
  su.perspective = false;
  Image img = render(v, makeTf(constantAlpha, 0, 1), su);
  EXPECT_NEAR(img.pixel(16, 16)[3], 1 - std::pow(0.8, 8.0), 1e-5);
}

TEST(Frame, RaysThroughEmptySpaceAreExactlyTransparent) {
  MemoryVolume v = ringsVolume({20, 20, 20});
  Shot su;
  su.width = 80, su.height = 40;  // wide: the left and right columns miss the volume
  Image img = render(v, makeTf(bumps, 0, 1), su);
  for (int y = 0; y < su.height; ++y)
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(img.pixel(0, y)[c], 0.0f);
      EXPECT_EQ(img.pixel(su.width - 1, y)[c], 0.0f);
    }
  EXPECT_GT(maxAlpha(img), 0.1);  // and the middle is not empty
  // A transfer function with no opacity anywhere gives exactly nothing.
  Image none = render(v, makeTf([](double) { return 0.0; }, 0, 1), su);
  for (float f : none.rgba) ASSERT_EQ(f, 0.0f);
}

TEST(Frame, EmptySpaceSkippingIsBitIdentical) {
  MemoryVolume v = ringsVolume({40, 36, 44});
  TransferFunction tf = makeTf(bumps, 0, 1);
  for (int bricks : {1, 5})
    for (bool shade : {false, true}) {
      Shot su;
      su.bricks = bricks;
      su.rs.shade = shade;
      su.azimuth = 25, su.elevation = 15;
      su.rs.skipEmpty = false;
      Image a = render(v, tf, su);
      su.rs.skipEmpty = true;
      Image b = render(v, tf, su);
      ASSERT_EQ(0, std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)))
          << "bricks " << bricks << " shade " << shade;
      EXPECT_GT(maxAlpha(a), 0.1);
    }
}

// The one-lane kernel is the native kernel's Highway code on the same dispatched target
// (CappedTag<float, 1>): the same operations in the same order, MulAdd the same instruction (an
// FMA where the target has one, in both), so there is no FMA difference to allow for and the
// images must be bit-identical. Measured: 0 difference in all 18 cases below (AVX3).
TEST(Frame, ScalarAndNativeSimdAreBitIdentical) {
  TransferFunction tf = makeTf(bumps, 0, 1), tf16 = makeTf(bumps, 0, 30000);
  MemoryVolume nodal = ringsVolume({40, 36, 44}),
               zonal = ringsVolume({33, 29, 31}, Centering::Zonal);
  MemoryVolume int16(makeInfo({30, 34, 26}, ScalarType::Int16),
                     [](int64_t x, int64_t y, int64_t z) {
                       return double((x * 37 + y * 11 + z * 5) % 100) * 300;
                     });
  for (MemoryVolume* v : {&nodal, &zonal, &int16})
    for (int mode = 0; mode < 6; ++mode) {
      Shot su;
      su.bricks = mode == 5 ? 4 : 1;
      su.rs.shade = mode == 1 || mode == 5;
      su.rs.jitter = mode == 2;
      su.rs.samplingRate = mode == 3 ? 2.5 : 1;
      su.perspective = mode != 4;
      su.azimuth = 40 + 10 * mode, su.elevation = -20 + 7 * mode;
      const TransferFunction& t = v == &int16 ? tf16 : tf;
      su.rs.simd = SimdMode::Scalar;
      Image a = render(*v, t, su);
      su.rs.simd = SimdMode::Native;
      Image b = render(*v, t, su);
      ASSERT_GT(maxAlpha(a), 0.05) << "mode " << mode;
      EXPECT_EQ(0, std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)))
          << "mode " << mode << ": differs by up to " << maxDiff(a, b);
    }
}

// K bricks composited against the undivided volume: the samples are the same by the global
// lattice, but each brick sums its own run of samples and `over` then joins the runs, so the
// float sums are grouped differently. Measured worst: 3.6e-7 (3 ulps near 1) over these 28
// cases; tolerance 2e-6, five times that and still 500 times below one 8-bit level.
constexpr double kRegrouped = 2e-6;

// The heart of the single-process suite: K bricks composited equal the undivided volume.
TEST(Frame, BricksEqualOneBrick) {
  for (Centering c : {Centering::Nodal, Centering::Zonal})
    for (bool persp : {false, true}) {
      MemoryVolume v = ringsVolume({33, 29, 31}, c);
      TransferFunction tf = makeTf(bumps, 0, 1);
      Shot su;
      su.perspective = persp;
      su.rs.ert = 1.0;
      su.azimuth = 35, su.elevation = 25;
      Image one = render(v, tf, su);
      ASSERT_GT(maxAlpha(one), 0.1);
      for (int k = 2; k <= 8; ++k) {
        su.bricks = k;
        Image many = render(v, tf, su);
        EXPECT_LE(maxDiff(one, many), kRegrouped)
            << "bricks " << k << " " << centeringName(c) << (persp ? " perspective" : " ortho");
      }
    }
}

TEST(Frame, BricksWithShadingAndErtStayClose) {
  MemoryVolume v = ringsVolume({33, 29, 31});
  TransferFunction tf = makeTf(bumps, 0, 1);
  Shot su;
  su.rs.shade = true;
  su.azimuth = -50, su.elevation = 30;
  Image one = render(v, tf, su);
  su.bricks = 6;
  Image many = render(v, tf, su);
  // Early termination inside a brick stops at a slightly different total opacity: 3/255.
  EXPECT_LE(maxDiff(one, many), 3.0 / 255);
}

// Proves the brick test can fail: each brick sampling from its own entry point (no global
// lattice) produces seams well above the tolerance.
TEST(Frame, LocalLatticeBreaksTheBrickTest) {
  MemoryVolume v = ringsVolume({33, 29, 31});
  TransferFunction tf = makeTf(bumps, 0, 1);
  Shot su;
  su.rs.ert = 1.0;
  su.azimuth = 35, su.elevation = 25;
  Image one = render(v, tf, su);
  su.bricks = 8;
  su.rs.localLattice = true;
  Image many = render(v, tf, su);
  EXPECT_GT(maxDiff(one, many), 1.0 / 255);
}

// --jitter moves each pixel's lattice by its own phase, the same in every brick: a jittered
// render in K bricks equals the jittered undivided one (no seams), to the same regrouping.
TEST(Frame, JitteredBricksEqualOneJitteredBrick) {
  MemoryVolume v = ringsVolume({33, 29, 31});
  TransferFunction tf = makeTf(bumps, 0, 1);
  Shot su;
  su.rs.ert = 1.0;
  su.azimuth = 35, su.elevation = 25;
  Image plain = render(v, tf, su);
  su.rs.jitter = true;
  Image one = render(v, tf, su);
  EXPECT_GT(maxDiff(plain, one), 0.05) << "jitter must move the samples";
  for (int k = 2; k <= 8; ++k) {
    su.bricks = k;
    EXPECT_LE(maxDiff(one, render(v, tf, su)), kRegrouped) << "bricks " << k;
  }
  su.rs.localLattice = true;  // each brick from its own entry point: seams, and the test fails
  EXPECT_GT(maxDiff(one, render(v, tf, su)), 1.0 / 255);
}

TEST(Frame, EveryScalarTypeRendersTheSameValues) {
  Vec3i n{18, 20, 22};
  auto f = [n](int64_t x, int64_t y, int64_t z) { return std::round(100 * rings(x, y, z, n)); };
  TransferFunction tf = makeTf(bumps, 0, 100);
  Shot su;
  su.azimuth = 20, su.elevation = 10;
  MemoryVolume ref(makeInfo(n, ScalarType::Float32), f);
  Image want = render(ref, tf, su);
  ASSERT_GT(maxAlpha(want), 0.1);
  for (ScalarType t : {ScalarType::UInt8, ScalarType::Int8, ScalarType::UInt16, ScalarType::Int16,
                       ScalarType::UInt32, ScalarType::Int32, ScalarType::Float64}) {
    MemoryVolume v(makeInfo(n, t), f);
    EXPECT_LE(maxDiff(want, render(v, tf, su)), 1e-5) << scalarName(t);
  }
  // Signed data below zero: shift the values and the range together.
  MemoryVolume neg(makeInfo(n, ScalarType::Int8),
                   [&](int64_t x, int64_t y, int64_t z) { return f(x, y, z) - 100; });
  EXPECT_LE(maxDiff(want, render(neg, makeTf(bumps, -100, 0), su)), 1e-5);
}

TEST(Frame, OneVoxelThickVolumeRenders) {
  for (Vec3i n : {Vec3i{16, 16, 1}, Vec3i{1, 12, 12}, Vec3i{1, 1, 9}}) {
    MemoryVolume v(makeInfo(n), [](int64_t x, int64_t, int64_t) { return double(x % 4) / 3.0; });
    Shot su;
    su.elevation = 30, su.azimuth = 30;
    Image img = render(v, makeTf(constantAlpha, 0, 1), su);
    EXPECT_GT(maxAlpha(img), 0.01) << n.x << "x" << n.y << "x" << n.z;
  }
}

TEST(Frame, NanSamplesAreTransparent) {
  MemoryVolume v(makeInfo({12, 12, 12}),
                 [](int64_t x, int64_t, int64_t) { return x < 6 ? std::nan("") : 0.5; });
  Shot su;
  su.perspective = false;
  su.width = su.height = 24;
  Image img = render(v, makeTf(constantAlpha, 0, 1), su);
  for (float f : img.rgba) ASSERT_TRUE(std::isfinite(f));
  EXPECT_GT(maxAlpha(img), 0.1);
  EXPECT_EQ(img.pixel(8, 12)[3], 0.0f);  // inside the NaN half of the volume (low x, at the left)
}

}  // namespace
}  // namespace br
