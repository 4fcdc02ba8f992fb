// Binary tree reduction (IceT's tree.c): in round i, position p (a multiple of 2^(i+1)) takes
// the whole image of position p + 2^i, which lies behind it; after ceil(log2 P) rounds position
// 0 holds everything. Few messages, but whole images in every round.
#include "composite/Schedule.h"

namespace br {

Schedule treeSchedule(int ranks, int width, int height) {
  Schedule s = startSchedule(ranks, width, height);
  const Rect image = clipRect({0, 0, width, height}, {0, 0, width, height});
  std::vector<Rect> keep(size_t(ranks), image);
  for (int step = 1; step < ranks; step *= 2) {
    Round round;
    for (int p = 0; p + step < ranks; p += 2 * step) {
      if (!image.empty()) round.transfers.push_back({p + step, p, image, false});
      keep[size_t(p + step)] = {};
    }
    round.keep = keep;
    s.rounds.push_back(std::move(round));
  }
  finishSchedule(s);
  return s;
}

}  // namespace br
