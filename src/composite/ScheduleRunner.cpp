// The executor of compositing schedules: sparse frames of only the regions a schedule names,
// only where the sender can hold data, only active pixels; then the gather on rank 0.
#include "composite/ScheduleRunner.h"

#include <cstdio>
#include <deque>
#include <string>

#include "composite/CostLedger.h"
#include "composite/LocalComposite.h"
#include "composite/SparseImage.h"
#include "core/Error.h"

namespace br {
namespace {

double area(const Rect& r) {
  return r.empty() ? 0.0 : double(r.area());
}

std::string str(const Rect& r) {
  char b[96];
  std::snprintf(b, sizeof b, "[%d,%d)x[%d,%d)", r.x0, r.x1, r.y0, r.y1);
  return b;
}

// Local argument checks, agreed through firstFailure so that a bad rank fails every rank.
void agreeArguments(Communicator& comm, const Schedule& s,
                    const std::vector<const PartialImage*>& mine, const std::vector<int>& owners,
                    const std::vector<Rect>& rects, const Image& out) {
  std::string msg;
  const std::string me = "rank " + std::to_string(comm.rank());
  size_t i = 0;
  for (size_t p = 0; p < owners.size() && msg.empty(); ++p) {
    if (owners[p] != comm.rank()) continue;
    const PartialImage* img = i < mine.size() ? mine[i] : nullptr;
    ++i;
    if (!img)
      msg = me + " holds " + std::to_string(mine.size()) +
            " partial images, fewer than its positions";
    else if (clipRect(img->rect, img->rect) != clipRect(rects[p], rects[p]))
      msg = me + " composites a partial image over " + str(img->rect) + " but rects says " +
            str(rects[p]);
    else if (img->rgba.size() != size_t(img->rect.area()) * 4)
      msg = me + "'s partial image holds " + std::to_string(img->rgba.size()) + " floats for " +
            str(img->rect);
  }
  if (msg.empty() && i != mine.size())
    msg = me + " holds " + std::to_string(mine.size()) + " partial images for " +
          std::to_string(i) + " positions";
  if (msg.empty() && comm.rank() == 0 &&
      (out.width != s.width || out.height != s.height ||
       out.rgba.size() != size_t(s.width) * size_t(s.height) * 4))
    msg = "the output image is " + std::to_string(out.width) + "x" + std::to_string(out.height) +
          ", not " + std::to_string(s.width) + "x" + std::to_string(s.height);
  const Verdict v =
      comm.firstFailure(msg.empty() ? Verdict{} : Verdict{Verdict::Kind::Internal, msg});
  if (v.failed()) throw InternalError("composite: " + v.message);
}

}  // namespace

std::vector<int> positionsOf(const std::vector<int>& order, int ranks) {
  BR_CHECK_EQ(order.size(), size_t(ranks));
  std::vector<int> pos(size_t(ranks), -1);
  for (int p = 0; p < ranks; ++p) {
    const int r = order[size_t(p)];
    BR_CHECK(r >= 0 && r < ranks);
    BR_CHECK_EQ(pos[size_t(r)], -1);  // each rank once
    pos[size_t(r)] = p;
  }
  return pos;
}

std::vector<int> firstPositionsOf(const std::vector<int>& owners, int ranks) {
  std::vector<int> first(size_t(ranks), -1);
  for (size_t p = owners.size(); p-- > 0;) {
    BR_CHECK(owners[p] >= 0 && owners[p] < ranks);
    first[size_t(owners[p])] = int(p);
  }
  for (int r = 0; r < ranks; ++r) BR_CHECK_LE(0, first[size_t(r)]);  // every rank holds one
  return first;
}

void runSchedule(Communicator& comm, const Schedule& s,
                 const std::vector<const PartialImage*>& mine, const std::vector<int>& owners,
                 const std::vector<Rect>& rects, Image& out, ScheduleBuffers* reuse,
                 CostLedger* ledger) {
  // Checks on data identical on every rank throw on every rank alike, before any message.
  const int P = comm.size();
  const int F = int(owners.size());
  BR_CHECK_EQ(s.ranks, F);
  BR_CHECK_EQ(rects.size(), size_t(F));
  BR_CHECK_EQ(s.owned.size(), size_t(F));
  BR_CHECK_LE(s.rounds.size(), size_t(kMaxRounds));
  firstPositionsOf(owners, P);
  agreeArguments(comm, s, mine, owners, rects, out);

  const Rect image{0, 0, s.width, s.height};
  const int me = comm.rank();
  auto held_by_me = [&](int p) { return owners[size_t(p)] == me; };
  // ext[p] bounds where position p's data can be non-transparent. Every rank derives all of them
  // from rects alike, so sender and receiver agree without asking whether a message exists
  // (region ∩ sender's ext non-empty) and what its exact region is.
  std::vector<Rect> ext(static_cast<size_t>(F));
  for (int p = 0; p < F; ++p) ext[size_t(p)] = clipRect(rects[size_t(p)], image);

  // The data of each position this rank holds: its image in `mine` until the first round
  // rewrites it into held[slot[p]], whose rect is always ext[p]. Only this rank's thread touches
  // them. The buffers go by the rank's own count of its positions (its first, second, ...), not
  // by position: which positions a rank holds changes with the view, and buffers by position
  // had a rank fault in a fresh whole-image buffer every time it came to hold a new one (at
  // P = 3, 200-500 page faults a buffer, 5-30 ms of a frame's compositing in its clears).
  std::vector<const PartialImage*> cur(static_cast<size_t>(F), nullptr);
  ScheduleBuffers own;
  ScheduleBuffers& buffers = reuse ? *reuse : own;
  std::vector<PartialImage>& held = buffers.held;
  PartialImage& spare = buffers.spare;
  std::vector<size_t> slot(static_cast<size_t>(F), 0);
  size_t mineCount = 0;
  for (int p = 0; p < F; ++p)
    if (held_by_me(p)) slot[size_t(p)] = mineCount++;
  if (held.size() < mineCount) held.resize(mineCount);
  for (int p = 0, i = 0; p < F; ++p)
    if (held_by_me(p)) cur[size_t(p)] = mine[size_t(i++)];
  // The operations, timed into `ledger` (when not null) by the counts the cost model charges.
  auto encode = [&](const PartialImage& src, const Rect& R) {
    OpTimer t(ledger);
    SparseFrameInfo info;
    Bytes f = encodeSparse(src, R, comm, &info);
    t.done(CostOp::Encode, area(R), double(info.activePixels));
    return f;
  };
  auto send = [&](int to, int tag, Bytes f) {
    const double bytes = double(f.size());
    OpTimer t(ledger);
    comm.send(to, tag, std::move(f));
    t.done(CostOp::Send, bytes);
  };
  auto recv = [&](int from, int tag) {
    const double before = comm.recvWorkSeconds();
    const uint64_t grown = buffersGrown();
    Bytes f = comm.recv(from, tag);
    if (ledger)
      ledger->add(CostOp::Recv, double(f.size()), 0, comm.recvWorkSeconds() - before,
                  buffersGrown() != grown);
    return f;
  };
  auto blend = [&](const Bytes& f, const Rect& R, PixelView dst, bool inFront) {
    OpTimer t(ledger);
    const SparseFrameInfo info = blendSparse(f, R, dst, inFront);
    t.done(CostOp::Blend, double(info.activePixels), double(info.runs));
  };
  std::deque<Bytes> local;  // this round's frames between two positions of this rank, in order
  for (size_t r = 0; r < s.rounds.size(); ++r) {
    const Round& round = s.rounds[r];
    const int tag = kRoundTag0 + int(r);
    // Post every send of the round before any receive: send() never blocks and takes the frame,
    // and every receive below matches a send its peer posts at the start of this same round, so
    // by induction over rounds nothing waits forever.
    for (const Transfer& t : round.transfers) {
      if (!held_by_me(t.from)) continue;
      const Rect R = clipRect(t.region, ext[size_t(t.from)]);
      if (R.empty()) continue;
      if (held_by_me(t.to))
        local.push_back(encode(*cur[size_t(t.from)], R));
      else
        send(owners[size_t(t.to)], tag, encode(*cur[size_t(t.from)], R));
    }
    // Everyone's extent after the round: what it keeps plus what reaches it.
    std::vector<Rect> next(static_cast<size_t>(F));
    for (int p = 0; p < F; ++p) next[size_t(p)] = clipRect(ext[size_t(p)], round.keep[size_t(p)]);
    for (const Transfer& t : round.transfers)
      next[size_t(t.to)] =
          boundingUnion(next[size_t(t.to)], clipRect(t.region, ext[size_t(t.from)]));
    // Keep only keep[p], in a buffer over the new extent (reused when nothing is dropped).
    for (int p = 0; p < F; ++p) {
      if (!held_by_me(p)) continue;
      const Rect pNext = next[size_t(p)];
      PartialImage& h = held[slot[size_t(p)]];
      if (cur[size_t(p)] == &h && h.rect == pNext && contains(round.keep[size_t(p)], h.rect))
        continue;
      PartialImage& buf = spare;  // reset keeps its memory: no page faults when warm
      OpTimer clear(ledger);
      resetWithinImage(buf, pNext, image);
      clear.done(CostOp::Clear, area(pNext));
      const Rect kept = clipRect(ext[size_t(p)], round.keep[size_t(p)]);
      OpTimer copy(ledger);
      copyPixels(*cur[size_t(p)], viewOf(buf), kept);
      copy.done(CostOp::Copy, area(kept));
      std::swap(h, buf);
      cur[size_t(p)] = &h;
    }
    for (const Transfer& t : round.transfers) {
      if (!held_by_me(t.to)) continue;
      const Rect R = clipRect(t.region, ext[size_t(t.from)]);
      if (R.empty()) continue;
      Bytes frame;
      if (held_by_me(t.from)) {
        frame = std::move(local.front());
        local.pop_front();
      } else {
        frame = recv(owners[size_t(t.from)], tag);
      }
      blend(frame, R, viewOf(held[slot[size_t(t.to)]]), t.inFront);
      comm.recycle(std::move(frame));
    }
    BR_CHECK(local.empty());
    ext = std::move(next);
  }

  // Gather: the owned regions tile the image, each crosses to rank 0 once. Owners post their
  // sends first (in order of position); rank 0 receives exactly the non-empty ones, known to it
  // from ext as above, in the same order.
  if (me != 0) {
    for (int p = 0; p < F; ++p) {
      if (!held_by_me(p)) continue;
      const Rect R = clipRect(s.owned[size_t(p)], ext[size_t(p)]);
      if (!R.empty()) send(0, kGatherTag, encode(*cur[size_t(p)], R));
    }
  } else {
    PixelView o = viewOf(out);
    for (int p = 0; p < F; ++p) {
      const Rect R = clipRect(s.owned[size_t(p)], ext[size_t(p)]);
      if (R.empty()) continue;
      if (held_by_me(p)) {
        OpTimer copy(ledger);
        copyPixels(*cur[size_t(p)], o, R);
        copy.done(CostOp::Copy, area(R));
      } else {  // behind the transparent `out`: a copy
        Bytes frame = recv(owners[size_t(p)], kGatherTag);
        blend(frame, R, o, false);
        comm.recycle(std::move(frame));
      }
    }
  }
  comm.flush();
}

}  // namespace br
