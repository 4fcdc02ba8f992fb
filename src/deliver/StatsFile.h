// The --stats JSON file of docs/design.md §7.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/Vec.h"

namespace br {

struct RunStats {
  std::string input, type, renderer = "brickray", compositor = "local", simd;
  std::string compositorReason;  // why auto chose the compositor (empty otherwise)
  Vec3i dims;
  int width = 0, height = 0, ranks = 1, frames = 1;
  // What ran, not what was asked: the threads that joined each rank's arena (the fewest of any
  // rank) and the bricks of the decomposition (split further than --bricks-per-rank asked
  // where a brick would not fit 32-bit offsets).
  int threadsPerRank = 1, bricks = 1, bricksPerRank = 1;
  double firstFrame = 0, meanFrame = 0, medianFrame = 0, fps = 0;
  double samplesPerFrame = 0, samplesPerSecond = 0, readSeconds = 0;
  std::string io = "per-rank";  // how the read ran: collective, independent or per-rank
  double readBytesMax = 0, readBytesTotal = 0, readPeakRssMax = 0;
  // Means over frames of each stage's mean over ranks (they add up to at most the frame).
  double metadata = 0, overhead = 0, render = 0, wait = 0, composite = 0, other = 0;
  // Means over frames of the spread over ranks: render seconds, samples, wait and composite.
  double renderMin = 0, renderMax = 0, samplesPerRankMin = 0, samplesPerRankMax = 0;
  double waitMax = 0, compositeMax = 0;
  double compositeCpuMax = 0;  // CPU seconds of the busiest rank's compositing (no waits)
  // Its median over frames: the first frames after the first still fault in the pages of
  // buffers that grow to their largest extent (19-36 ms against 5-8 ms later at P = 2).
  double compositeCpuMaxMedian = 0;
  // The cost model's prediction of that work (the busiest rank's), the median over frames.
  double compositePredictedMedian = 0;
  // The cost model (CostModel.h) with the costs measured at start-up, and its prediction of the
  // compositing of the compositor that ran (mean over frames); all 0 with one rank.
  double costAlpha = 0, costBytesPerSecond = 0, costSecondsPerPixel = 0, compositePredicted = 0;
  double costSecondsPerPixelCopied = 0;  // mu
  double compositeBytesSentMax = 0, compositeBytesSentTotal = 0;
  double peakRssMax = 0, peakRssSum = 0;
  std::vector<double> frameSeconds;  // every timed frame, for whoever wants the distribution
  // Per timed frame with several ranks: the busiest rank's compositing work (compositeCpuMax's
  // terms) and the compositor that ran it (auto's choice of that frame). Frame i of two bench
  // runs of one configuration is the same view, so these pair a run of auto with the others'.
  std::vector<double> compositeCpuFrames;
  std::vector<std::string> compositorFrames;
  // The cost model's calibration after the last frame, for `brickray simulate --calibration`:
  // per kind of operation (costOpNames) fixed, per n, per m seconds; the last frame's layout
  // (per position its rank, rectangle x0 y0 x1 y1 and active pixels) and per rank the counts
  // (calls, n, m per kind) of its work before the compositor. Empty with one rank.
  std::vector<std::string> costOpNames;
  std::vector<double> costOps;
  std::vector<int> layoutOwners, layoutRects;
  std::vector<double> layoutActive, localOps;
};

// Throws OutputError when the stats file could not be written (a folder, a missing folder, a
// file brickray did not write without `force`): checked before rendering so nothing is written
// when the run would fail at the end.
void checkStatsPath(const std::string& path, bool force);
// Writes the stats file; refuses to replace a file brickray did not write unless `force`.
void writeStats(const RunStats& s, const std::string& path, bool force);
// Peak resident set size of this process in bytes (getrusage).
double peakRssBytes();

}  // namespace br
