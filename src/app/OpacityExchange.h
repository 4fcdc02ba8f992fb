// Early ray termination across ranks (design.md §4): each rank renders its bricks front to back,
// band by band, and tells the ranks holding bricks behind them how opaque each band came out,
// so that a rear brick skips the tiles its front bricks already made opaque and stops the
// others as soon as the whole ray (front and rear) is opaque, as one process would.
#pragma once
#include <cstdint>
#include <vector>

#include "core/Camera.h"
#include "core/Communicator.h"
#include "core/Decomposition.h"
#include "core/Image.h"
#include "render/Brick.h"
#include "render/MacrocellGrid.h"
#include "render/Raycaster.h"

namespace br {

// The point-to-point tag of opacity messages (beside the compositing tags of ScheduleRunner.h).
constexpr int kOpacityTag = 0x5F02;
constexpr int kOpacityBand = 32;  // rows per band: the unit of work and of messages

// Who waits for whom, the same on every rank (a pure function of the bricks' order and screen
// rectangles). front[b] are the bricks before b in visibility order whose rectangle covers at
// least a tenth of b's: the ones that can hide much of it. Bricks merely beside b (their
// rectangles overlap in a thin strip) are left out, so neighbours at one depth render side by
// side instead of one waiting for the other; leaving a front brick out only skips less.
struct OcclusionGraph {
  std::vector<int> order;               // bricks front to back
  std::vector<Rect> rects;              // per brick: its partial image's rectangle
  std::vector<std::vector<int>> front;  // per brick
  std::vector<int> level;               // per brick: 0 without front bricks, else 1 + their max
};
OcclusionGraph occlusionGraph(const std::vector<int>& order, const std::vector<Rect>& rects);

// The termination threshold for a tile whose front bricks let through at most `maxFront` of
// the light (transmittance): the brick may stop once its own opacity reaches it, because then
// front and brick together are at least `ert` opaque at every pixel of the tile. Returns 0 when
// the tile needs no samples (maxFront <= 1 - ert), and ert when nothing is in front.
float tileThreshold(float ert, float maxFront);

// A band's transmittance (1 - alpha) on the wire, rounded up to 16 bits so the receiver never
// believes a pixel more opaque than it is. Layout (native byte order, one architecture per job):
//   u32 magic 'BROX' | u16 version | u16 reserved | i32 brick, band | i32 x0, y0, x1, y1 |
//   u64 payload length | payload: u16 per pixel of the region, row-major
Bytes encodeTransmittance(const PartialImage& src, int brick, int band, const Rect& region);
struct TransmittanceBand {
  int brick = -1, band = -1;
  Rect region;
  std::vector<uint16_t> t;  // 65535 = fully transparent
};
// Checks every field (InternalError on a bad frame).
TransmittanceBand decodeTransmittance(const Bytes& frame);

struct OrderedRenderInput {
  const std::vector<Brick>* bricks;  // this rank's
  const std::vector<MacrocellGrid>* cells;
  const Decomposition* decomposition;
  const VolumeInfo* info;
  const Camera* camera;
  const FrameSampling* sampling;
  const RenderSettings* settings;
};

struct OrderedRenderResult {
  MarchStats stats;
  double waitSeconds = 0;  // idle, waiting for other ranks' bands (load imbalance, not work)
};

// Collective over comm. Renders this rank's bricks into partials[brick id] (reset to each
// brick's rectangle), exchanging transmittance bands with the other ranks (rs.ert < 1). The
// picture differs from one process by at most 1 - ert per channel, the bound early
// termination already has between bricks (design.md §4). Each rank renders its bricks by
// level (the longest chain of front bricks before it, so that both ranks work on one depth
// at a time), then in g.order; within a brick, bands top to bottom. Cannot deadlock: sends
// never wait, and a band only waits for bands of bricks of a lower level, which their owners
// render before anything of this level. Every message sent in a frame is received in it.
OrderedRenderResult renderInVisibilityOrder(const OrderedRenderInput& in, const OcclusionGraph& g,
                                            Communicator& comm,
                                            std::vector<PartialImage>& partials);

}  // namespace br
