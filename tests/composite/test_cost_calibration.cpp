// The cost model's calibration on timed operations: the least-squares fit of each kind's cost
// against samples made from a known cost, with slow samples and warm-up frames, on every rank
// alike.
#include <gtest/gtest.h>

#include "composite/CostCalibration.h"

#include <mutex>
#include <vector>

#include "composite/ThreadRanks.h"
#include "core/Communicator.h"
#include "core/Image.h"

namespace br {
namespace {

NormalEquations of(const std::vector<OpSample>& samples) {
  NormalEquations e;
  for (const OpSample& s : samples) e.add(s);
  return e;
}

TEST(CostCalibration, FitRecoversAFixedAndAPerUnitCost) {
  std::vector<OpSample> s;
  for (double n : {1e4, 3e4, 1e5, 4e5, 1e6}) s.push_back({CostOp::Copy, n, 0, 2e-6 + 1e-9 * n});
  OpCost c;
  ASSERT_TRUE(fitOpCost(of(s), opCostTerms(CostOp::Copy), c));
  EXPECT_NEAR(c.fixed, 2e-6, 1e-12);
  EXPECT_NEAR(c.perN, 1e-9, 1e-15);
  EXPECT_EQ(c.perM, 0);  // copies have no second unit
}

TEST(CostCalibration, EncodeFitsRegionAndActivePixels) {
  std::vector<OpSample> s;
  for (double n : {1e4, 1e5, 1e6})
    for (double share : {0.1, 0.5, 1.0})
      s.push_back({CostOp::Encode, n, share * n, 5e-6 + 2e-9 * n + 1e-9 * share * n});
  OpCost c;
  ASSERT_TRUE(fitOpCost(of(s), opCostTerms(CostOp::Encode), c));
  EXPECT_NEAR(c.fixed, 5e-6, 1e-11);
  EXPECT_NEAR(c.perN, 2e-9, 1e-15);
  EXPECT_NEAR(c.perM, 1e-9, 1e-15);
}

// One size cannot tell a fixed cost from a per-unit one: the fit charges the units (so that a
// larger operation costs more), and it never returns a negative cost.
TEST(CostCalibration, FitPrefersPerUnitAndStaysNonNegative) {
  OpCost c;
  ASSERT_TRUE(fitOpCost(of({{CostOp::Blend, 1000, 0, 1e-6}, {CostOp::Blend, 1000, 0, 1e-6}}),
                        opCostTerms(CostOp::Blend), c));
  EXPECT_EQ(c.fixed, 0);
  EXPECT_NEAR(c.perN, 1e-9, 1e-18);
  // A line through negative seconds at n = 0: the fixed cost is clamped to none.
  std::vector<OpSample> s;
  for (double n : {1e5, 2e5, 4e5}) s.push_back({CostOp::Recv, n, 0, 1e-9 * n - 5e-6});
  ASSERT_TRUE(fitOpCost(of(s), opCostTerms(CostOp::Recv), c));
  EXPECT_EQ(c.fixed, 0);
  EXPECT_GT(c.perN, 0);
  EXPECT_FALSE(fitOpCost(NormalEquations{}, 3, c));  // no samples
}

// Three ranks time encodes of a known cost. The first three frames (warm-up: buffers growing,
// pages faulting) are 10x slower and are not fitted; in the later ones a third of the samples
// take 30 us more (a slow copy, a shared core), one in three of every size across the ranks, so
// the pooled least-squares fit is the mean cost: the fixed cost 10 us above the fast samples'
// 4 us, the per-unit costs exact. Every rank ends with the same bits; a kind no rank ran keeps
// the costs it had.
TEST(CostCalibration, FitsTheMeanCostAfterTheWarmUpAndAgreesOnEveryRank) {
  std::mutex m;
  std::vector<CommCosts> got;
  runThreadRanks(3, [&](Communicator& comm) {
    CostCalibration cal;
    CommCosts costs;
    costs.op[int(CostOp::Scan)] = {0, 7e-9, 0};
    for (int frame = 0; frame < 6; ++frame) {
      int i = comm.rank();
      for (double n : {2e4, 5e4, 1e5, 3e5, 6e5})
        for (double share : {0.2, 0.6}) {
          double t = 4e-6 + 2e-9 * n + 1e-9 * share * n;
          if (frame < 3)
            t *= 10;
          else if (++i % 3 == 0)
            t += 30e-6;
          cal.ledger().add(CostOp::Encode, n, share * n, t);
        }
      cal.update(comm, costs);
      if (frame < 3) {
        EXPECT_EQ(costs.calibratedFrames, 0);  // the start-up costs stay
      }
    }
    std::lock_guard<std::mutex> lock(m);
    got.push_back(costs);
  });
  ASSERT_EQ(got.size(), 3u);
  for (const CommCosts& c : got) {
    const OpCost& e = c.op[int(CostOp::Encode)];
    EXPECT_NEAR(e.fixed, 14e-6, 1e-9);
    EXPECT_NEAR(e.perN, 2e-9, 1e-13);
    EXPECT_NEAR(e.perM, 1e-9, 1e-13);
    EXPECT_EQ(e.fixed, got[0].op[int(CostOp::Encode)].fixed);  // bit-identical
    EXPECT_EQ(e.perN, got[0].op[int(CostOp::Encode)].perN);
    EXPECT_EQ(c.op[int(CostOp::Scan)].perN, 7e-9);
    EXPECT_EQ(c.calibratedFrames, 3);
  }
}

// An operation during which a buffer grew pays that buffer's first page faults, which no later
// frame pays: OpTimer marks it (growOnce, assignZeroed and resetWithinImage all count a growth)
// and the fit leaves it out, so one frame whose receive grew a 10 MB buffer does not raise the
// predictions of the next eight. Its time still counts where the frame's work is measured.
TEST(CostCalibration, AnOperationDuringWhichABufferGrewIsNotFitted) {
  CostLedger ledger;
  Bytes b;
  {
    OpTimer t(&ledger);
    growOnce(b, 1 << 20);  // grows: marked
    t.done(CostOp::Recv, 1 << 20);
  }
  {
    OpTimer t(&ledger);
    growOnce(b, 1 << 20);  // holds it already: not marked
    t.done(CostOp::Recv, 1 << 20);
  }
  std::vector<float> v;
  {
    OpTimer t(&ledger);
    assignZeroed(v, 1000);
    t.done(CostOp::Clear, 250);
  }
  ASSERT_EQ(ledger.samples.size(), 3u);
  EXPECT_TRUE(ledger.samples[0].grew);
  EXPECT_FALSE(ledger.samples[1].grew);
  EXPECT_TRUE(ledger.samples[2].grew);

  runThreadRanks(2, [&](Communicator& comm) {
    CostCalibration cal(8, 0);
    CommCosts costs;
    for (int frame = 0; frame < 4; ++frame) {
      for (double n : {1e4, 1e5, 1e6}) cal.ledger().add(CostOp::Copy, n, 0, 1e-9 * n);
      if (frame == 1) cal.ledger().add(CostOp::Copy, 1e6, 0, 5e-3, true);  // a grown buffer
      cal.update(comm, costs);
    }
    EXPECT_NEAR(costs.op[int(CostOp::Copy)].perN, 1e-9, 1e-15);
    EXPECT_NEAR(costs.op[int(CostOp::Copy)].fixed, 0, 1e-12);
  });
}

// The start-up rehearsal composites a synthetic frame on every rank and fits the op costs from
// it: the kinds it ran get costs, alpha, beta and gamma stay as measured, every rank ends with
// the same bits, and the costs still count as start-up ones (calibratedFrames 0).
TEST(CostCalibration, RehearsalFitsTheOpCostsAlikeOnEveryRank) {
  std::mutex m;
  std::vector<CommCosts> got;
  runThreadRanks(3, [&](Communicator& comm) {
    CommCosts costs;
    costs.alpha = 1e-6, costs.secondsPerByte = 1e-10, costs.secondsPerPixel = 2e-9;
    rehearseOpCosts(comm, 96, 80, costs);
    std::lock_guard<std::mutex> lock(m);
    got.push_back(costs);
  });
  ASSERT_EQ(got.size(), 3u);
  for (const CommCosts& c : got) {
    EXPECT_EQ(c.alpha, 1e-6);
    EXPECT_EQ(c.secondsPerByte, 1e-10);
    EXPECT_EQ(c.secondsPerPixel, 2e-9);
    EXPECT_EQ(c.calibratedFrames, 0);
    for (CostOp k : {CostOp::Encode, CostOp::Blend, CostOp::Copy}) {
      const OpCost& o = c.op[int(k)];
      EXPECT_GT(o.fixed + o.perN + o.perM, 0) << costOpName(k);
      EXPECT_EQ(o.perN, got[0].op[int(k)].perN) << costOpName(k);  // bit-identical
      EXPECT_EQ(o.fixed, got[0].op[int(k)].fixed) << costOpName(k);
    }
  }
}

}  // namespace
}  // namespace br
