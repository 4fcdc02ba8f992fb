// Sort-last compositing between ranks: the compositor interface, chosen by name (Registry.cpp).
// The algorithms differ only in their schedule, one file each (as IceT keeps bswap.c, radixk.c,
// tree.c, direct.c apart); one class runs any of them, and auto chooses among them.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "composite/CostModel.h"
#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

struct CompositeReport {
  std::string algorithm;  // the algorithm that ran (auto names its choice)
  std::string reason;     // why auto chose it (empty for an explicit choice)
  CommCosts costs;        // what the prediction used: measured on the first call, then calibrated
                          // on the frames before this one (the same on every rank)
  double predictedSeconds = 0;  // the cost model's CPU seconds of this rank's compositing
  // What the prediction replayed (the same on every rank), for the stats' calibration block
  // that `brickray simulate --calibration` replays again.
  std::vector<int> owners;
  PartialsLayout layout;
};

class Compositor {
 public:
  virtual ~Compositor() = default;
  virtual std::string name() const = 0;
  // Collective over comm. `mine` is this rank's premultiplied partial image over mine.rect
  // (possibly empty). `order` lists every rank front to back and `rects[r]` is rank r's
  // partial-image rectangle; both are identical on every rank (each rank derives them from the
  // decomposition and the camera). On rank 0, `out` (width x height, transparent on entry)
  // receives the composited image; other ranks leave `out` untouched.
  // Ownership: `mine` is only read and may be freed once this returns; every buffer sent is
  // owned by the communicator until delivered.
  // Runs compositeFragments with one position per rank.
  CompositeReport composite(Communicator& comm, const PartialImage& mine,
                            const std::vector<int>& order, const std::vector<Rect>& rects,
                            int width, int height, Image& out);
  // The general case, where a rank may hold several runs of the visibility order (fragments of
  // a spread decomposition, design.md §5): position p (front to back) is held by rank owners[p]
  // over rects[p], every rank holds at least one position, and `mine` are this rank's
  // positions' images in order of position. Identical owners and rects on every rank.
  virtual CompositeReport compositeFragments(Communicator& comm,
                                             const std::vector<const PartialImage*>& mine,
                                             const std::vector<int>& owners,
                                             const std::vector<Rect>& rects, int width, int height,
                                             Image& out) = 0;
  // Where the caller times the compositing work it does for this compositor before calling it
  // (clearing the output, blending a rank's bricks into its fragments), so that the cost model
  // calibrates on it too; null when the compositor keeps no ledger. The compositor's own rank.
  virtual CostLedger* ledger() { return nullptr; }
};

// The layout of `composite` (one image per rank, `order`, rects by rank) as fragments: owners
// is `order`, rects are by position.
std::vector<Rect> rectsByPosition(const std::vector<int>& order, const std::vector<Rect>& rects);

// By name: an entry of the schedule registry (Schedule.h) or "auto"; UsageError otherwise.
std::unique_ptr<Compositor> makeCompositor(const std::string& name);
// The names makeCompositor takes: the schedule registry's, then "auto".
std::vector<std::string> compositorNames();

}  // namespace br
