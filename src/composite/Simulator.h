// Replays a compositing schedule (the same Schedule the executor runs) over a network model:
// per round every position's messages, bytes and blended pixels, the load of every shared link,
// and the round's time; then the final gather on rank 0. No images, no communicator.
#pragma once
#include <string>
#include <vector>

#include "composite/CostModel.h"
#include "composite/Network.h"
#include "composite/Schedule.h"

namespace br {

struct SimulatedRound {
  std::string label;        // "0", "1", ... or "gather"
  int64_t messages = 0;     // in the whole round
  double bytes = 0;         // on the wire, summed over messages
  double maxRankBytes = 0;  // the most one position sends or receives
  double wireSeconds = 0;   // the slowest position's bytes over its own bandwidth
  double linkSeconds = 0;   // the busiest shared link's load over its capacity
  std::string busiestLink;  // its name; "" when no shared link carries anything
  double stretch = 1;       // seconds over the round's time without the link term (>= 1)
  double blendSeconds = 0;  // the most gamma * pixels one position blends
  double copySeconds = 0;   // the most mu * pixels one position encodes, keeps or copies
  double seconds = 0;       // the round's time (see simulateSchedule)
};

struct Simulation {
  std::vector<SimulatedRound> rounds;  // the schedule's rounds, then the gather
  double seconds = 0, bytes = 0;
  int64_t messages = 0;
};

// Rank r sits at position r (and on node r); every partial image is active over a fraction f
// of the image, independently, so data that composites g partials is active over
// d(g) = 1 - (1 - f)^g of its region (g adds up along the schedule, as in CostModel.h).
// A transfer of region R carries A = |R| d(g) active pixels in a sparse frame of
// 32 + 8 runs + 16 A bytes, with one run when d = 1 and one a row of R otherwise.
// A round takes max over positions p of
//   alpha * max(m_in, m_out) + hopLatency * (most hops of p's messages)
//     + max(b_in / beta, b_out / beta, the longest load/capacity of a link p's messages cross)
//     + gamma * (pixels p receives) + mu * (pixels p encodes into its frames or keeps),
// where the link term is the contention: a link shared by several messages delivers its whole
// load no sooner than load / capacity. The gather is one more round: every owner but rank 0
// sends its owned region to rank 0, whose mu term is the larger of its copy of its own region
// and the slowest sender's encoding. Where the model has a mu, a first round "local" is each
// rank's copy of its partial into the image it composites and rank 0's clearing of the output:
// mu * (1/2 + f) * width * height (the partial's pixels estimated as the active ones).
Simulation simulateSchedule(const Schedule& s, const NetworkModel& m, double activeFraction);

// What a local run calibrated (its stats' cost_ops and cost_layout): the cost model's unit
// costs, and the layout of its frame of median predicted compositing (positions' ranks,
// rectangles, active pixels) with each rank's work before the compositor.
struct Calibration {
  CommCosts costs;
  std::vector<int> owners;      // empty: one position a rank, every rectangle the whole image
  PartialsLayout layout;        // with owners
  std::vector<OpCounts> local;  // by rank (may be empty)
};

// The calibrated simulation: the cost model's own replay (replaySchedule, CostModel.h) of `s`
// at c's unit costs, the work of each rank in each round as the model charges it, plus where
// it waits on the network: alpha * max(m_in, m_out) + hopLatency * (most hops), and where a
// shared link its messages cross delivers their load later than the rank's own bandwidth
// would, that difference (contention). Ranks are nodes; without owners rank r is position r.
// A first round "local" is each rank's work before the compositor (cal.local) and its scan of
// its partials. A round's seconds are its slowest rank's; the total is the busiest rank's sum
// over the rounds, which is what the model predicts (composite_predicted_s) when the network
// adds nothing.
Simulation simulateCalibrated(const Schedule& s, const NetworkModel& m, const Calibration& cal,
                              double activeFraction, int rank0Position);

}  // namespace br
