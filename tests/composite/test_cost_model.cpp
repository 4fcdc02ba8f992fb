// The auto compositor's cost model on synthetic costs, where the answer is known by hand:
// counting messages when only latency costs, and the regimes where each family must win.
#include <gtest/gtest.h>

#include "composite/CostModel.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "composite/ThreadRanks.h"

namespace br {
namespace {

TEST(CostModel, LatencyOnlyCountsMessagesOnTheCriticalPath) {
  const CommCosts latency{1.0, 0.0, 0.0};
  for (int P : {2, 5, 8, 64}) {
    int log2ceil = 0;
    while ((1 << log2ceil) < P) ++log2ceil;
    // reduce at rank 0's position: P-1 messages into the root, no gather.
    EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(P, 64, 64, 0), latency, 0.5, 0), P - 1);
    // direct-send: P-1 messages in and out per rank, then P-1 tiles into rank 0.
    EXPECT_DOUBLE_EQ(predictSeconds(directSendSchedule(P, 64, 64), latency, 0.5, 0), 2 * (P - 1));
    // tree ending on rank 0: one message a round.
    EXPECT_DOUBLE_EQ(predictSeconds(treeSchedule(P, 64, 64), latency, 0.5, 0), log2ceil);
    // tree ending elsewhere pays one more message for the gather.
    EXPECT_DOUBLE_EQ(predictSeconds(treeSchedule(P, 64, 64), latency, 0.5, 1), log2ceil + 1);
  }
}

// Fragments: positions held by one rank add up on it, and transfers between them cost only
// their blend. Reduce over 4 positions, rank 0 holding the root and position 1: 2 messages in.
TEST(CostModel, PositionsOfOneRankShareItsTimeAndNeedNoMessages) {
  const CommCosts latency{1.0, 0.0, 0.0};
  const std::vector<int> owners = {0, 0, 1, 1};
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(4, 64, 64, 0), latency, 0.5, 0), 3);
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(4, 64, 64, 0), latency, 0.5, 0, &owners), 2);
  // Blend only: rank 0 blends all three other positions' pixels in either model, but with
  // owners {0, 1, 0, 1} direct-send's tiles put two positions' blending on each rank.
  const CommCosts blend{0.0, 0.0, 1.0};
  const std::vector<int> alternate = {0, 1, 0, 1};
  const double one = predictSeconds(directSendSchedule(4, 64, 64), blend, 1.0, 0);
  const double two = predictSeconds(directSendSchedule(4, 64, 64), blend, 1.0, 0, &alternate);
  EXPECT_GT(two, one);
}

TEST(CostModel, BandwidthOnlyCountsActiveBytes) {
  // Two ranks, reduce, every pixel active: one 16-byte-a-pixel image in one run plus the header.
  const CommCosts bandwidth{0.0, 1.0, 0.0};
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 1.0, 0), 1600 + 8 + 32);
  // Nothing active: the header and one (inactive) run a row.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 0.0, 0), 32 + 80);
}

TEST(CostModel, CopyCostCountsEncodedKeptClearedAndGatheredPixels) {
  // mu only, every pixel active, a 10x10 image.
  const CommCosts copy{0.0, 0.0, 0.0, 1.0};
  // reduce onto position 0: the root clears a buffer (half of 100) and copies its 100 into it
  // while position 1 encodes its 100; the gather is the root's dense copy of its own 100.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), copy, 1.0, 0), 150 + 100);
  // binary-swap: each clears and copies the half it keeps (25 + 50) and encodes the other half
  // (50), then the halves are gathered in parallel (rank 0 copies its 50 while the other
  // encodes 50).
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), copy, 1.0, 0), 125 + 50);
  // Nothing active: nothing to encode, but the executor still copies what it keeps densely.
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), copy, 0.0, 0), 75 + 50);
}

// The partials' rectangles and active pixels, worked by hand: binary-swap at P = 2 on a 10x10
// image (piece 0 = rows 0-4 to position 0, piece 1 = rows 5-9 to position 1). Position 0 covers
// rows 0-4 only, every pixel active (50); position 1 the whole image at density 1/2 (50).
TEST(CostModel, LayoutFollowsTheExecutorsExtents) {
  const CommCosts c{1.0, 0.0, 0.0, 1.0};  // a second a message, a second a pixel copied
  PartialsLayout layout{{{0, 0, 10, 5}, {0, 0, 10, 10}}, {50, 50}};
  // Round 0. Position 0 sends nothing (rows 5-9 miss its rectangle); it receives one message
  // and clears and copies its rows 0-4: 1 + 25 + 50 = 76. Position 1 sends rows 0-4 at density
  // 1/2 (25 pixels encoded), then clears and copies rows 5-9: 1 + 25 + 25 + 50 = 101.
  // Gather: position 0 (rank 0) copies its 50 pixels densely while position 1 encodes its 25
  // active ones (rows 5-9 at density 1/2), and one message: 1 + max(50, 25) = 51.
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), c, 0.5, 0, nullptr, &layout),
                   101 + 51);
  // Position 0 empty: it keeps nothing and receives rows 0-4 into a new buffer over them (25
  // cleared, nothing copied; with the message 26); position 1 as before (101). Gather: rank 0
  // copies its rows 0-4 (50) densely while position 1 encodes 25: 1 + 50.
  PartialsLayout empty{{{0, 0, 0, 0}, {0, 0, 10, 10}}, {0, 50}};
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), c, 0.25, 0, nullptr, &empty),
                   101 + 51);
  // Without a layout every position covers the image at the mean density, here 0.2: each
  // rank clears and copies its half (25 + 50), encodes 10 of the other's 50 pixels and sends one
  // message (86); the gather is 1 + max(50, 10).
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), c, 0.2, 0), 86 + 51);
}

TEST(CostModel, LocalSecondsBlendClearAndScan) {
  const CommCosts c{0.0, 0.0, 2.0, 1.0};
  // 10 pixels blended at 2 s, 100 cleared and 40 scanned at half a copy each.
  EXPECT_DOUBLE_EQ(predictLocalSeconds(c, 10, 100, 40), 20 + 50 + 20);
  EXPECT_DOUBLE_EQ(predictLocalSeconds(CommCosts{1, 1, 0, 0}, 10, 100, 40), 0);
}

// Active pixels are counted on every 4th row and scaled to the image's rows; each position's
// count comes from the rank holding it, bit for bit on every rank.
TEST(CostModel, ActivePixelsByPositionOnEveryRank) {
  std::mutex m;
  std::vector<std::vector<double>> got(2);
  runThreadRanks(2, [&](Communicator& comm) {
    const std::vector<int> owners = {1, 0, 1};
    PartialImage full, half, none;
    full.reset({0, 0, 10, 8});
    std::fill(full.rgba.begin(), full.rgba.end(), 0.5f);
    half.reset({2, 3, 12, 13});  // 10 rows: rows 0, 4, 8 counted, scaled by 10 / 3
    for (int y = half.rect.y0; y < half.rect.y1; ++y)
      for (int x = half.rect.x0; x < half.rect.x0 + 4; ++x) half.pixel(x, y)[3] = 0.25f;
    none.reset({0, 0, 0, 0});
    std::vector<const PartialImage*> mine;
    if (comm.rank() == 1)
      mine = {&full, &half};
    else
      mine = {&none};
    std::vector<double> a = activePixels(comm, mine, owners);
    std::lock_guard<std::mutex> lock(m);
    got[size_t(comm.rank())] = a;
  });
  EXPECT_EQ(got[0], got[1]);
  ASSERT_EQ(got[0].size(), 3u);
  EXPECT_DOUBLE_EQ(got[0][0], 80);
  EXPECT_DOUBLE_EQ(got[0][1], 0);
  EXPECT_NEAR(got[0][2], 40, 1e-9);  // 12 counted on 3 of 10 rows
  PartialsLayout layout{{{0, 0, 10, 8}, {0, 0, 0, 0}, {2, 3, 12, 13}}, got[0]};
  EXPECT_DOUBLE_EQ(activeFraction(layout, 10, 10), 120.0 / 300);
  // Rank 1 reads 2 of 8 rows of 10 pixels and 3 of 10 rows of 10: 50 pixels.
  EXPECT_DOUBLE_EQ(scannedPixels(layout, {1, 0, 1}), 50);
}

TEST(CostModel, MeasuredCostsArePositiveAndTheSameOnEveryRank) {
  std::mutex m;
  std::vector<CommCosts> got;
  runThreadRanks(3, [&](Communicator& comm) {
    CommCosts c = measureCosts(comm);
    std::lock_guard<std::mutex> lock(m);
    got.push_back(c);
  });
  ASSERT_EQ(got.size(), 3u);
  for (const CommCosts& c : got) {
    // A pixel blended or copied costs something, and less than a millisecond.
    EXPECT_GT(c.secondsPerPixel, 0);
    EXPECT_LT(c.secondsPerPixel, 1e-3);
    EXPECT_GT(c.secondsPerPixelCopied, 0);
    EXPECT_LT(c.secondsPerPixelCopied, 1e-3);
    EXPECT_EQ(c.secondsPerPixelCopied, got[0].secondsPerPixelCopied);  // bit-identical
    EXPECT_EQ(c.secondsPerPixel, got[0].secondsPerPixel);
  }
}

TEST(CostModel, ChoosesByRegime) {
  // Latency-bound, many ranks, tiny image: the tree's log2 P messages win.
  EXPECT_EQ(chooseCompositor(64, 32, 32, 0.5, {1e-3, 1e-12, 1e-12}, 0).name, "tree");
  // Bandwidth-bound, big image: a scheme that splits the image, never whole-image tree/reduce.
  std::string big = chooseCompositor(64, 1024, 1024, 0.5, {1e-9, 1e-9, 1e-12}, 0).name;
  EXPECT_TRUE(big == "direct-send" || big == "binary-swap" || big == "radix-k") << big;
  // One rank: nothing to do, every prediction is 0 and the first listed wins the tie.
  CompositorChoice one = chooseCompositor(1, 64, 64, 0.5, {1e-6, 1e-9, 1e-9}, 0);
  EXPECT_EQ(one.seconds, 0.0);
  EXPECT_EQ(one.name, scheduledAlgorithms()[0]);
}

TEST(CostModel, ReasonNamesTheChoiceAndEveryAlternative) {
  CompositorChoice c = chooseCompositor(12, 256, 128, 0.2, {5e-6, 1e-9, 2e-9}, 3);
  EXPECT_EQ(c.reason.rfind(c.name + ": predicted ", 0), 0u) << c.reason;
  for (const std::string& n : scheduledAlgorithms())
    EXPECT_NE(c.reason.find(n), std::string::npos) << n << " missing from " << c.reason;
  std::printf("%s\n", c.reason.c_str());
}

}  // namespace
}  // namespace br
