// Binary swap for any P (IceT's bswap.c folding): the P - 2^m excess ranks first fold their whole
// image into a neighbour in the order, then the 2^m remaining ranks run m rounds in which pairs
// halve their common region, each keeping one half and sending the other.
#include "composite/Schedule.h"

namespace br {

Schedule binarySwapSchedule(int ranks, int width, int height) {
  Schedule s = startSchedule(ranks, width, height);
  int pow2 = 1;
  while (pow2 * 2 <= ranks) pow2 *= 2;
  const int excess = ranks - pow2;
  if (excess > 0) {
    // Fold: position 2i+1 hands everything to 2i (behind it) for i < excess, so each of the
    // pow2 survivors holds a contiguous run of one or two positions.
    Round fold;
    const Rect image = clipRect({0, 0, width, height}, {0, 0, width, height});
    fold.keep.assign(size_t(ranks), image);
    for (int i = 0; i < excess; ++i) {
      if (!image.empty()) fold.transfers.push_back({2 * i + 1, 2 * i, image, false});
      fold.keep[size_t(2 * i + 1)] = {};
    }
    s.rounds.push_back(std::move(fold));
  }
  std::vector<int> members;  // survivors, front to back
  for (int v = 0; v < pow2; ++v) members.push_back(v < excess ? 2 * v : v + excess);
  std::vector<int> radices;
  for (int n = pow2; n > 1; n /= 2) radices.push_back(2);
  if (!radices.empty()) appendExchangeRounds(s, members, radices);
  finishSchedule(s);
  return s;
}

}  // namespace br
