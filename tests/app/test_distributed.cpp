// The heart of the suite: P ranks (threads-as-ranks, the same code path as MPI) composited by
// every compositor equal one process, for nodal/zonal data, orthographic/perspective views and
// a zoomed view where some ranks' bricks are off screen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <tuple>

#include "MemoryVolume.h"
#include "app/Frame.h"
#include "composite/Compositor.h"
#include "composite/ThreadRanks.h"

namespace br {
namespace {

using test::MemoryVolume;

MemoryVolume blobs(Vec3i n, Centering c) {
  VolumeInfo info;
  info.dims = n;
  info.centering = c;
  return MemoryVolume(info, [n](int64_t x, int64_t y, int64_t z) {
    double fx = double(x) / double(n.x - 1) - 0.5, fy = double(y) / double(n.y - 1) - 0.5,
           fz = double(z) / double(n.z - 1) - 0.5;
    return 0.5 + 0.25 * std::cos(9 * fx) * std::cos(7 * fy + 1) * std::cos(8 * fz + 2) +
           0.2 * std::sin(13 * (fx + fy + fz));
  });
}

TransferFunction tf(double alphaScale = 1) {
  TransferFunction t;
  for (int i = 0; i < TransferFunction::kSize; ++i) {
    double u = double(i) / (TransferFunction::kSize - 1);
    double a = u < 0.45 ? 0.0 : std::min(1.0, 0.5 * alphaScale * (u - 0.45));
    t.table[size_t(i)] = {float(u), float(0.3 + 0.4 * u), float(1 - u), float(a)};
  }
  t.lo = 0, t.hi = 1, t.hasRange = true;
  return t;
}

struct Case {
  int ranks = 1, perRank = 1;
  BrickAssignment assignment = BrickAssignment::Spread;
  bool opacityExchange = true;
  double alphaScale = 1;  // the transfer function's opacity times this
  std::string compositor = "direct-send";
  bool perspective = true, zoomed = false;
  double azimuth = 30, elevation = 25;
  double viewAngle = 30;  // degrees; narrow: the eye far away
  int ghost = 1;          // 2 where gradients are taken (shading)
  RenderSettings rs;
};

View3D viewFor(const Scene& s, const Case& c) {
  View3D v = orbit(defaultView(s.info.domain()), c.azimuth, c.elevation);
  v.perspective = c.perspective;
  v.viewAngle = c.viewAngle;
  if (c.zoomed) {  // part of the volume (and some ranks' bricks) leave the screen
    v.imageZoom = 2.5;
    v.imagePan[0] = 0.2;
    v.imagePan[1] = -0.15;
  }
  return v;
}

Image renderDistributed(VolumeSource& vol, const Case& c, int w, int h, double* samples = nullptr) {
  Image result;
  std::mutex m;
  runThreadRanks(c.ranks, [&](Communicator& comm) {
    SceneOptions so;
    so.bricksPerRank = c.perRank;
    so.assignment = c.assignment;
    so.opacityExchange = c.opacityExchange;
    so.ghost = c.ghost;
    Scene s = loadScene(vol, so, comm);
    s.transfer = tf(c.alphaScale);
    s.lo = 0, s.hi = 1;
    auto comp = makeCompositor(c.compositor);
    Frame f;
    renderFrame(s, comm, comp.get(), viewFor(s, c), w, h, c.rs, f);
    if (comm.rank() == 0) {
      std::lock_guard<std::mutex> lk(m);
      result = f.image;
      if (samples) *samples = double(f.samples);
    }
  });
  return result;
}

Image renderSingle(VolumeSource& vol, const Case& c, int w, int h, double* samples = nullptr) {
  SingleProcess one;
  SceneOptions so;
  so.bricksPerRank = c.perRank;
  so.assignment = c.assignment;
  so.ghost = c.ghost;
  Scene s = loadScene(vol, so, one);
  s.transfer = tf(c.alphaScale);
  s.lo = 0, s.hi = 1;
  Frame f;
  renderFrame(s, viewFor(s, c), w, h, c.rs, f);
  if (samples) *samples = double(f.samples);
  return f.image;
}

double maxDiff(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size()) return 1e9;
  double m = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    m = std::max(m, double(std::abs(a.rgba[i] - b.rgba[i])));
  return m;
}

// P ranks against one process: the samples are the same (global lattice), but each brick sums
// its own run and the compositor joins the runs with `over` in its own grouping. Measured worst
// over every case below: 2.4e-7 (2 ulps near 1); tolerance 2e-6, five times that and 500 times
// below one 8-bit level. (The 8-bit images of the MPI tests then differ by at most one level.)
constexpr double kRegrouped = 2e-6;

bool sameBits(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
}

double maxAlpha(const Image& a) {
  double m = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4) m = std::max(m, double(a.rgba[i]));
  return m;
}

TEST(Distributed, EveryCompositorAndRankCountEqualsOneProcess) {
  const int W = 48, H = 40;
  for (Centering cen : {Centering::Nodal, Centering::Zonal}) {
    MemoryVolume vol = blobs({23, 19, 21}, cen);
    for (bool persp : {false, true})
      for (bool zoomed : {false, true}) {
        Case c;
        c.perspective = persp, c.zoomed = zoomed;
        c.rs.ert = 1.0;  // without early termination only the grouping of the sums differs
        Image want = renderSingle(vol, c, W, H);
        double alpha = 0;
        for (size_t i = 3; i < want.rgba.size(); i += 4)
          alpha = std::max(alpha, double(want.rgba[i]));
        ASSERT_GT(alpha, 0.2) << "the reference image must show something";
        for (int P : {1, 2, 3, 4, 5, 7, 8})
          for (const std::string& name : compositorNames()) {
            c.ranks = P, c.compositor = name;
            Image got = renderDistributed(vol, c, W, H);
            if (P == 1) {  // one rank is the single-process frame: the same code, the same bits
              EXPECT_TRUE(sameBits(want, got)) << name << " differs by " << maxDiff(want, got);
            }
            EXPECT_LE(maxDiff(want, got), kRegrouped)
                << "P=" << P << " " << name << " " << centeringName(cen)
                << (persp ? " perspective" : " ortho") << (zoomed ? " zoomed" : "");
          }
      }
  }
}

TEST(Distributed, DefaultEarlyTerminationStaysWithinThreeSteps) {
  MemoryVolume vol = blobs({23, 19, 21}, Centering::Nodal);
  Case c;  // ERT 0.99: a brick may stop at a slightly different opacity than one process
  Image want = renderSingle(vol, c, 48, 40);
  for (int P : {2, 3, 5, 8}) {
    c.ranks = P, c.compositor = "binary-swap";
    EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), 3.0 / 255) << "P=" << P;
  }
}

TEST(Distributed, BricksPerRankUnderRanks) {
  MemoryVolume vol = blobs({23, 19, 21}, Centering::Zonal);
  Case c;
  c.rs.ert = 1.0;
  Image want = renderSingle(vol, c, 48, 40);
  for (int P : {2, 3})
    for (int K : {2, 3}) {
      c.ranks = P, c.perRank = K, c.compositor = "radix-k";
      EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), kRegrouped) << P << "x" << K;
    }
}

// Shading takes central differences, so a sample near a rank boundary reads values two cells
// into the neighbour's brick: with ghost 2 the gradients, and so the picture, equal one process.
// Measured worst: 1.5e-7. With ghost 1 (the negative check) zonal bricks lack the second layer
// on both sides and show seams; nodal ones hold one value more above for rounding (storedBox),
// which central differences can use too, so only zonal data makes the check.
TEST(Distributed, ShadedEqualsOneProcessAcrossRankBoundaries) {
  for (Centering cen : {Centering::Nodal, Centering::Zonal}) {
    MemoryVolume vol = blobs({23, 19, 21}, cen);
    Case c;
    c.rs.ert = 1.0;
    c.rs.shade = true;
    c.ghost = 2;
    Image want = renderSingle(vol, c, 48, 40);
    ASSERT_GT(maxAlpha(want), 0.2);
    for (int P : {2, 3, 5})
      for (const std::string& name : compositorNames()) {
        c.ranks = P, c.compositor = name;
        EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), kRegrouped)
            << "P=" << P << " " << name << " " << centeringName(cen);
      }
    if (cen != Centering::Zonal) continue;
    c.ghost = 1;  // too thin for central differences: the test must see the seams
    for (int P : {2, 3, 5}) {
      c.ranks = P, c.compositor = "direct-send";
      EXPECT_GT(maxDiff(want, renderDistributed(vol, c, 48, 40)), 1.0 / 255) << "P=" << P;
    }
  }
}

// --jitter across ranks: each pixel's phase is the same on every rank, so a jittered P-rank
// frame equals the jittered single-process one. Measured worst: 1.2e-7.
TEST(Distributed, JitterIsSeamlessAcrossRanks) {
  MemoryVolume vol = blobs({23, 19, 21}, Centering::Zonal);
  Case c;
  c.rs.ert = 1.0;
  c.rs.jitter = true;
  Image want = renderSingle(vol, c, 48, 40);
  Case plain = c;
  plain.rs.jitter = false;
  EXPECT_GT(maxDiff(want, renderSingle(vol, plain, 48, 40)), 0.05) << "jitter must move samples";
  for (int P : {2, 3, 5})
    for (const std::string& name : compositorNames()) {
      c.ranks = P, c.compositor = name;
      EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), kRegrouped)
          << "P=" << P << " " << name;
    }
  c.rs.localLattice = true;  // each brick from its own entry point: seams, and the test fails
  c.ranks = 3;
  EXPECT_GT(maxDiff(want, renderDistributed(vol, c, 48, 40)), 1.0 / 255);
}

// Spread decompositions (several bricks per rank, all over the volume, design.md §2): the
// ranks' fragments interleave in the visibility order, and every compositor must still give
// one process's picture, for P = 2..5, both projections and a zoomed view (bricks off screen).
TEST(Distributed, SpreadBricksEqualOneProcessForEveryCompositor) {
  MemoryVolume vol = blobs({23, 19, 21}, Centering::Nodal);
  for (bool persp : {true, false})
    for (bool zoomed : {false, true}) {
      Case c;
      c.perspective = persp, c.zoomed = zoomed;
      c.rs.ert = 1.0;
      Image want = renderSingle(vol, c, 48, 40);
      for (int P : {2, 3, 4, 5})
        for (int K : {2, 4})
          for (const std::string& name : compositorNames()) {
            c.ranks = P, c.perRank = K, c.compositor = name;
            EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), kRegrouped)
                << "P=" << P << " K=" << K << " " << name << (persp ? " perspective" : " ortho")
                << (zoomed ? " zoomed" : "");
          }
    }
}

// The opacity exchange's approximation: a rear brick skips tiles its front bricks made at
// least `ert` opaque and stops the rest once front and rear together reach `ert`, so it never
// stops before one process would and adds at most what one process leaves out past `ert`:
// |distributed - one process| <= 1 - ert per channel (plus float regrouping). Tested at
// thresholds where the bound is tight enough to catch a wrong skip (0.6: a tile skipped while
// its front lets 50% through would be off by far more), and the exchange must save samples.
TEST(Distributed, OpacityExchangeStaysWithinOneMinusErt) {
  MemoryVolume vol = blobs({23, 19, 21}, Centering::Zonal);
  for (double ert : {0.99, 0.9, 0.6})
    for (bool persp : {true, false}) {
      Case c;
      c.perspective = persp;
      c.rs.ert = ert;
      c.alphaScale = 12;  // opaque enough that front bricks hide most of the rear ones
      double one = 0;
      Image want = renderSingle(vol, c, 48, 40, &one);
      for (int P : {2, 3, 4, 5}) {
        c.ranks = P, c.perRank = 4, c.compositor = "binary-swap";
        c.opacityExchange = true;
        double with = 0, without = 0;
        Image got = renderDistributed(vol, c, 48, 40, &with);
        EXPECT_LE(maxDiff(want, got), (1 - ert) + kRegrouped)
            << "ert " << ert << " P=" << P << (persp ? " perspective" : " ortho");
        c.opacityExchange = false;
        Image plain = renderDistributed(vol, c, 48, 40, &without);
        EXPECT_LE(maxDiff(want, plain), (1 - ert) + kRegrouped);
        EXPECT_LT(with, without) << "the exchange must let rear bricks skip samples";
        EXPECT_GE(with, one * 0.999) << "never fewer samples than one process takes";
      }
    }
}

// Ghost layers are read, never sampled on their own account (design.md §2): the picture must not
// change by a bit with --ghost. A sample belongs to a brick by its ray parameter, but the kernel
// finds its position in float, so a sample just inside a brick's upper face can land on or past
// it; a nodal brick that held no value beyond its upper face then read a clamped cell there
// (one pixel of ML 48 at 160 x 120, P = 3, differed by 2 levels between ghost 1 and 2). Every
// rank count, spread and contiguous bricks, default termination with and without the exchange,
// and the single process with several bricks.
TEST(Distributed, PictureDoesNotDependOnGhost) {
  const int W = 160, H = 120;
  int differ = 0, cases = 0;
  for (Centering cen : {Centering::Nodal, Centering::Zonal}) {
    MemoryVolume vol = blobs({41, 37, 35}, cen);
    for (auto [az, el, angle] :
         {std::tuple{30.0, 20.0, 30.0}, {-65.0, 40.0, 2.0}, {150.0, -10.0, 2.0}})
      for (int P : {1, 2, 3, 4})
        for (BrickAssignment layout : {BrickAssignment::Spread, BrickAssignment::Contiguous}) {
          Case c;
          c.azimuth = az, c.elevation = el, c.viewAngle = angle;
          c.ranks = P, c.perRank = layout == BrickAssignment::Spread || P == 1 ? 4 : 1;
          c.assignment = layout;
          c.opacityExchange = P != 2;  // P = 2 without it: the plain per-brick termination
          c.alphaScale = 3;
          auto render = [&](int ghost) {
            c.ghost = ghost;
            return P == 1 ? renderSingle(vol, c, W, H) : renderDistributed(vol, c, W, H);
          };
          const Image want = render(1);
          if (P == 1 && layout == BrickAssignment::Spread) {
            ASSERT_GT(maxAlpha(want), 0.2) << "the image must show something";
          }
          for (int ghost : {2, 3}) {
            ++cases;
            const Image got = render(ghost);
            if (!sameBits(want, got)) ++differ;
            EXPECT_TRUE(sameBits(want, got))
                << centeringName(cen) << " az " << az << " el " << el << " P=" << P
                << (layout == BrickAssignment::Spread ? " spread" : " contiguous") << " ghost "
                << ghost << " differs from ghost 1 by " << maxDiff(want, got);
          }
        }
  }
  EXPECT_EQ(differ, 0) << "of " << cases << " cases";
}

// The same faces against one brick: without termination, bricks change only the grouping of the
// sums (kRegrouped), at ghost 1 too, for a view whose far eye makes float positions coarse (the
// old nodal stored box failed this by up to 5e-3 in 7 of the 8 cases).
TEST(Distributed, BricksEqualOneBrickAtTheirFaces) {
  MemoryVolume vol = blobs({41, 37, 35}, Centering::Nodal);
  Case c;
  c.azimuth = -65, c.elevation = 40, c.viewAngle = 2;
  c.rs.ert = 1.0;
  c.alphaScale = 3;
  const Image want = renderSingle(vol, c, 160, 120);
  ASSERT_GT(maxAlpha(want), 0.2);
  for (int P : {1, 2, 3, 4})
    for (int K : {2, 4}) {
      c.ranks = P, c.perRank = K;
      const Image got =
          P == 1 ? renderSingle(vol, c, 160, 120) : renderDistributed(vol, c, 160, 120);
      EXPECT_LE(maxDiff(want, got), kRegrouped) << "P=" << P << " K=" << K;
    }
}

}  // namespace
}  // namespace br
