// The render stage: classify once per frame, then ray-cast each brick into a PartialImage over
// the screen rectangle its owned box projects to. Knows nothing of MPI or of other bricks.
#pragma once
#include <vector>

#include "core/Camera.h"
#include "core/Image.h"
#include "core/TransferFunction.h"
#include "render/Brick.h"
#include "render/MacrocellGrid.h"
#include "render/RayMarch.h"
#include "render/RenderSettings.h"

namespace br {

// Per-frame sampling state shared (read-only) by every brick and thread.
struct FrameSampling {
  double dt = 1;                // sampling step in world units
  float uScale = 1, uBias = 0;  // stored value -> u
  std::vector<float> table;     // premultiplied, opacity-corrected RGBA, 4 floats per entry
  std::vector<float> alpha;     // the corrected opacities alone, for the macrocell query
};

// Marks the grid's macrocells this frame's classification can make visible.
void classifyMacrocells(MacrocellGrid& cells, const FrameSampling& fs);

// `lo, hi` is the physical value range mapped to u = 0..1 (widened when lo == hi so constant
// data still classifies).
FrameSampling prepareSampling(const TransferFunction& tf, double lo, double hi,
                              const VolumeInfo& info, const RenderSettings& s);

// Pixels whose centre rays may meet the world box (conservative), clipped to the image.
Rect screenRect(const Box3d& world, const Camera& cam);

// The kernel's parameters for brick b this frame: what renderBrick marches every tile with. A
// caller may march any sub-rectangles of the brick's screen rectangle with them (marchTile),
// e.g. with its own termination threshold per tile.
MarchParams marchParams(const Brick& b, const MacrocellGrid* cells, const VolumeInfo& info,
                        const Camera& cam, const FrameSampling& fs, const RenderSettings& s);

// Ray-casts one brick into `out` (reset to the brick's screen rectangle). `cells` must have been
// classified for this frame's sampling (nullptr: no empty-space skipping). Thread-safe for
// distinct bricks; uses the TBB arena of the caller for its tiles.
MarchStats renderBrick(const Brick& b, const MacrocellGrid* cells, const VolumeInfo& info,
                       const Camera& cam, const FrameSampling& fs, const RenderSettings& s,
                       PartialImage& out);

}  // namespace br
