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

// Collective: the op costs fitted (as CostCalibration does) on a rehearsal at start-up: every
// rank composites a synthetic partial image shaped like a volume's footprint (the central 5/8
// of the image's width and height, 64% of it active) with every scheduled algorithm, once to
// map the buffers and once timed, all ranks at once as in a frame. The start-up costs from
// alpha, beta, gamma and mu alone (startupOpCosts), measured with the other ranks idle, put
// direct-send at 3.5 ms where it takes 13 ms at P = 3 on 2 cores, and auto ran it for its first
// frames. Keeps alpha, beta, gamma and mu as measured; c.calibratedFrames stays 0.
void rehearseOpCosts(Communicator& comm, int width, int height, CommCosts& c);

// Collective: a compositor's costs before its first frame: measureCosts, the op costs they imply
// (startupOpCosts), refined by the rehearsal (rehearseOpCosts).
CommCosts startupCosts(Communicator& comm, int width, int height);

// A rank's calibration. Owned by one compositor on one rank; update() is collective.
class CostCalibration {
 public:
  explicit CostCalibration(int windowFrames = 8, int warmupFrames = 3)
      : window_(windowFrames), warmup_(warmupFrames) {}
  CostLedger& ledger() { return ledger_; }
  // Collective: after the first warmupFrames frames (whose buffers still grow and fault in
  // their pages; they are not fitted), adds this frame's ledger to the window of the last
  // windowFrames frames, pools every rank's samples (one allreduceSum of their normal
  // equations), fits each kind by least squares (fitOpCost) and takes rank 0's result on every
  // rank (an allreduceMax where the others offer -1), so that every rank predicts, and auto
  // chooses, from the same bits. The fit is of the mean cost: the slow operations of a steady
  // frame (a copy the kernel made slow, an operation on a core another rank shares) are part
  // of what a frame costs here, and a fit of the fast ones only predicted 0.4-0.6 of the
  // measured work at P = 3, 4 (docs/perf.md). An operation during which a buffer grew
  // (OpSample::grew: its first page faults, paid once) is not fitted. A kind no rank ran keeps
  // its costs. Clears the ledger.
  void update(Communicator& comm, CommCosts& costs);

 private:
  int window_, warmup_;
  int seen_ = 0;  // frames update() was called for
  CostLedger ledger_;
  std::deque<std::vector<OpSample>> frames_;
};

}  // namespace br
