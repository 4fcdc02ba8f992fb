// The cost model the auto compositor minimises: predicted seconds of a schedule from the
// measured latency, bandwidth and blending speed, the rank count, image size and active pixels.
#pragma once
#include <string>
#include <vector>

#include "composite/Schedule.h"
#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

struct CommCosts {
  double alpha = 0;            // seconds per message (latency)
  double secondsPerByte = 0;   // 1 / beta, beta the bandwidth in bytes/s
  double secondsPerPixel = 0;  // 1 / gamma, gamma the `over` speed in pixels/s
  // mu: one pixel through memory off the wire (encoded into a frame, copied into the next
  // round's buffer or into the output); on a 1024x933 image these copies outweigh the wire.
  double secondsPerPixelCopied = 0;
};

// Collective: alpha, beta and gamma measured on this communicator (CostMeasure.cpp), the same
// bits on every rank.
CommCosts measureCosts(Communicator& comm);
// Collective: the mean over ranks of the fraction of the width x height image that is active in
// the rank's partial image `mine` (exact: a sum of integers), the model's activeFraction.
double meanActiveFraction(Communicator& comm, const PartialImage& mine, int width, int height);
// The same over `positions` partial images in all, this rank's being `mine` (fragments).
double meanActiveFraction(Communicator& comm, const std::vector<const PartialImage*>& mine,
                          int positions, int width, int height);

// Predicted seconds of `s`, when every partial image is active over a fraction f of the image
// (assumed spread independently), and rank 0 sits at position rank0Position:
//
//   T = sum over rounds of max over positions p of
//         alpha * max(m_in, m_out) + max(b_in, b_out) / beta + n_in / gamma + mu * n_copied
//     + the same terms for rank 0 receiving every other owned region in the final gather,
//
// where m counts p's messages, n_in the active pixels it receives, b the bytes, 16 * active
// pixels + 40 (header and one run) per message, and n_copied the pixels it encodes into its
// frames plus those it keeps (copied into the round's new buffer); in the gather the larger of
// rank 0's copy of its own region and the slowest sender's encoding. A transfer of a region of A
// pixels from a sender whose data composites g partials carries A * d(g) active pixels, with d(g) =
// 1 - (1 - f)^g; g adds up along the schedule. Messages that the executor skips because the
// sender's bricks miss the region are not modelled (the model is blind to rects).
// With `owners` (fragments: owners[p] is the rank holding position p), a round costs each rank
// the sum over its positions, and a transfer between two positions of one rank sends no message.
double predictSeconds(const Schedule& s, const CommCosts& c, double activeFraction,
                      int rank0Position, const std::vector<int>* owners = nullptr);

// Predicted seconds of the compositing that precedes any schedule, on the slowest rank: each rank
// copies its partial over rects[rank] into the image it composites, and rank 0 first clears the
// width x height output (half a copy a pixel: it only writes).
double predictLocalSeconds(const std::vector<Rect>& rects, int width, int height,
                           const CommCosts& c);

struct CompositorChoice {
  std::string name;
  std::string reason;  // "binary-swap: predicted 3.1 ms vs direct-send 4.0 ms, ... (inputs)"
  double seconds = 0;
};

// The scheduled algorithm (scheduledAlgorithms()) with the least predicted time; ties go to the
// first listed. A pure function: identical inputs on every rank give an identical choice.
CompositorChoice chooseCompositor(int ranks, int width, int height, double activeFraction,
                                  const CommCosts& c, int rank0Position,
                                  const std::vector<int>* owners = nullptr);

}  // namespace br
