// Sort-last compositing between ranks: the interface every algorithm implements, chosen by
// name from a registry (Registry.cpp), one algorithm per file (as IceT keeps bswap.c, radixk.c,
// tree.c, direct.c apart).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

struct CompositeReport {
  std::string algorithm;  // the algorithm that ran (auto names its choice)
  std::string reason;     // why auto chose it (empty for an explicit choice)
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
  virtual CompositeReport composite(Communicator& comm, const PartialImage& mine,
                                    const std::vector<int>& order, const std::vector<Rect>& rects,
                                    int width, int height, Image& out) = 0;
};

// "direct-send", "binary-swap", "radix-k", "tree", "reduce", "auto"; throws UsageError otherwise.
std::unique_ptr<Compositor> makeCompositor(const std::string& name);
std::vector<std::string> compositorNames();

}  // namespace br
