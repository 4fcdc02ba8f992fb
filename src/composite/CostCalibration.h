// The cost model's unit costs calibrated on the frames' own operations: the executor, the
// active-pixel scan and the rank's local blending time every operation into a CostLedger, and
// after each frame every rank's samples of the last frames fit, per kind of operation, the
// linear cost the model charges it (CostModel.h: fixed a call + perN a unit + perM a unit).
#pragma once
#include <deque>
#include <vector>

#include "composite/CostLedger.h"
#include "composite/CostModel.h"
#include "core/Communicator.h"

namespace br {

// The non-negative least-squares fit of seconds = fixed + perN n + perM m to `samples` of one
// kind, over the terms `terms` allows (bit 0 fixed, bit 1 perN, bit 2 perM), from their normal
// equations. Of the subsets of terms whose fit is non-negative, the least squared residual wins;
// within 1e-9 of it, one that has perN (costs that scale with the work extrapolate to other
// sizes, where a fixed cost would not). false when no sample had a positive n or seconds.
struct NormalEquations {
  double a[3][3] = {}, b[3] = {}, yy = 0, count = 0;  // x = (1, n / 1e6, m / 1e6)
  void add(const OpSample& s);
};
bool fitOpCost(const NormalEquations& e, int terms, OpCost& out);

// Which terms each kind is fitted with: encode (fixed, region pixels, active pixels), scan
// (pixels only: one call a frame cannot tell a fixed cost from a per-pixel one), the others
// (fixed, n).
int opCostTerms(CostOp k);

// A rank's calibration. Owned by one compositor on one rank; update() is collective.
class CostCalibration {
 public:
  explicit CostCalibration(int windowFrames = 8) : window_(windowFrames) {}
  CostLedger& ledger() { return ledger_; }
  // Collective: adds this frame's ledger to the window of the last windowFrames frames, drops
  // this rank's outliers (a sample whose seconds exceed its own fit by more than 4 median
  // absolute residuals plus 2 us: an operation descheduled or faulting in pages, which a rank
  // with a core of its own would not see), pools the rest of every rank's samples (one
  // allreduceSum of their normal equations), fits each kind (fitOpCost) and takes rank 0's
  // result on every rank (an allreduceMax where the others offer -1), so that every rank
  // predicts, and auto chooses, from the same bits. A kind no rank ran keeps its costs. Clears
  // the ledger.
  void update(Communicator& comm, CommCosts& costs);

 private:
  int window_;
  CostLedger ledger_;
  std::deque<std::vector<OpSample>> frames_;
};

}  // namespace br
