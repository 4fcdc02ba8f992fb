// Every compositor, run as P threads-as-ranks, against compositing all partial images in one
// process (compositeInOrder). The tolerance is 1e-5 per channel: the schedules associate `over`
// differently (a tree of merges instead of one front-to-back chain), which is exact in real
// arithmetic and differs only by float rounding, a few ulps of values <= 1 per merge level.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <numeric>
#include <random>
#include <set>

#include "composite/Compositor.h"
#include "composite/LocalComposite.h"
#include "composite/ScheduleRunner.h"
#include "composite/ThreadRanks.h"
#include "core/Error.h"

namespace br {
namespace {

constexpr float kTolerance = 1e-5f;

struct Case {
  int width = 0, height = 0;
  std::vector<PartialImage> partials;  // by rank
  std::vector<Rect> rects;
  std::vector<int> order;
};

// Random premultiplied pixels with ~30% exactly transparent.
void fillRandom(PartialImage& p, std::mt19937& rng, double holes) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t i = 0; i < p.rgba.size(); i += 4) {
    if (u(rng) < holes) continue;
    float a = u(rng);
    for (int c = 0; c < 3; ++c) p.rgba[i + size_t(c)] = a * u(rng);
    p.rgba[i + 3] = a;
  }
}

// Each rank draws one of the awkward kinds: empty, all-inactive, covering everything, a random
// rect (sometimes overhanging the image), a one-pixel-wide column or a one-pixel-tall row.
Case randomCase(int P, int W, int H, unsigned seed) {
  std::mt19937 rng(seed);
  Case c;
  c.width = W, c.height = H;
  auto coord = [&](int n) { return std::uniform_int_distribution<int>(0, std::max(0, n))(rng); };
  for (int r = 0; r < P; ++r) {
    PartialImage p;
    Rect rect;
    int kind = std::uniform_int_distribution<int>(0, 5)(rng);
    int x0 = coord(W - 1), y0 = coord(H - 1);
    switch (kind) {
      case 0:
        rect = {x0, y0, x0, y0};
        break;
      case 1:
      case 3:
        rect = {x0, y0, x0 + 1 + coord(W), y0 + 1 + coord(H)};
        break;
      case 2:
        rect = {0, 0, W, H};
        break;
      case 4:
        rect = {x0, 0, x0 + 1, H};
        break;
      case 5:
        rect = {0, y0, W, y0 + 1};
        break;
    }
    p.reset(rect);
    if (kind != 1) fillRandom(p, rng, 0.3);
    c.rects.push_back(rect);
    c.partials.push_back(std::move(p));
  }
  c.order.resize(size_t(P));
  std::iota(c.order.begin(), c.order.end(), 0);
  std::shuffle(c.order.begin(), c.order.end(), rng);
  return c;
}

Image reference(const Case& c, const std::vector<int>& order) {
  Image out(c.width, c.height);
  compositeInOrder(c.partials, order, out);
  return out;
}

struct Result {
  Image image;
  std::vector<CompositeReport> reports;  // by rank
  std::vector<uint64_t> bytes;           // bytesSent by rank
};

// Runs `frames` composites of c (with `order`) through a fresh compositor on every rank.
Result runCompositor(const std::string& name, const Case& c, const std::vector<int>& order,
                     int frames = 1) {
  const int P = int(c.partials.size());
  Result res;
  res.image = Image(c.width, c.height);
  res.reports.resize(size_t(P));
  res.bytes.resize(size_t(P));
  std::mutex m;
  runThreadRanks(P, [&](Communicator& comm) {
    auto comp = makeCompositor(name);  // one instance per rank
    for (int f = 0; f < frames; ++f) {
      Image out(c.width, c.height);
      CompositeReport rep = comp->composite(comm, c.partials[size_t(comm.rank())], order, c.rects,
                                            c.width, c.height, out);
      std::lock_guard<std::mutex> lk(m);
      res.reports[size_t(comm.rank())] = rep;
      if (comm.rank() == 0) res.image = std::move(out);
    }
    res.bytes[size_t(comm.rank())] = comm.bytesSent();
  });
  return res;
}

float maxDiff(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  float d = 0;
  for (size_t i = 0; i < std::min(a.rgba.size(), b.rgba.size()); ++i)
    d = std::max(d, std::fabs(a.rgba[i] - b.rgba[i]));
  return d;
}

class EveryCompositor : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryCompositor, MatchesOneProcessForP1To16) {
  const std::vector<std::pair<int, int>> sizes = {{37, 23}, {1, 19}, {19, 1}, {1, 1}, {3, 2}};
  for (int P = 1; P <= 16; ++P)
    for (auto [W, H] : sizes) {
      Case c = randomCase(P, W, H, unsigned(1000 * P + W * 7 + H));
      Result r = runCompositor(GetParam(), c, c.order);
      EXPECT_LE(maxDiff(r.image, reference(c, c.order)), kTolerance)
          << GetParam() << " P=" << P << " " << W << "x" << H;
      for (const CompositeReport& rep : r.reports)
        EXPECT_EQ(rep.algorithm, r.reports[0].algorithm) << "ranks disagree on the algorithm";
    }
}

TEST_P(EveryCompositor, MatchesOneProcessForLargePWithTinyImages) {
  for (int P : {31, 64})
    for (auto [W, H] : std::vector<std::pair<int, int>>{{9, 7}, {1, 1}, {5, 1}}) {
      Case c = randomCase(P, W, H, unsigned(P * 31 + W + H));
      Result r = runCompositor(GetParam(), c, c.order);
      EXPECT_LE(maxDiff(r.image, reference(c, c.order)), kTolerance)
          << GetParam() << " P=" << P << " " << W << "x" << H;
    }
}

// Back-to-back frames on one instance (tags reused, schedule cached, auto measured once).
TEST_P(EveryCompositor, RepeatedFramesStayCorrect) {
  Case c = randomCase(6, 29, 17, 77);
  Result r = runCompositor(GetParam(), c, c.order, 3);
  EXPECT_LE(maxDiff(r.image, reference(c, c.order)), kTolerance);
}

// A wrong visibility order must show: every rank covers the image with a distinct, half-opaque
// colour, so exchanging two neighbours in the order changes every pixel by far more than the
// tolerance. Here the compositor gets the permuted order and is compared to the true one.
TEST_P(EveryCompositor, WrongVisibilityOrderIsCaught) {
  const int P = 5, W = 12, H = 9;
  Case c;
  c.width = W, c.height = H;
  for (int r = 0; r < P; ++r) {
    PartialImage p;
    p.reset({0, 0, W, H});
    for (size_t i = 0; i < p.rgba.size(); i += 4) {
      p.rgba[i + size_t(r % 3)] = 0.6f;
      p.rgba[i + 3] = 0.6f;
    }
    c.rects.push_back(p.rect);
    c.partials.push_back(std::move(p));
  }
  c.order = {3, 1, 4, 0, 2};
  std::vector<int> permuted = {1, 3, 4, 0, 2};  // ranks 3 and 1 differ in colour
  EXPECT_LE(maxDiff(runCompositor(GetParam(), c, c.order).image, reference(c, c.order)),
            kTolerance);
  EXPECT_GT(maxDiff(runCompositor(GetParam(), c, permuted).image, reference(c, c.order)), 0.05f);
}

// One rank passing a partial image that disagrees with rects fails every rank, none hangs.
TEST_P(EveryCompositor, BadArgumentOnOneRankFailsAllRanks) {
  Case c = randomCase(4, 10, 10, 5);
  c.rects[2] = {1, 1, 4, 4};  // rank 2 passes a partial over {0, 0, 3, 3} instead
  std::atomic<int> threw{0};
  runThreadRanks(4, [&](Communicator& comm) {
    auto comp = makeCompositor(GetParam());
    PartialImage mine = c.partials[size_t(comm.rank())];
    if (comm.rank() == 2) mine.reset({0, 0, 3, 3});
    Image out(10, 10);
    try {
      comp->composite(comm, mine, c.order, c.rects, 10, 10, out);
    } catch (const InternalError&) {
      ++threw;
    }
  });
  EXPECT_EQ(threw.load(), 4);
}

// Fragments (design.md §5): F positions of the visibility order held by P <= F ranks, a rank
// holding several, non-adjacent ones (a spread decomposition). Every compositor runs its
// schedule over the positions and must equal compositing all F in order in one process; a
// rank holding every other position is the hard case (no two of its images are neighbours).
TEST_P(EveryCompositor, FragmentsSeveralPerRankMatchOneProcess) {
  for (int P : {1, 2, 3, 4, 5})
    for (int F : {P, P + 1, 2 * P, 3 * P + 1}) {
      Case c = randomCase(F, 31, 19, unsigned(100 * P + F));
      // Position p (front to back) is partial c.order[p]; owners: every rank once, then random,
      // or strictly alternating.
      std::mt19937 rng(unsigned(P * 7 + F));
      std::vector<int> owners(static_cast<size_t>(F));
      for (int p = 0; p < F; ++p)
        owners[size_t(p)] = p < P ? p : std::uniform_int_distribution<int>(0, P - 1)(rng);
      if (F % 2 == 0)
        for (int p = 0; p < F; ++p) owners[size_t(p)] = p % P;
      std::shuffle(owners.begin(), owners.begin() + std::min(P, F), rng);
      std::vector<Rect> rects;
      for (int p = 0; p < F; ++p) rects.push_back(c.rects[size_t(c.order[size_t(p)])]);
      Image got;
      std::mutex m;
      runThreadRanks(P, [&](Communicator& comm) {
        auto comp = makeCompositor(GetParam());
        std::vector<const PartialImage*> mine;
        for (int p = 0; p < F; ++p)
          if (owners[size_t(p)] == comm.rank())
            mine.push_back(&c.partials[size_t(c.order[size_t(p)])]);
        for (int frame = 0; frame < 2; ++frame) {  // the second reuses the cached schedule
          Image out(c.width, c.height);
          comp->compositeFragments(comm, mine, owners, rects, c.width, c.height, out);
          std::lock_guard<std::mutex> lk(m);
          if (comm.rank() == 0) got = std::move(out);
        }
      });
      EXPECT_LE(maxDiff(got, reference(c, c.order)), kTolerance)
          << GetParam() << " P=" << P << " F=" << F;
    }
}

// The executor's working images: one a position the rank holds and one spare shared by them all
// (each is a buffer with room for the whole image), so a rank holding 3 positions keeps 4, not
// the 6 of a spare a position. The storages change roles as they swap, so a frame like the one
// before can still first write some room of one, but once each has played its roles (within 4
// frames for 4 storages) a further frame writes no new memory (the same storages, nothing
// written beyond what was), and every frame equals one process.
TEST(ScheduleBuffers, OneWorkingImageAPositionAndOneSpareReusedWarm) {
  const int P = 2, F = 6;
  Case c = randomCase(F, 29, 17, 7u);
  for (auto& p : c.partials) {  // every position covers the image: every round rewrites it
    PartialImage q;
    q.reset({0, 0, c.width, c.height});
    std::mt19937 rng(unsigned(p.rgba.size()));
    fillRandom(q, rng, 0.3);
    p = std::move(q);
  }
  std::vector<int> owners(F);
  std::vector<Rect> rects(F, Rect{0, 0, c.width, c.height});
  for (int p = 0; p < F; ++p) owners[size_t(p)] = p % P;
  const Image want = reference(c, c.order);
  for (const std::string& name : scheduledAlgorithms()) {
    std::mutex m;
    Image got;
    runThreadRanks(P, [&](Communicator& comm) {
      const Schedule s = scheduleByName(name, F, c.width, c.height, 0);
      std::vector<const PartialImage*> mine;
      for (int p = 0; p < F; ++p)
        if (owners[size_t(p)] == comm.rank())
          mine.push_back(&c.partials[size_t(c.order[size_t(p)])]);
      ScheduleBuffers buffers;
      // Each working image's storage and how much of it was written, in any order (they swap).
      auto memory = [&] {
        std::multiset<std::pair<const float*, size_t>> m;
        for (const PartialImage& h : buffers.held) m.insert({h.rgba.data(), h.written});
        m.insert({buffers.spare.rgba.data(), buffers.spare.written});
        return m;
      };
      std::multiset<std::pair<const float*, size_t>> before;
      for (int frame = 0; frame < 6; ++frame) {
        Image out(c.width, c.height);
        before = memory();
        runSchedule(comm, s, mine, owners, rects, out, &buffers);
        std::lock_guard<std::mutex> lk(m);
        if (comm.rank() == 0) got = std::move(out);
      }
      std::set<const float*> storages;
      for (const auto& [data, written] : memory())
        if (data) storages.insert(data);
      std::lock_guard<std::mutex> lk(m);
      EXPECT_EQ(buffers.held.size(), 3u) << name;
      // (none where the schedule never rewrites this rank's positions: tree's, reduce's leaves)
      EXPECT_TRUE(storages.empty() || storages.size() == 4u)
          << name << " rank " << comm.rank() << ": " << storages.size() << " storages";
      EXPECT_TRUE(memory() == before) << name << " rank " << comm.rank();
    });
    EXPECT_LE(maxDiff(got, want), kTolerance) << name;
  }
}

// The fragments' order matters as much as the ranks' order: two neighbouring positions of
// different ranks swapped must show (every partial covers the image, half opaque, distinct).
TEST_P(EveryCompositor, FragmentsInTheWrongOrderAreCaught) {
  const int P = 2, F = 4, W = 8, H = 6;
  std::vector<PartialImage> parts(F);
  for (int p = 0; p < F; ++p) {
    parts[size_t(p)].reset({0, 0, W, H});
    for (size_t i = 0; i < parts[size_t(p)].rgba.size(); i += 4) {
      parts[size_t(p)].rgba[i + size_t(p % 3)] = 0.6f;
      parts[size_t(p)].rgba[i + 3] = 0.6f;
    }
  }
  std::vector<int> identity = {0, 1, 2, 3};
  Image want(W, H);
  compositeInOrder(parts, identity, want);
  auto run = [&](const std::vector<int>& imageAt) {  // position p shows parts[imageAt[p]]
    const std::vector<int> owners = {0, 1, 0, 1};
    Image got;
    std::mutex m;
    runThreadRanks(P, [&](Communicator& comm) {
      std::vector<const PartialImage*> mine;
      for (int p = 0; p < F; ++p)
        if (owners[size_t(p)] == comm.rank()) mine.push_back(&parts[size_t(imageAt[size_t(p)])]);
      Image out(W, H);
      makeCompositor(GetParam())
          ->compositeFragments(comm, mine, owners, std::vector<Rect>(F, Rect{0, 0, W, H}), W, H,
                               out);
      std::lock_guard<std::mutex> lk(m);
      if (comm.rank() == 0) got = std::move(out);
    });
    return got;
  };
  EXPECT_LE(maxDiff(run(identity), want), kTolerance);
  EXPECT_GT(maxDiff(run({1, 0, 2, 3}), want), 0.05f);
}

INSTANTIATE_TEST_SUITE_P(Compositors, EveryCompositor, ::testing::ValuesIn(compositorNames()),
                         [](const auto& info) {
                           std::string n = info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(Registry, NamesAndUnknownName) {
  std::vector<std::string> want = {"direct-send", "binary-swap", "radix-k",
                                   "tree",        "reduce",      "auto"};
  EXPECT_EQ(compositorNames(), want);
  for (const std::string& n : want) EXPECT_EQ(makeCompositor(n)->name(), n);
  EXPECT_THROW(makeCompositor("icet"), UsageError);
}

TEST(Auto, ReportsItsChoiceAndReason) {
  Case c = randomCase(8, 40, 30, 9);
  Result r = runCompositor("auto", c, c.order, 2);
  const std::string& a = r.reports[0].algorithm;
  std::vector<std::string> names = compositorNames();
  EXPECT_NE(std::find(names.begin(), names.end() - 1, a), names.end() - 1) << a;
  EXPECT_EQ(r.reports[0].reason.rfind(a + ": predicted ", 0), 0u) << r.reports[0].reason;
  for (const CompositeReport& rep : r.reports) EXPECT_EQ(rep.algorithm, a);
  std::printf("auto at P=8, 40x30: %s\n", r.reports[0].reason.c_str());
}

}  // namespace
}  // namespace br
