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
// gamma and mu are measured on width x height pixels (the frame's image: at least 64 x 64).
CommCosts measureCosts(Communicator& comm, int width = 1024, int height = 933);
// Each position's active pixels (all four channels not 0) in its partial image, counted on every
// kActiveRowStride-th row of it and scaled up (a frame's partials are smooth at that scale:
// counting every row took 0.6 ms at P = 2), the same bits on every rank: collective, an exact
// sum of integers. `mine` are this rank's images in order of its positions in `owners`.
constexpr int kActiveRowStride = 4;
std::vector<double> activePixels(Communicator& comm, const std::vector<const PartialImage*>& mine,
                                 const std::vector<int>& owners);

// Where the partial images lie: per position its rectangle (the executor's extent is its part
// on the image) and its active pixels (activePixels).
struct PartialsLayout {
  std::vector<Rect> rects;
  std::vector<double> active;
};

// Collective: rects as given (by position) and active from activePixels.
PartialsLayout measureLayout(Communicator& comm, const std::vector<const PartialImage*>& mine,
                             const std::vector<int>& owners, const std::vector<Rect>& rects);
// The mean over positions of the fraction of the width x height image that is active.
double activeFraction(const PartialsLayout& layout, int width, int height);
// The pixels activePixels reads on the rank that reads the most (its rows of its rectangles).
double scannedPixels(const PartialsLayout& layout, const std::vector<int>& owners);

// The bytes of a sparse frame of `region` carrying activePixels (SparseImage.h): one run when
// every pixel is active, one a row otherwise.
double sparseFrameBytes(const Rect& region, double activePixels);

// Predicted seconds of `s`, replaying the executor's work (ScheduleRunner.cpp) on counts:
//
//   T = sum over rounds of max over ranks of the sum over the rank's positions p of
//         alpha * max(m_in, m_out) + max(b_in, b_out) / beta + n_in / gamma + mu * n_copied
//     + the same terms for rank 0 receiving every other owned region in the final gather,
//
// where m counts messages, n_in the active pixels received (blended), b the bytes
// (sparseFrameBytes), and n_copied the active pixels p encodes into its frames, plus, where
// the executor rewrites p's buffer, the kept part of its extent copied densely and half a pixel
// for each pixel of the new buffer it clears; in the gather the larger of rank 0's dense copy of
// its own regions and the slowest sender's encoding. Every position's extent follows the
// executor's: the part of its rectangle on the image, then what it keeps plus what reaches it;
// a transfer carries the region clipped to the sender's extent (none when that is empty) at the
// sender's density (active pixels over its extent); after a round a position's density over its
// new extent combines what it kept and received as independent layers, 1 - prod(1 - d_i c_i)
// (c_i the share of the extent each covers). Without `layout` every position's rectangle is the
// whole image, active over a fraction f of it, so data composited from g partials has density
// 1 - (1 - f)^g. With `owners` (fragments: owners[p] is the rank holding position p) a transfer
// between two positions of one rank sends no message.
double predictSeconds(const Schedule& s, const CommCosts& c, double activeFraction,
                      int rank0Position, const std::vector<int>* owners = nullptr,
                      const PartialsLayout* layout = nullptr);

// Predicted seconds of compositing work outside the schedule on one rank: blending pixels in
// shared memory (a rank's bricks into its fragments; gamma), clearing pixels (a fragment's image,
// rank 0's output: half a copy a pixel, it only writes) and scanning them (activePixels reads
// its rows: half a copy a pixel, it only reads).
double predictLocalSeconds(const CommCosts& c, double pixelsBlended, double pixelsCleared,
                           double pixelsScanned);

struct CompositorChoice {
  std::string name;
  std::string reason;  // "binary-swap: predicted 3.1 ms vs direct-send 4.0 ms, ... (inputs)"
  double seconds = 0;
};

// The scheduled algorithm (scheduledAlgorithms()) with the least predicted time; ties go to the
// first listed. A pure function: identical inputs on every rank give an identical choice.
CompositorChoice chooseCompositor(int ranks, int width, int height, double activeFraction,
                                  const CommCosts& c, int rank0Position,
                                  const std::vector<int>* owners = nullptr,
                                  const PartialsLayout* layout = nullptr);

}  // namespace br
