// The cost model the auto compositor minimises: predicted seconds of a schedule from the
// measured latency, bandwidth and blending speed, the rank count, image size and active pixels.
#pragma once
#include <string>
#include <vector>

#include "composite/CostLedger.h"
#include "composite/Schedule.h"
#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

// The CPU seconds of one kind of the executor's operations (CostLedger.h names their counts):
// fixed a call, perN a unit of its n (pixels or bytes), perM a unit of its m.
struct OpCost {
  double fixed = 0, perN = 0, perM = 0;
  double seconds(double calls, double n, double m) const {
    return fixed * calls + perN * n + perM * m;
  }
};

struct CommCosts {
  double alpha = 0;            // seconds per message (latency)
  double secondsPerByte = 0;   // 1 / beta, beta the bandwidth in bytes/s
  double secondsPerPixel = 0;  // 1 / gamma, gamma the `over` speed in pixels/s
  // mu: one pixel through memory off the wire (encoded into a frame, copied into the next
  // round's buffer or into the output); on a 1024x933 image these copies outweigh the wire.
  double secondsPerPixelCopied = 0;
  // The model's unit costs, per kind of operation (CostOp): start-up values from the four
  // above (startupOpCosts), then calibrated on the frames' own operations (CostCalibration).
  OpCost op[kCostOps];
  int calibratedFrames = 0;  // frames the op costs were fitted on (0: start-up values)
};

// The op costs that alpha, beta, gamma and mu alone imply (before any frame ran): an encode
// reads its region (mu a pixel) and writes its active pixels, a blend costs gamma an active
// pixel, a copy mu a pixel, a clear or a scan half of it, the receiver takes bytes at beta.
void startupOpCosts(CommCosts& c);

// Collective: alpha, beta and gamma measured on this communicator (CostMeasure.cpp), the same
// bits on every rank.
// gamma and mu are measured on width x height pixels (the frame's image: at least 64 x 64).
CommCosts measureCosts(Communicator& comm, int width = 1024, int height = 933);
// Each position's active pixels (all four channels not 0) in its partial image, counted on every
// kActiveRowStride-th row of it and scaled up (a frame's partials are smooth at that scale:
// counting every row took 0.6 ms at P = 2), the same bits on every rank: collective, an exact
// sum of integers. `mine` are this rank's images in order of its positions in `owners`.
constexpr int kActiveRowStride = 4;
// With `ledger`, the scan is timed into it (CostOp::Scan).
std::vector<double> activePixels(Communicator& comm, const std::vector<const PartialImage*>& mine,
                                 const std::vector<int>& owners, CostLedger* ledger = nullptr);

// Where the partial images lie: per position its rectangle (the executor's extent is its part
// on the image) and its active pixels (activePixels).
struct PartialsLayout {
  std::vector<Rect> rects;
  std::vector<double> active;
};

// Collective: rects as given (by position) and active from activePixels.
PartialsLayout measureLayout(Communicator& comm, const std::vector<const PartialImage*>& mine,
                             const std::vector<int>& owners, const std::vector<Rect>& rects,
                             CostLedger* ledger = nullptr);
// The mean over positions of the fraction of the width x height image that is active.
double activeFraction(const PartialsLayout& layout, int width, int height);
// The pixels activePixels reads on `rank` (its rows of its rectangles), or with rank -1 on the
// rank that reads the most.
double scannedPixels(const PartialsLayout& layout, const std::vector<int>& owners, int rank = -1);

// The bytes of a sparse frame of `region` carrying activePixels (SparseImage.h): one run when
// every pixel is active, one a row otherwise.
double sparseFrameBytes(const Rect& region, double activePixels);

// The operations a schedule makes each rank do, replayed on counts as the executor
// (ScheduleRunner.cpp) runs them: per rank and kind of operation its calls, n and m (the units
// of CostLedger.h). For every transfer whose region meets the sender's extent: the sender
// encodes it (n its pixels, m its active ones) and, between two ranks, sends its bytes
// (sparseFrameBytes), the receiver receives them and blends its active pixels; for every
// position the executor rewrites: a clear of the new extent and a dense copy of the kept part;
// in the gather rank 0 copies its own regions densely and receives and blends the others,
// which their holders encode and send. Every position's extent follows the executor's: the part
// of its rectangle on the image, then what it keeps plus what reaches it; a transfer carries
// the region clipped to the sender's extent at the sender's density (active pixels over its
// extent); after a round a position's density over its new extent combines what it kept and
// received as independent layers, 1 - prod(1 - d_i c_i) (c_i the share of the extent each
// covers). Without `layout` every position's rectangle is the whole image, active over a
// fraction f of it. With `owners` (owners[p] is the rank holding position p) a transfer between
// two positions of one rank is encoded and blended but sends no message.
struct OpCounts {
  double calls[kCostOps] = {}, n[kCostOps] = {}, m[kCostOps] = {};
  void add(CostOp k, double units, double m2 = 0) {
    calls[int(k)] += 1, n[int(k)] += units, m[int(k)] += m2;
  }
  void add(const OpCounts& o);
  double seconds(const CommCosts& c) const;
};
// One message of a replay, between ranks.
struct ReplayMessage {
  int from = 0, to = 0;
  double bytes = 0;
};
struct Replay {
  // [round][rank]: the schedule's rounds, then the gather.
  std::vector<std::vector<OpCounts>> rounds;
  std::vector<std::vector<ReplayMessage>> messages;  // [round]: the messages between ranks
  int ranks = 0;
};
Replay replaySchedule(const Schedule& s, double activeFraction, int rank0Position,
                      const std::vector<int>* owners = nullptr,
                      const PartialsLayout* layout = nullptr);

// Predicted CPU seconds of each rank's compositing work in `s` (the replay's operations at c's
// op costs), by rank.
std::vector<double> predictRankSeconds(const Schedule& s, const CommCosts& c, double activeFraction,
                                       int rank0Position, const std::vector<int>* owners = nullptr,
                                       const PartialsLayout* layout = nullptr);
// The busiest rank's: the largest of predictRankSeconds.
double predictSeconds(const Schedule& s, const CommCosts& c, double activeFraction,
                      int rank0Position, const std::vector<int>* owners = nullptr,
                      const PartialsLayout* layout = nullptr);

struct CompositorChoice {
  std::string name;
  std::string reason;  // "binary-swap: predicted 3.1 ms vs direct-send 4.0 ms, ... (inputs)"
  double seconds = 0;
};

// The scheduled algorithm (scheduledAlgorithms()) with the least predicted time; ties go to the
// first listed. With `current` (the one chosen last frame), that one stays unless the least is
// predicted faster by more than the fraction `keepWithin` of it: predictions calibrated on noisy
// frames flip between near-equal schedules, and each switch costs the new one's first frames.
// A pure function: identical inputs on every rank give an identical choice.
CompositorChoice chooseCompositor(int ranks, int width, int height, double activeFraction,
                                  const CommCosts& c, int rank0Position,
                                  const std::vector<int>* owners = nullptr,
                                  const PartialsLayout* layout = nullptr,
                                  const std::string& current = {}, double keepWithin = 0);

}  // namespace br
