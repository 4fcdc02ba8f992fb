// The auto compositor's cost model on synthetic costs, where the answer is known by hand:
// counting messages when only latency costs, and the regimes where each family must win.
#include <gtest/gtest.h>

#include "composite/CostModel.h"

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
  // Two ranks, reduce, every pixel active: one 16-byte-a-pixel image plus the 40-byte framing.
  const CommCosts bandwidth{0.0, 1.0, 0.0};
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 1.0, 0), 1600 + 40);
  // Nothing active: framing only.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 0.0, 0), 40);
}

TEST(CostModel, CopyCostCountsEncodedKeptAndGatheredPixels) {
  // mu only, every pixel active, a 10x10 image.
  const CommCosts copy{0.0, 0.0, 0.0, 1.0};
  // reduce onto position 0: the root keeps (copies) 100 pixels while position 1 encodes its
  // 100; the gather is the root's copy of its own 100.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), copy, 1.0, 0), 100 + 100);
  // binary-swap: each keeps one half and encodes the other (100), then the halves are gathered
  // in parallel (rank 0 copies its 50 while the other encodes 50).
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), copy, 1.0, 0), 100 + 50);
  // Nothing active: nothing to copy.
  EXPECT_DOUBLE_EQ(predictSeconds(binarySwapSchedule(2, 10, 10), copy, 0.0, 0), 0);
}

TEST(CostModel, LocalCompositingIsTheSlowestRanksCopyAndRankZerosClear) {
  const CommCosts copy{0.0, 0.0, 0.0, 1.0};
  // Rank 0: a 4x4 partial plus half a pixel for each of the 100 it clears (66); rank 1: 100.
  EXPECT_DOUBLE_EQ(predictLocalSeconds({{0, 0, 4, 4}, {0, 0, 10, 10}}, 10, 10, copy), 100);
  EXPECT_DOUBLE_EQ(predictLocalSeconds({{0, 0, 4, 4}, {0, 0, 2, 2}}, 10, 10, copy), 66);
  // Rects off the image count only their part on it.
  EXPECT_DOUBLE_EQ(predictLocalSeconds({{-5, -5, 0, 0}, {-5, -5, 5, 5}}, 10, 10, copy), 50);
  EXPECT_DOUBLE_EQ(predictLocalSeconds({{0, 0, 10, 10}}, 10, 10, CommCosts{1, 1, 1, 0}), 0);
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
