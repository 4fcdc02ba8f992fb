// Reduce (IceT's serial/"reduce" end case): every rank sends its partial image to one root,
// which blends all of them in visibility order. The root is rank 0's position, so no gather
// follows. P-1 messages into one rank: the baseline the others must beat.
#include "composite/Schedule.h"
#include "core/Error.h"

namespace br {

Schedule reduceSchedule(int ranks, int width, int height, int root) {
  BR_CHECK(root >= 0 && root < ranks);
  Schedule s = startSchedule(ranks, width, height);
  if (ranks > 1) {
    const Rect image = clipRect({0, 0, width, height}, {0, 0, width, height});
    Round round;
    round.keep.assign(size_t(ranks), Rect{});
    round.keep[size_t(root)] = image;
    if (!image.empty()) {
      // Nearest first on each side, so every arrival is adjacent to the run the root holds.
      for (int m = root - 1; m >= 0; --m) round.transfers.push_back({m, root, image, true});
      for (int m = root + 1; m < ranks; ++m) round.transfers.push_back({m, root, image, false});
    }
    s.rounds.push_back(std::move(round));
  }
  finishSchedule(s);
  return s;
}

}  // namespace br
