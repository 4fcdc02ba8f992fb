// The cost model's calibration on timed operations: the least-squares fit of each kind's cost
// against samples made from a known cost, with and without slow outliers, on every rank alike.
#include <gtest/gtest.h>

#include "composite/CostCalibration.h"

#include <mutex>
#include <vector>

#include "composite/ThreadRanks.h"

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

// Three ranks time encodes of a known cost, a third of them 5x slower (descheduled or faulting);
// the pooled fit ignores those, and every rank ends with the same bits. A kind no rank ran
// keeps the costs it had.
TEST(CostCalibration, DropsSlowOutliersAndAgreesOnEveryRank) {
  std::mutex m;
  std::vector<CommCosts> got;
  runThreadRanks(3, [&](Communicator& comm) {
    CostCalibration cal;
    CommCosts costs;
    costs.op[int(CostOp::Scan)] = {0, 7e-9, 0};
    for (int frame = 0; frame < 3; ++frame) {
      int i = comm.rank();
      for (double n : {2e4, 5e4, 1e5, 3e5, 6e5})
        for (double share : {0.2, 0.6}) {
          double t = 4e-6 + 2e-9 * n + 1e-9 * share * n;
          if (++i % 3 == 0) t *= 5;
          cal.ledger().add(CostOp::Encode, n, share * n, t);
        }
      cal.update(comm, costs);
    }
    std::lock_guard<std::mutex> lock(m);
    got.push_back(costs);
  });
  ASSERT_EQ(got.size(), 3u);
  for (const CommCosts& c : got) {
    const OpCost& e = c.op[int(CostOp::Encode)];
    EXPECT_NEAR(e.fixed, 4e-6, 1e-9);
    EXPECT_NEAR(e.perN, 2e-9, 1e-13);
    EXPECT_NEAR(e.perM, 1e-9, 1e-13);
    EXPECT_EQ(e.fixed, got[0].op[int(CostOp::Encode)].fixed);  // bit-identical
    EXPECT_EQ(e.perN, got[0].op[int(CostOp::Encode)].perN);
    EXPECT_EQ(c.op[int(CostOp::Scan)].perN, 7e-9);
    EXPECT_EQ(c.calibratedFrames, 3);
  }
}

}  // namespace
}  // namespace br
