// One frame top to bottom: read (once), render, composite, with the stage timers of docs/design.md
// §7. Start reading the code here.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "baseline/Baseline.h"
#include "composite/Compositor.h"
#include "core/Camera.h"
#include "core/Communicator.h"
#include "core/Decomposition.h"
#include "core/Image.h"
#include "core/TransferFunction.h"
#include "read/VolumeSource.h"
#include "render/Brick.h"
#include "render/MacrocellGrid.h"
#include "render/RenderSettings.h"

namespace br {

struct SceneOptions {
  std::string input;
  OpenOptions open;
  TransferFunctionSpec transfer;
  int bricksPerRank = 0;  // 0: defaultBricksPerRank(ranks)
  // How bricks are dealt to ranks: spread (every rank's bricks all over the volume, so each
  // rank has work at every depth and all over the screen) or contiguous (one subtree each).
  BrickAssignment assignment = BrickAssignment::Spread;
  bool opacityExchange = true;  // Scene::opacityExchange
  int ghost = 1;
  Vec3 axisScales{1, 1, 1};        // View3D axis3DScales: scale world x, y, z
  IoMode io = IoMode::Collective;  // --io: how ranks share the file
  bool showProgress = true;        // the read's progress line on rank 0's terminal (not under -q)
  bool memoryCheck = true;         // --memory-check: refuse bricks larger than the memory left
  bool quiet = false;              // -q: no notes on stderr
};

// --bricks-per-rank's default: 1 for one process, 4 per rank otherwise (docs/perf.md, "Strong
// scaling at P = 2").
int defaultBricksPerRank(int ranks);

// What lives across frames: this rank's bricks, their macrocells and the classification inputs.
struct Scene {
  std::string input;
  VolumeInfo info;  // world coordinates with the axis scales applied
  Decomposition decomposition;
  std::vector<Brick> bricks;  // this rank's bricks (all of them in one process)
  std::vector<MacrocellGrid> cells;
  TransferFunction transfer;
  double lo = 0, hi = 1;  // value range mapped onto the transfer function
  bool hasValues = true;  // false when every value is NaN: nothing to draw
  // Distributed early termination (OpacityExchange.h): rear bricks wait for the opacity of the
  // bricks in front and skip what those hide. Off: every rank renders its bricks at once.
  bool opacityExchange = true;
  double readSeconds = 0;  // opening + reading, the slowest rank's (read_s)
  double readBytes = 0;    // this rank's bytes of values read (its bricks + ghosts)
  double readBytesMax = 0, readBytesTotal = 0;  // over ranks (loadScene with options)
  double readPeakRssMax = 0;                    // peak RSS right after the read, the largest rank's
  std::string format;                           // the reader's formatName()
  IoMethod io = IoMethod::PerRank;              // how the read ran (the stats' io)
  int rank = 0, ranks = 1;
};

// Opens o.input and reads this rank's bricks (+ ghosts) from it.
Scene loadScene(const SceneOptions& o, Communicator& comm);
// The same from a source already open (tests hand in volumes made in memory).
Scene loadScene(VolumeSource& src, const SceneOptions& o, Communicator& comm);

// One frame's stages (docs/design.md §7). Distributed, each stage is the mean over ranks of the
// rank's time in it, so that the stages of a frame add up to at most its time (the slowest
// rank's) and `other` is the rest; the spread over ranks is in the min/max fields.
struct StageTimes {
  double metadata = 0, overhead = 0, render = 0, wait = 0, composite = 0, other = 0, total = 0;
  double renderMin = 0, renderMax = 0;    // over ranks
  double samplesMin = 0, samplesMax = 0;  // this frame's samples per rank, over ranks
  double waitMax = 0, compositeMax = 0;   // over ranks
  // CPU seconds of the rank's process in `composite` less the seconds it spun waiting
  // (Communicator::spunSeconds): its compositing work, without the waits and without the time
  // the rank was descheduled; the largest over ranks.
  double compositeCpu = 0;
};

struct Frame {
  Image image;                          // premultiplied; the background is applied at delivery
  std::vector<PartialImage> partials;   // one per brick, kept to reuse their buffers
  std::vector<PartialImage> fragments;  // this rank's runs of several bricks, composited locally
  CompositeReport report;               // what the compositor did
  OpCounts localOps;  // this rank's compositing work before the compositor (the cost model's)
  double bytesSent = 0, bytesSentMax = 0, bytesSentTotal = 0;  // compositing traffic
  StageTimes times;
  uint64_t samples = 0;
};

// Renders one frame of the scene from `view` in one process. Pass the same Frame back each time
// so buffers are reused between frames.
void renderFrame(Scene& scene, const View3D& view, int width, int height,
                 const RenderSettings& settings, Frame& frame);
// Collective: the same over every rank of comm; the image lands on rank 0 and the times are the
// maximum over ranks per stage. `compositor` may be null when comm has one rank.
void renderFrame(Scene& scene, Communicator& comm, Compositor* compositor, const View3D& view,
                 int width, int height, const RenderSettings& settings, Frame& frame);
// Collective: the same frame by a baseline renderer (docs/design.md §8), with the same stages
// and figures (BaselineFrame.cpp).
void renderFrame(Scene& scene, Communicator& comm, BaselineRenderer& baseline, const View3D& view,
                 int width, int height, const RenderSettings& settings, Frame& frame);
// Collective when comm has several ranks: this rank's stage times (frame.times, with the
// render and sample spread already set), `samples` and frame.bytesSent into the frame's
// reported figures: per stage the mean over ranks, the frame the slowest rank's, `other` the rest.
void summarizeFrame(Communicator& comm, double samples, Frame& frame);

}  // namespace br
