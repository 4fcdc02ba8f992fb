// The auto compositor's cost model on synthetic costs, where the answer is known by hand:
// counting messages when only latency costs, and the regimes where each family must win.
#include <gtest/gtest.h>

#include "composite/CostModel.h"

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

TEST(CostModel, BandwidthOnlyCountsActiveBytes) {
  // Two ranks, reduce, every pixel active: one 16-byte-a-pixel image plus the 40-byte framing.
  const CommCosts bandwidth{0.0, 1.0, 0.0};
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 1.0, 0), 1600 + 40);
  // Nothing active: framing only.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bandwidth, 0.0, 0), 40);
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
