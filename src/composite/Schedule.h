// Compositing schedules as plain data, computed by pure functions of the rank count and the
// image size: who sends which image region to whom in which round, and who owns which final
// region. The executor (ScheduleRunner) and the symbolic unit tests read the same data.
#pragma once
#include <string>
#include <vector>

#include "core/Image.h"

namespace br {

// Ranks are named by their POSITION in the visibility order (0 = front), as IceT pairs them, so
// every merge joins two contiguous runs of the order and `over` stays associative.
struct Transfer {
  int from = 0, to = 0;  // positions
  Rect region;           // image pixels; never empty
  bool inFront = false;  // the sender's run lies in front of the receiver's
};

// A round, with the same meaning in the executor and the tests:
//  1. every position sends each of its transfers from what it held at the start of the round;
//  2. it then keeps only keep[p] (inside what it held) and drops the rest;
//  3. it blends what it receives, in the order the transfers are listed.
// A position holds one contiguous run of the order over its whole region; every incoming
// transfer is adjacent to it (in front or behind), so the run stays contiguous.
struct Round {
  std::vector<Transfer> transfers;
  std::vector<Rect> keep;  // per position
};

struct Schedule {
  int ranks = 1, width = 0, height = 0;
  std::vector<Round> rounds;  // before round 0 every position holds the whole image
  std::vector<Rect> owned;    // per position after the last round; they tile the image once
};

// Piece i of n of r, split along y when r is at least as tall as wide or tall enough for n
// pieces (whole rows keep sparse runs long), else along x; pieces may be empty.
Rect splitRect(const Rect& r, int n, int i);
// Smallest rectangle holding both (an empty one contributes nothing); empty results are {}.
Rect boundingUnion(const Rect& a, const Rect& b);
Rect clipRect(const Rect& a, const Rect& b);
bool contains(const Rect& outer, const Rect& inner);

// A schedule where every position holds the whole image and no round has run yet.
Schedule startSchedule(int ranks, int width, int height);
// Appends the group exchanges of direct-send, binary-swap and radix-k: the positions in
// `members` (front to back; their count is the product of `radices`) all hold the same region;
// round i groups members whose mixed-radix digits differ only in digit i, splits the region into
// radices[i] pieces and hands piece j to the group's member j, which receives it from the others.
void appendExchangeRounds(Schedule& s, const std::vector<int>& members,
                          const std::vector<int>& radices);
// Sets s.owned from the last round (or the whole image for every position when none ran).
void finishSchedule(Schedule& s);

// The algorithms (one file each; docs/design.md §5).
Schedule directSendSchedule(int ranks, int width, int height);
Schedule binarySwapSchedule(int ranks, int width, int height);
std::vector<int> radixKFactors(int ranks, int k = 8);
Schedule radixKSchedule(int ranks, int width, int height, int k = 8);
Schedule treeSchedule(int ranks, int width, int height);
// Everything goes to position `root` (the executor picks rank 0's position: no final gather).
Schedule reduceSchedule(int ranks, int width, int height, int root);

// The schedule registry (Registry.cpp): every scheduled algorithm, in the order auto breaks
// ties. One compositor class runs any entry (makeCompositor); the entries differ only in `build`.
struct ScheduleEntry {
  const char* name;
  // The schedule for `ranks` positions and a width x height image; rank0Position is where rank 0
  // sits in the visibility order, which only reduce uses (it roots there: no final gather).
  Schedule (*build)(int ranks, int width, int height, int rank0Position);
  bool usesRank0Position;  // false: the schedule is the same for every rank0Position
};
const std::vector<ScheduleEntry>& scheduleRegistry();
// The entry called `name` (not "auto"); InternalError for any other name.
const ScheduleEntry& scheduleEntry(const std::string& name);
// scheduleEntry(name).build(...).
Schedule scheduleByName(const std::string& name, int ranks, int width, int height,
                        int rank0Position);
// The registry's names, in its order.
const std::vector<std::string>& scheduledAlgorithms();

}  // namespace br
