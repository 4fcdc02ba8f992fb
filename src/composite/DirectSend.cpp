// Direct send: the image is cut into P tiles (strips, see splitRect), position t owns tile t, and
// every rank sends each owner the part of its partial image that overlaps the owner's tile in one
// round; the owner blends what arrives in visibility order. P-1 messages in and out per rank.
#include <numeric>

#include "composite/Schedule.h"

namespace br {

Schedule directSendSchedule(int ranks, int width, int height) {
  Schedule s = startSchedule(ranks, width, height);
  if (ranks > 1) {
    std::vector<int> members(static_cast<size_t>(ranks));
    std::iota(members.begin(), members.end(), 0);
    appendExchangeRounds(s, members, {ranks});  // one group of all P: one piece each
  }
  finishSchedule(s);
  return s;
}

}  // namespace br
