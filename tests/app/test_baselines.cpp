// The baseline renderers (--renderer sort-middle|slivr, docs/design.md §8) against brickray:
// the same lattice, camera and transfer function, so the same picture, at P = 1..4 ranks as
// threads (the code path MPI runs); and the mistakes the comparison must catch.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include "app/Frame.h"
#include "baseline/Baseline.h"
#include "composite/ThreadRanks.h"
#include "core/Error.h"

namespace br {
namespace {

constexpr int W = 56, H = 44;

struct Job {
  std::string renderer = "brickray";  // or a baseline's name
  int ranks = 1, ghost = 1;
  RenderSettings rs;
  BaselineOptions options;
};

struct Result {
  Image image;
  uint64_t samples = 0;
  std::string exchange;
};

// Marschner-Lobb with the default transfer function, as the command line renders it.
Result render(const Job& run) {
  Result out;
  std::mutex m;
  runThreadRanks(run.ranks, [&](Communicator& comm) {
    SceneOptions so;
    so.input = "builtin:marschner-lobb:23x19x21";
    so.ghost = run.ghost;
    so.showProgress = false, so.quiet = true;
    Scene s = loadScene(so, comm);
    const View3D v = orbit(defaultView(s.info.domain()), 30, 25);
    Frame f;
    if (run.renderer == "brickray") {
      auto comp = comm.size() > 1 ? makeCompositor("direct-send") : nullptr;
      renderFrame(s, comm, comp.get(), v, W, H, run.rs, f);
    } else {
      auto b = makeBaseline(run.renderer, run.options);
      renderFrame(s, comm, *b, v, W, H, run.rs, f);
      renderFrame(s, comm, *b, v, W, H, run.rs, f);  // a second frame reuses the buffers
    }
    if (comm.rank() == 0) {
      std::lock_guard<std::mutex> lk(m);
      out.image = f.image;
      out.samples = f.samples;
      out.exchange = f.report.algorithm;
    }
  });
  return out;
}

// Largest channel difference in 8-bit levels, over a black background.
double levels(const Image& a, const Image& b) {
  if (a.rgba.size() != b.rgba.size()) return 1e9;
  double m = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    m = std::max(m, 255.0 * std::abs(double(a.rgba[i]) - double(b.rgba[i])));
  return m;
}

// The baselines sample in double precision where brickray's kernel computes positions in
// float, so sample values differ by ~1e-6. Measured worst over the cases below: 0.0002 levels
// (0.0007 shaded). With termination off the bound is 0.05 levels, 70 times the worst; with the
// default termination a sample on the edge may end a ray one sample apart, so the bound is the
// issue's (2 levels sort-middle, 3 slivr) less one level for the 8-bit rounding of the MPI tests.
constexpr double kSameSamples = 0.05;
double bound(double ert, double issue) {
  return ert >= 1 ? kSameSamples : issue - 1;
}

TEST(Baselines, SortMiddleEqualsBrickray) {
  for (double ert : {1.0, 0.99}) {
    Job ref;
    ref.rs.ert = ert;
    const Image want = render(ref).image;
    for (int P : {1, 2, 3, 4}) {
      Job r = ref;
      r.renderer = "sort-middle", r.ranks = P;
      const Result got = render(r);
      // Sort-middle ends each pixel's sorted samples at --ert, as one brickray process does.
      EXPECT_LE(levels(want, got.image), bound(ert, 2)) << "P=" << P << " ert " << ert;
      EXPECT_EQ(got.exchange, "sort-middle");
      EXPECT_GT(got.samples, 0u);
    }
  }
}

TEST(Baselines, SlivrEqualsBrickray) {
  for (double ert : {1.0, 0.99})
    for (int P : {1, 2, 3, 4}) {
      // slivr ends each brick's rays at --ert as brickray does, so the reference has P bricks.
      Job ref;
      ref.rs.ert = ert, ref.ranks = P;
      Job r = ref;
      r.renderer = "slivr";
      const Result got = render(r);
      EXPECT_LE(levels(render(ref).image, got.image), bound(ert, 3)) << "P=" << P << " ert " << ert;
      EXPECT_EQ(got.exchange, "direct-send");
    }
}

TEST(Baselines, ShadedAcrossRanks) {
  Job ref;
  ref.rs.ert = 1.0, ref.rs.shade = true, ref.ghost = 2;
  const Image want = render(ref).image;
  for (const char* name : {"sort-middle", "slivr"}) {
    Job r = ref;
    r.renderer = name, r.ranks = 3;
    EXPECT_LE(levels(want, render(r).image), kSameSamples) << name;
  }
}

// The comparisons above would catch a wrong sort or a lattice per brick.
TEST(Baselines, TheComparisonCatchesMistakes) {
  Job ref;
  ref.rs.ert = 1.0;
  const Image want = render(ref).image;
  Job r = ref;
  r.renderer = "sort-middle", r.ranks = 2;
  r.options.reverseDepthOrder = true;  // back to front
  EXPECT_GT(levels(want, render(r).image), 3.0);
  for (const char* name : {"sort-middle", "slivr"}) {
    Job local = ref;
    local.renderer = name, local.ranks = 3;
    local.rs.localLattice = true;  // each brick from its own entry point
    EXPECT_GT(levels(want, render(local).image), 3.0) << name;
  }
}

TEST(Baselines, StripsBalanceTheWeights) {
  using baseline::balancedStrips;
  EXPECT_EQ(balancedStrips({0, 0, 0, 0, 0, 0}, 3), (std::vector<int>{0, 2, 4, 6}));
  EXPECT_EQ(balancedStrips({1, 1, 1, 1, 4, 0}, 2), (std::vector<int>{0, 4, 6}));
  EXPECT_EQ(balancedStrips({0, 0, 9, 0}, 3), (std::vector<int>{0, 3, 3, 4}));
  EXPECT_EQ(balancedStrips({1, 1}, 4), (std::vector<int>{0, 1, 1, 2, 2}));
  EXPECT_EQ(balancedStrips({5}, 1), (std::vector<int>{0, 1}));
}

TEST(Baselines, UnknownNameIsAUsageError) {
  EXPECT_THROW(makeBaseline("brickray"), UsageError);
  EXPECT_EQ(rendererNames(), (std::vector<std::string>{"brickray", "sort-middle", "slivr"}));
}

}  // namespace
}  // namespace br
