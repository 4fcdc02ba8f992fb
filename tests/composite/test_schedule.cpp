// Every schedule for P = 1..64 and awkward image sizes (1x1, one pixel wide or tall, fewer
// pixels than ranks), checked symbolically (ScheduleCheck.h); the radix-k factorisation; and
// the checker catching deliberately broken schedules, so that its passing means something.
#include <gtest/gtest.h>

#include <utility>

#include "ScheduleCheck.h"
#include "core/Error.h"

namespace br {
namespace {

const std::vector<std::pair<int, int>> kSizes = {{1, 1}, {1, 7}, {7, 1}, {5, 3}, {16, 9}, {13, 11}};

TEST(Schedule, SplitRectTilesItsRegion) {
  for (Rect r : {Rect{2, 3, 9, 40}, Rect{0, 0, 50, 3}, Rect{1, 1, 2, 2}, Rect{0, 0, 3, 5}})
    for (int n = 1; n <= 12; ++n) {
      int64_t area = 0;
      for (int i = 0; i < n; ++i) {
        Rect p = splitRect(r, n, i);
        EXPECT_TRUE(contains(r, p));
        area += p.area();
        for (int j = 0; j < i; ++j) EXPECT_TRUE(clipRect(p, splitRect(r, n, j)).empty());
      }
      EXPECT_EQ(area, r.area());
    }
}

TEST(Schedule, RadixKFactors) {
  using V = std::vector<int>;
  EXPECT_EQ(radixKFactors(1), V{});
  EXPECT_EQ(radixKFactors(2), V{2});
  EXPECT_EQ(radixKFactors(8), V{8});
  EXPECT_EQ(radixKFactors(12), (V{4, 3}));
  EXPECT_EQ(radixKFactors(16), (V{4, 4}));
  EXPECT_EQ(radixKFactors(64), (V{8, 8}));
  EXPECT_EQ(radixKFactors(13), V{13});
  EXPECT_EQ(radixKFactors(26), (V{13, 2}));
  EXPECT_EQ(radixKFactors(9), (V{3, 3}));
  EXPECT_EQ(radixKFactors(64, 4), (V{4, 4, 4}));
  for (int P = 1; P <= 300; ++P) {
    int product = 1;
    for (int k : radixKFactors(P)) {
      product *= k;
      bool prime = k > 1;
      for (int d = 2; d * d <= k; ++d) prime = prime && k % d != 0;
      EXPECT_TRUE(k <= 8 || prime) << "P=" << P << " k=" << k;
    }
    EXPECT_EQ(product, P);
  }
}

TEST(Schedule, RoundCounts) {
  for (int P = 1; P <= 64; ++P) {
    int log2floor = 0, log2ceil = 0;
    while ((2 << log2floor) <= P) ++log2floor;
    while ((1 << log2ceil) < P) ++log2ceil;
    bool pow2 = (P & (P - 1)) == 0;
    EXPECT_EQ(binarySwapSchedule(P, 8, 8).rounds.size(), size_t(log2floor + (pow2 ? 0 : 1)));
    EXPECT_EQ(treeSchedule(P, 8, 8).rounds.size(), size_t(log2ceil));
    EXPECT_EQ(directSendSchedule(P, 8, 8).rounds.size(), size_t(P > 1));
    EXPECT_EQ(radixKSchedule(P, 8, 8).rounds.size(), radixKFactors(P).size());
    EXPECT_EQ(reduceSchedule(P, 8, 8, P / 2).rounds.size(), size_t(P > 1));
  }
}

// Binary swap sends each rank at most one message a round; direct-send at most P-1.
TEST(Schedule, MessagesPerRank) {
  for (int P : {5, 8, 13, 64}) {
    for (const Round& r : binarySwapSchedule(P, 64, 64).rounds) {
      std::vector<int> out(size_t(P), 0);
      for (const Transfer& t : r.transfers) EXPECT_LE(++out[size_t(t.from)], 1);
    }
    EXPECT_EQ(directSendSchedule(P, 64, 64).rounds[0].transfers.size(), size_t(P * (P - 1)));
  }
}

void checkAll(const std::string& name, int root) {
  for (int P = 1; P <= 64; ++P)
    for (auto [W, H] : kSizes) {
      int r = root < 0 ? P - 1 : std::min(root, P - 1);
      EXPECT_EQ(checkSchedule(scheduleByName(name, P, W, H, r)), "")
          << name << " P=" << P << " " << W << "x" << H;
    }
}

TEST(Schedule, DirectSendComposesEveryPixelOnceInOrder) {
  checkAll("direct-send", 0);
}
TEST(Schedule, BinarySwapComposesEveryPixelOnceInOrder) {
  checkAll("binary-swap", 0);
}
TEST(Schedule, RadixKComposesEveryPixelOnceInOrder) {
  checkAll("radix-k", 0);
}
TEST(Schedule, TreeComposesEveryPixelOnceInOrder) {
  checkAll("tree", 0);
}
TEST(Schedule, ReduceComposesEveryPixelOnceInOrderAtAnyRoot) {
  checkAll("reduce", 0);
  checkAll("reduce", 3);
  checkAll("reduce", -1);  // the last position
}
TEST(Schedule, RadixKWithOtherTargets) {
  for (int k : {2, 3, 4, 16})
    for (int P : {1, 6, 12, 17, 30, 64})
      EXPECT_EQ(checkSchedule(radixKSchedule(P, 13, 11, k)), "") << "k=" << k << " P=" << P;
}

// The compositor caches a schedule across frames keyed on rank 0's position only for entries
// that use it; every other entry must build the same schedule wherever rank 0 sits.
std::string scheduleText(const Schedule& s) {
  auto rect = [](const Rect& r) {
    return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
           std::to_string(r.y1) + ";";
  };
  std::string t;
  for (const Round& r : s.rounds) {
    for (const Transfer& x : r.transfers)
      t += std::to_string(x.from) + ">" + std::to_string(x.to) + (x.inFront ? "f" : "b") +
           rect(x.region);
    t += "|";
    for (const Rect& k : r.keep) t += rect(k);
    t += "\n";
  }
  for (const Rect& o : s.owned) t += rect(o);
  return t;
}

TEST(ScheduleRegistry, OnlyEntriesThatSayTheyUseRank0PositionDependOnIt) {
  for (const ScheduleEntry& e : scheduleRegistry()) {
    bool differs = false;
    for (int P : {2, 5, 8})
      for (int r = 1; r < P; ++r)
        differs =
            differs || scheduleText(e.build(P, 13, 11, 0)) != scheduleText(e.build(P, 13, 11, r));
    EXPECT_EQ(differs, e.usesRank0Position) << e.name;
  }
  EXPECT_TRUE(scheduleEntry("reduce").usesRank0Position);  // it roots at rank 0's position
}

TEST(ScheduleRegistry, NamesComeFromTheEntries) {
  ASSERT_EQ(scheduledAlgorithms().size(), scheduleRegistry().size());
  for (size_t i = 0; i < scheduleRegistry().size(); ++i) {
    EXPECT_EQ(scheduledAlgorithms()[i], scheduleRegistry()[i].name);
    EXPECT_EQ(&scheduleEntry(scheduledAlgorithms()[i]), &scheduleRegistry()[i]);
  }
  EXPECT_THROW(scheduleEntry("auto"), InternalError);
}

TEST(Schedule, EmptyImageHasNothingToSend) {
  for (const std::string& n : scheduledAlgorithms()) {
    Schedule s = scheduleByName(n, 7, 0, 5, 0);
    for (const Round& r : s.rounds) EXPECT_TRUE(r.transfers.empty()) << n;
    EXPECT_EQ(checkSchedule(s), "") << n;
  }
}

// The checker must fail schedules that composite out of order, lose or duplicate a pixel.
TEST(Schedule, CheckerCatchesBrokenSchedules) {
  Schedule flipped = binarySwapSchedule(6, 16, 9);
  flipped.rounds[1].transfers[0].inFront = !flipped.rounds[1].transfers[0].inFront;
  EXPECT_NE(checkSchedule(flipped), "");

  Schedule reordered = directSendSchedule(5, 16, 9);  // receive a far position before a near one
  auto& ts = reordered.rounds[0].transfers;
  for (size_t i = 0; i + 1 < ts.size(); ++i)
    if (ts[i].to == ts[i + 1].to && ts[i].inFront == ts[i + 1].inFront) {
      std::swap(ts[i], ts[i + 1]);
      break;
    }
  EXPECT_NE(checkSchedule(reordered), "");

  Schedule dropped = radixKSchedule(12, 16, 9);
  dropped.rounds[1].transfers.pop_back();
  EXPECT_NE(checkSchedule(dropped), "");

  Schedule duplicated = treeSchedule(4, 5, 3);
  duplicated.rounds[0].keep[1] = {0, 0, 5, 3};  // the sender keeps what it gave away
  duplicated.rounds[1].keep[1] = {0, 0, 5, 3};
  duplicated.owned[1] = {0, 0, 5, 3};
  EXPECT_NE(checkSchedule(duplicated), "");

  Schedule wrongPairing = treeSchedule(4, 5, 3);  // 0 takes 2 in round 0: not adjacent
  wrongPairing.rounds[0].transfers[0].from = 2;
  EXPECT_NE(checkSchedule(wrongPairing), "");
}

}  // namespace
}  // namespace br
