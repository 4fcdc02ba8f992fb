// The heart of the suite: P ranks (threads-as-ranks, the same code path as MPI) composited by
// every compositor equal one process, for nodal/zonal data, orthographic/perspective views and
// a zoomed view where some ranks' bricks are off screen.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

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

TransferFunction tf() {
  TransferFunction t;
  for (int i = 0; i < TransferFunction::kSize; ++i) {
    double u = double(i) / (TransferFunction::kSize - 1);
    double a = u < 0.45 ? 0.0 : 0.5 * (u - 0.45);
    t.table[size_t(i)] = {float(u), float(0.3 + 0.4 * u), float(1 - u), float(a)};
  }
  t.lo = 0, t.hi = 1, t.hasRange = true;
  return t;
}

struct Case {
  int ranks = 1, perRank = 1;
  std::string compositor = "direct-send";
  bool perspective = true, zoomed = false;
  RenderSettings rs;
};

View3D viewFor(const Scene& s, const Case& c) {
  View3D v = orbit(defaultView(s.info.domain()), 30, 25);
  v.perspective = c.perspective;
  if (c.zoomed) {  // part of the volume (and some ranks' bricks) leave the screen
    v.imageZoom = 2.5;
    v.imagePan[0] = 0.2;
    v.imagePan[1] = -0.15;
  }
  return v;
}

Image renderDistributed(VolumeSource& vol, const Case& c, int w, int h) {
  Image result;
  std::mutex m;
  runThreadRanks(c.ranks, [&](Communicator& comm) {
    SceneOptions so;
    so.bricksPerRank = c.perRank;
    Scene s = loadScene(vol, so, comm);
    s.transfer = tf();
    s.lo = 0, s.hi = 1;
    auto comp = makeCompositor(c.compositor);
    Frame f;
    renderFrame(s, comm, comp.get(), viewFor(s, c), w, h, c.rs, f);
    if (comm.rank() == 0) {
      std::lock_guard<std::mutex> lk(m);
      result = f.image;
    }
  });
  return result;
}

Image renderSingle(VolumeSource& vol, const Case& c, int w, int h) {
  SingleProcess one;
  Scene s = loadScene(vol, SceneOptions{}, one);
  s.transfer = tf();
  s.lo = 0, s.hi = 1;
  Frame f;
  renderFrame(s, viewFor(s, c), w, h, c.rs, f);
  return f.image;
}

double maxDiff(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size()) return 1e9;
  double m = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    m = std::max(m, double(std::abs(a.rgba[i] - b.rgba[i])));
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
        c.rs.ert = 1.0;  // without early termination only float rounding differs: 1/255
        Image want = renderSingle(vol, c, W, H);
        double alpha = 0;
        for (size_t i = 3; i < want.rgba.size(); i += 4)
          alpha = std::max(alpha, double(want.rgba[i]));
        ASSERT_GT(alpha, 0.2) << "the reference image must show something";
        for (int P : {1, 2, 3, 4, 5, 7, 8})
          for (const std::string& name : compositorNames()) {
            c.ranks = P, c.compositor = name;
            Image got = renderDistributed(vol, c, W, H);
            EXPECT_LE(maxDiff(want, got), 1.0 / 255)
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
      EXPECT_LE(maxDiff(want, renderDistributed(vol, c, 48, 40)), 1.0 / 255) << P << "x" << K;
    }
}

}  // namespace
}  // namespace br
