// Executes a Schedule over a Communicator with sparse-image frames: the one parallel boundary
// every scheduled compositor shares (the algorithms differ only in their schedules).
#pragma once
#include <functional>
#include <vector>

#include "composite/CostLedger.h"
#include "composite/Schedule.h"
#include "core/Communicator.h"
#include "core/Image.h"

namespace br {

// Tags. A round's messages carry kRoundTag0 + round index and the final gather kGatherTag, so
// rounds can never take each other's messages; frames of one (sender, tag) arrive in the order
// sent, so consecutive composite() calls cannot mix either. All stay below 32767 (MPI_TAG_UB's
// guaranteed minimum). kProbeTag is the auto compositor's measurement ping-pong.
constexpr int kRoundTag0 = 0x5000;
constexpr int kMaxRounds = 0x0F00;
constexpr int kGatherTag = 0x5F00;
constexpr int kProbeTag = 0x5F01;

// Rank -> position in `order`; checks that order is a permutation of 0..ranks-1 (InternalError).
// order is identical on every rank, so every rank throws alike and none is left waiting.
std::vector<int> positionsOf(const std::vector<int>& order, int ranks);
// The first position each rank holds in `owners` (rank of each position, front to back); checks
// that every entry is a rank and every rank holds at least one position (InternalError).
std::vector<int> firstPositionsOf(const std::vector<int>& owners, int ranks);

// Collective. Runs `s` over the positions of `owners` (s.ranks == owners.size(); owners[p] is
// the rank holding position p, front to back, and may repeat: a rank holding several runs of
// the visibility order runs each of its positions) on this rank's images `mine` (one per
// position it holds, in order of position; rects[p] is position p's rectangle), and gathers the
// final regions into `out` on rank 0 (width x height, transparent on entry). Checks the
// arguments first and, through firstFailure, throws the same error on every rank if any is wrong.
// Transfers between two positions of one rank never leave it; between two ranks, messages of a
// round go in the order of the round's transfer list on both sides, so the FIFO per (sender,
// tag) pairs them.
// Ownership: `mine` is only read; every frame sent is owned by comm until delivered; the rank's
// working buffers are `reuse`'s (kept by the caller between calls, so that a frame's multi-MiB
// buffers are not freshly faulted in every time) or, without it, live only inside this call.
struct ScheduleBuffers {
  // Per position this rank holds, in order (its first, second, ...), and one spare that a
  // position's kept part is copied into before the two swap (positions are rewritten one at a
  // time, so one spare serves them all); contents meaningless between calls.
  std::vector<PartialImage> held;
  PartialImage spare;
};
void runSchedule(Communicator& comm, const Schedule& s,
                 const std::vector<const PartialImage*>& mine, const std::vector<int>& owners,
                 const std::vector<Rect>& rects, Image& out, ScheduleBuffers* reuse = nullptr,
                 CostLedger* ledger = nullptr);

// The last schedule a compositor instance built; frames of one run share P and the image size.
// Per instance, hence per rank: a Compositor instance belongs to one rank (not shared).
class ScheduleCache {
 public:
  const Schedule& get(int ranks, int width, int height, int root,
                      const std::function<Schedule()>& build) {
    if (!valid_ || ranks != ranks_ || width != width_ || height != height_ || root != root_) {
      schedule_ = build();
      valid_ = true, ranks_ = ranks, width_ = width, height_ = height, root_ = root;
    }
    return schedule_;
  }

 private:
  bool valid_ = false;
  int ranks_ = 0, width_ = 0, height_ = 0, root_ = 0;
  Schedule schedule_;
};

}  // namespace br
