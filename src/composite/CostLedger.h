// The executor's operations as they ran: per operation its kind, the counts the cost model
// charges it by (pixels, bytes) and its seconds, for calibrating the model's unit costs from
// the frames themselves (CostModel.h, CostCalibration.h).
#pragma once
#include <vector>

#include "core/Clock.h"
#include "core/HugePages.h"

namespace br {

// encode: n = the region's pixels (scanned twice), m = active pixels written;
// blend: n = active pixels blended, m = the frame's runs; copy, clear, scan: n = pixels;
// send: n = bytes handed to the communicator; recv: n = bytes taken from it (its wait excluded);
// local blend: n = pixels of a brick's partial blended into the rank's fragment.
enum class CostOp : int { Encode, Blend, Copy, Clear, Send, Recv, Scan, LocalBlend, Count };
constexpr int kCostOps = int(CostOp::Count);
// The kinds' names in the stats (cost_ops) and in `brickray simulate --calibration`.
inline const char* costOpName(CostOp k) {
  static const char* const names[kCostOps] = {"encode", "blend", "copy", "clear",
                                              "send",   "recv",  "scan", "local_blend"};
  return names[int(k)];
}

struct OpSample {
  CostOp op;
  double n = 0, m = 0, seconds = 0;
  bool grew = false;  // a buffer grew during it (buffersGrown): not fitted
};

// One rank's samples of one frame. Not shared between threads: the rank's compositing thread
// fills it.
struct CostLedger {
  std::vector<OpSample> samples;
  void clear() { samples.clear(); }
  void add(CostOp op, double n, double m, double seconds, bool grew = false) {
    samples.push_back({op, n, m, seconds, grew});
  }
};

// Times one operation into `ledger` (when not null) in the thread's CPU time, marked when a
// buffer grew on this thread meanwhile.
class OpTimer {
 public:
  explicit OpTimer(CostLedger* l) : ledger_(l), grown0_(buffersGrown()) {
    if (ledger_) t0_ = threadCpuSeconds();
  }
  void done(CostOp op, double n, double m = 0) {
    if (ledger_) ledger_->add(op, n, m, threadCpuSeconds() - t0_, buffersGrown() != grown0_);
  }

 private:
  CostLedger* ledger_;
  uint64_t grown0_;
  double t0_ = 0;
};

}  // namespace br
