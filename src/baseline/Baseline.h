// The baseline renderers of docs/design.md §8, chosen by --renderer: VisIt's two ray casters,
// each with its own data structures and its own exchange, for the paper's comparisons on the
// same data, camera, lattice and transfer function as brickray. Single-threaded per rank, as
// VisIt's were; they sit on the render and composite stages and know nothing of the app.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Camera.h"
#include "core/Communicator.h"
#include "core/Decomposition.h"
#include "core/Image.h"
#include "render/Brick.h"
#include "render/Raycaster.h"
#include "render/RenderSettings.h"

namespace br {

// One frame's inputs, the same on every rank except `bricks` (this rank's own).
struct BaselineFrame {
  const VolumeInfo* info = nullptr;
  const Decomposition* decomposition = nullptr;
  const std::vector<Brick>* bricks = nullptr;
  const Camera* camera = nullptr;
  const FrameSampling* sampling = nullptr;
  const RenderSettings* settings = nullptr;
  std::vector<int> order;  // brick ids front to back
};

// This rank's share of one frame: stage times (docs/design.md §7), samples classified, and
// bytes this rank passed to the communicator.
struct BaselineReport {
  double render = 0, wait = 0, composite = 0;
  uint64_t samples = 0;
  double bytesSent = 0;
};

class BaselineRenderer {
 public:
  virtual ~BaselineRenderer() = default;
  // What the stats call the exchange it runs (their "compositor").
  virtual std::string exchangeName() const = 0;
  // Collective over comm: renders the frame; the premultiplied image lands in `image` on rank 0
  // (resized there; other ranks' `image` is left empty). Buffers live in the renderer between
  // frames, as VisIt's did, and count in its peak memory.
  virtual BaselineReport render(const BaselineFrame& frame, Communicator& comm, Image& image) = 0;
};

// Testing only: sort-middle composites each pixel's samples back to front (the wrong order),
// so that a test shows the image comparison catches a mistake in the sort.
struct BaselineOptions {
  bool reverseDepthOrder = false;
};

// "sort-middle" or "slivr"; UsageError for another name.
std::unique_ptr<BaselineRenderer> makeBaseline(const std::string& name,
                                               const BaselineOptions& options = {});
// The names --renderer takes: brickray and the baselines.
std::vector<std::string> rendererNames();

namespace baseline {
// Image strips: rank r of P owns rows [rowBegin(r), rowBegin(r + 1)), split so that every
// strip holds about the same count of `weights` (one per row; all zero: equal rows).
std::vector<int> balancedStrips(const std::vector<double>& weights, int ranks);
}  // namespace baseline

}  // namespace br
