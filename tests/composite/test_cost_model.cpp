// The auto compositor's cost model on synthetic costs, where the answer is known by hand:
// counting messages when only latency costs, and the regimes where each family must win.
#include <gtest/gtest.h>

#include "composite/CostModel.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <initializer_list>
#include <mutex>
#include <thread>
#include <tuple>
#include <vector>

#include "composite/ScheduleRunner.h"
#include "composite/ThreadRanks.h"

namespace br {
namespace {

// Costs where only the named terms cost: a unit a call, n or m of one kind of operation.
CommCosts only(std::initializer_list<std::tuple<CostOp, double, double, double>> terms) {
  CommCosts c;
  for (const auto& [k, fixed, perN, perM] : terms) c.op[int(k)] = {fixed, perN, perM};
  return c;
}

TEST(CostModel, OpCountsChargeCallsUnitsAndSecondUnits) {
  OpCounts n;
  n.add(CostOp::Encode, 100, 40);
  n.add(CostOp::Encode, 50, 10);
  n.add(CostOp::Recv, 1000);
  // Encode: 2 calls at 3 s, 150 pixels at 1 s, 50 active at 10 s; recv: 1 call, 1000 bytes at 2.
  const CommCosts c = only({{CostOp::Encode, 3, 1, 10}, {CostOp::Recv, 0, 2, 0}});
  EXPECT_DOUBLE_EQ(n.seconds(c), 6 + 150 + 500 + 2000);
}

// A second a message received counts the messages into the busiest rank.
TEST(CostModel, ReceivesCountMessagesIntoTheBusiestRank) {
  const CommCosts recv = only({{CostOp::Recv, 1, 0, 0}});
  for (int P : {2, 5, 8, 64}) {
    int log2ceil = 0;
    while ((1 << log2ceil) < P) ++log2ceil;
    // reduce at rank 0's position: P-1 messages into the root, no gather.
    EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(P, 64, 64, 0), recv, 0.5, 0), P - 1);
    // direct-send: P-1 tiles into every rank, then P-1 into rank 0.
    EXPECT_DOUBLE_EQ(predictSeconds(directSendSchedule(P, 64, 64), recv, 0.5, 0), 2 * (P - 1));
    // tree: position 0 receives one a round.
    EXPECT_DOUBLE_EQ(predictSeconds(treeSchedule(P, 64, 64), recv, 0.5, 0), log2ceil);
  }
}

// Fragments: positions held by one rank add up on it, and transfers between them send nothing
// (they are still encoded and blended). Reduce over 4 positions, rank 0 holding the root and
// position 1: 2 messages in.
TEST(CostModel, PositionsOfOneRankShareItsWorkAndNeedNoMessages) {
  const CommCosts recv = only({{CostOp::Recv, 1, 0, 0}});
  const std::vector<int> owners = {0, 0, 1, 1};
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(4, 64, 64, 0), recv, 0.5, 0), 3);
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(4, 64, 64, 0), recv, 0.5, 0, &owners), 2);
  // A second an encode: rank 0 encodes position 1's image for the root, rank 1 encodes
  // positions 2 and 3 (reduce sends every image to the root in one round).
  const CommCosts encode = only({{CostOp::Encode, 1, 0, 0}});
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(4, 64, 64, 0), encode, 0.5, 0, &owners), 2);
  // Blend only: with owners {0, 1, 0, 1} direct-send's tiles put two positions' blending on
  // each rank.
  const CommCosts blend = only({{CostOp::Blend, 0, 1, 0}});
  const std::vector<int> alternate = {0, 1, 0, 1};
  const double one = predictSeconds(directSendSchedule(4, 64, 64), blend, 1.0, 0);
  const double two = predictSeconds(directSendSchedule(4, 64, 64), blend, 1.0, 0, &alternate);
  EXPECT_GT(two, one);
}

TEST(CostModel, ReceivedBytesAreTheSparseFrames) {
  // Two ranks, reduce, every pixel active: one 16-byte-a-pixel image in one run plus the header.
  const CommCosts bytes = only({{CostOp::Recv, 0, 1, 0}});
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bytes, 1.0, 0), 1600 + 8 + 32);
  // Nothing active: the header and one (inactive) run a row.
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), bytes, 0.0, 0), 32 + 80);
  // The sender's side is the same bytes.
  const CommCosts sent = only({{CostOp::Send, 0, 1, 0}});
  EXPECT_DOUBLE_EQ(predictSeconds(reduceSchedule(2, 10, 10, 0), sent, 1.0, 0), 1640);
}

// Binary-swap at P = 2 on a 10x10 image, every pixel active, no layout: each rank encodes the
// half it sends (50 pixels, 50 active: 1 s a pixel, 10 s an active one), clears a buffer over
// the half it keeps (50 pixels at 1000 s) and copies its kept half into it (50 at 100 s); in the
// gather rank 0 copies its half into the output (50 at 100 s) while rank 1 encodes its half.
TEST(CostModel, EncodesClearsAndCopiesByHand) {
  const CommCosts c =
      only({{CostOp::Encode, 0, 1, 10}, {CostOp::Copy, 0, 100, 0}, {CostOp::Clear, 0, 1000, 0}});
  const std::vector<double> t = predictRankSeconds(binarySwapSchedule(2, 10, 10), c, 1.0, 0);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[0], 550 + 50000 + 5000 + 5000);
  EXPECT_DOUBLE_EQ(t[1], 550 + 50000 + 5000 + 550);
  // Nothing active: the encodes read their 50 pixels and write none; clears and copies stay.
  const std::vector<double> none = predictRankSeconds(binarySwapSchedule(2, 10, 10), c, 0.0, 0);
  EXPECT_DOUBLE_EQ(none[0], 50 + 50000 + 5000 + 5000);
  EXPECT_DOUBLE_EQ(none[1], 50 + 50000 + 5000 + 50);
  // Reduce onto position 0: the root clears its buffer (100 pixels) and copies its image into
  // it, then receives, and copies the result into the output (the gather: nothing crosses);
  // position 1 encodes its whole image.
  const std::vector<double> r = predictRankSeconds(reduceSchedule(2, 10, 10, 0), c, 1.0, 0);
  EXPECT_DOUBLE_EQ(r[0], 100000 + 10000 + 10000);
  EXPECT_DOUBLE_EQ(r[1], 100 + 1000);
}

// The partials' rectangles and active pixels, worked by hand: binary-swap at P = 2 on a 10x10
// image (piece 0 = rows 0-4 to position 0, piece 1 = rows 5-9 to position 1). Position 0 covers
// rows 0-4 only, every pixel active (50); position 1 the whole image at density 1/2 (50).
// A second a message received, an active pixel encoded, a pixel copied, half one cleared.
TEST(CostModel, LayoutFollowsTheExecutorsExtents) {
  const CommCosts c = only({{CostOp::Recv, 1, 0, 0},
                            {CostOp::Encode, 0, 0, 1},
                            {CostOp::Copy, 0, 1, 0},
                            {CostOp::Clear, 0, 0.5, 0}});
  PartialsLayout layout{{{0, 0, 10, 5}, {0, 0, 10, 10}}, {50, 50}};
  // Round 0. Position 0 sends nothing (rows 5-9 miss its rectangle); it receives one message
  // and clears and copies its rows 0-4: 1 + 25 + 50 = 76. Position 1 encodes rows 0-4 at
  // density 1/2 (25 active), then clears and copies rows 5-9: 25 + 25 + 50 = 100.
  // Gather: rank 0 copies its 50 pixels densely and receives one message (51); position 1
  // encodes its 25 active ones (rows 5-9 at density 1/2).
  std::vector<double> t =
      predictRankSeconds(binarySwapSchedule(2, 10, 10), c, 0.5, 0, nullptr, &layout);
  EXPECT_DOUBLE_EQ(t[0], 76 + 51);
  EXPECT_DOUBLE_EQ(t[1], 100 + 25);
  // Position 0 empty: it keeps nothing and receives rows 0-4 into a new buffer over them (25
  // cleared, nothing copied; with the message 26); position 1 as before. Gather as before.
  PartialsLayout empty{{{0, 0, 0, 0}, {0, 0, 10, 10}}, {0, 50}};
  t = predictRankSeconds(binarySwapSchedule(2, 10, 10), c, 0.25, 0, nullptr, &empty);
  EXPECT_DOUBLE_EQ(t[0], 26 + 51);
  EXPECT_DOUBLE_EQ(t[1], 100 + 25);
  // Without a layout every position covers the image at the mean density, here 0.2: each rank
  // encodes 10 of the other's 50 pixels, receives one message, clears and copies its half (86).
  // What rank 0 then holds is 1 - 0.8^2 = 36% active: rank 1 encodes 18 for the gather.
  t = predictRankSeconds(binarySwapSchedule(2, 10, 10), c, 0.2, 0);
  EXPECT_DOUBLE_EQ(t[0], 86 + 51);
  EXPECT_DOUBLE_EQ(t[1], 86 + 18);
}

TEST(CostModel, StartupOpCostsFollowTheFourMeasuredCosts) {
  CommCosts c;
  c.alpha = 1, c.secondsPerByte = 2, c.secondsPerPixel = 3, c.secondsPerPixelCopied = 4;
  startupOpCosts(c);
  EXPECT_DOUBLE_EQ(c.op[int(CostOp::Recv)].seconds(1, 10, 0), 1 + 20);
  EXPECT_DOUBLE_EQ(c.op[int(CostOp::Blend)].seconds(1, 10, 0), 30);
  EXPECT_DOUBLE_EQ(c.op[int(CostOp::Copy)].seconds(1, 10, 0), 40);
  EXPECT_DOUBLE_EQ(c.op[int(CostOp::Encode)].seconds(1, 10, 10), 20 + 20);
  EXPECT_EQ(c.calibratedFrames, 0);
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

// Forwards to another communicator; rank 2 sends its first `slow` probe messages 2 ms late.
class SlowPairOne final : public Communicator {
 public:
  SlowPairOne(Communicator& c, int slow) : c_(c), slow_(slow) {}
  int rank() const override { return c_.rank(); }
  int size() const override { return c_.size(); }
  void allreduceMax(double* v, int n) override { c_.allreduceMax(v, n); }
  void allreduceMin(double* v, int n) override { c_.allreduceMin(v, n); }
  void allreduceSum(double* v, int n) override { c_.allreduceSum(v, n); }
  Verdict firstFailure(const Verdict& mine) override { return c_.firstFailure(mine); }
  void send(int to, int tag, Bytes message) override {
    if (rank() == 2 && tag == kProbeTag && probes_++ < slow_)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    c_.send(to, tag, std::move(message));
  }
  Bytes recv(int from, int tag) override { return c_.recv(from, tag); }
  void flush() override { c_.flush(); }
  int probes() const { return probes_; }

 private:
  Communicator& c_;
  int slow_, probes_ = 0;
};

TEST(CostModel, APairTwiceAsSlowAsTheFastestMeasuresAgain) {
  // Pair 1 (ranks 2 and 3) is slowed through its whole first measurement: 2 warm-up and 50 small
  // round trips (at 2 ms each they outlast the 8 ms window), 2 and 20 large ones. Its second
  // measurement is not slowed, so the costs hold the link's time (thread ranks: microseconds),
  // not the 1 ms one-way of the first.
  constexpr int kFirst = 2 + 50 + 2 + 20;
  std::mutex m;
  std::vector<double> alpha;
  int probes = 0;
  runThreadRanks(4, [&](Communicator& comm) {
    SlowPairOne slow(comm, kFirst);
    CommCosts c = measureCosts(slow);
    std::lock_guard<std::mutex> lock(m);
    alpha.push_back(c.alpha);
    if (comm.rank() == 2) probes = slow.probes();
  });
  EXPECT_GT(probes, kFirst);  // it measured again
  ASSERT_EQ(alpha.size(), 4u);
  for (double a : alpha) {
    EXPECT_EQ(a, alpha[0]);  // bit-identical on every rank
    EXPECT_LT(a, 0.5e-3);    // not the slowed pair's 1 ms
  }
}

// Costs of a message received (fixed), a byte received and a pixel blended.
CommCosts wire(double perMessage, double perByte, double perPixel) {
  return only({{CostOp::Recv, perMessage, perByte, 0}, {CostOp::Blend, 0, perPixel, 0}});
}

TEST(CostModel, ChoosesByRegime) {
  // Latency-bound, many ranks, tiny image: the tree's log2 P messages win.
  EXPECT_EQ(chooseCompositor(64, 32, 32, 0.5, wire(1e-3, 1e-12, 1e-12), 0).name, "tree");
  // Bandwidth-bound, big image: a scheme that splits the image, never whole-image tree/reduce.
  std::string big = chooseCompositor(64, 1024, 1024, 0.5, wire(1e-9, 1e-9, 1e-12), 0).name;
  EXPECT_TRUE(big == "direct-send" || big == "binary-swap" || big == "radix-k") << big;
  // One rank: nothing to do, every prediction is 0 and the first listed wins the tie.
  CompositorChoice one = chooseCompositor(1, 64, 64, 0.5, wire(1e-6, 1e-9, 1e-9), 0);
  EXPECT_EQ(one.seconds, 0.0);
  EXPECT_EQ(one.name, scheduledAlgorithms()[0]);
}

// Auto's current choice stays while the least predicted is within keepWithin of it, and gives
// way to one predicted faster by more.
TEST(CostModel, TheCurrentChoiceStaysUnlessAnotherIsClearlyFaster) {
  const CommCosts c = wire(5e-6, 1e-9, 2e-9);
  const CompositorChoice free = chooseCompositor(12, 256, 128, 0.2, c, 3);
  double runnerUp = INFINITY;
  std::string second;
  for (const std::string& n : scheduledAlgorithms()) {
    if (n == free.name) continue;
    const double t = predictSeconds(scheduleByName(n, 12, 256, 128, 3), c, 0.2, 3);
    if (t < runnerUp) runnerUp = t, second = n;
  }
  ASSERT_GT(runnerUp, free.seconds);
  const double gain = 1 - free.seconds / runnerUp;  // what switching to the best would save
  EXPECT_EQ(chooseCompositor(12, 256, 128, 0.2, c, 3, nullptr, nullptr, second, gain + 1e-3).name,
            second);
  EXPECT_EQ(chooseCompositor(12, 256, 128, 0.2, c, 3, nullptr, nullptr, second, gain - 1e-3).name,
            free.name);
  EXPECT_EQ(chooseCompositor(12, 256, 128, 0.2, c, 3, nullptr, nullptr, "none", 0.5).name,
            free.name);
}

TEST(CostModel, ReasonNamesTheChoiceAndEveryAlternative) {
  CompositorChoice c = chooseCompositor(12, 256, 128, 0.2, wire(5e-6, 1e-9, 2e-9), 3);
  EXPECT_EQ(c.reason.rfind(c.name + ": predicted ", 0), 0u) << c.reason;
  for (const std::string& n : scheduledAlgorithms())
    EXPECT_NE(c.reason.find(n), std::string::npos) << n << " missing from " << c.reason;
  std::printf("%s\n", c.reason.c_str());
}

}  // namespace
}  // namespace br
