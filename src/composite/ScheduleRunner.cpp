// The executor of compositing schedules: sparse frames of only the regions a schedule names,
// only where the sender can hold data, only active pixels; then the gather on rank 0.
#include "composite/ScheduleRunner.h"

#include <cstdio>
#include <string>

#include "composite/SparseImage.h"
#include "core/Error.h"

namespace br {
namespace {

std::string str(const Rect& r) {
  char b[96];
  std::snprintf(b, sizeof b, "[%d,%d)x[%d,%d)", r.x0, r.x1, r.y0, r.y1);
  return b;
}

// Local argument checks, agreed through firstFailure so that a bad rank fails every rank.
void agreeArguments(Communicator& comm, const Schedule& s, const PartialImage& mine,
                    const std::vector<Rect>& rects, const Image& out) {
  std::string msg;
  const Rect want = rects[size_t(comm.rank())];
  if (clipRect(mine.rect, mine.rect) != clipRect(want, want))
    msg = "rank " + std::to_string(comm.rank()) + " composites a partial image over " +
          str(mine.rect) + " but rects says " + str(want);
  else if (mine.rgba.size() != size_t(mine.rect.area()) * 4)
    msg = "rank " + std::to_string(comm.rank()) + "'s partial image holds " +
          std::to_string(mine.rgba.size()) + " floats for " + str(mine.rect);
  else if (comm.rank() == 0 && (out.width != s.width || out.height != s.height ||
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

void runSchedule(Communicator& comm, const Schedule& s, const PartialImage& mine,
                 const std::vector<int>& order, const std::vector<Rect>& rects, Image& out) {
  // Checks on data identical on every rank throw on every rank alike, before any message.
  const int P = comm.size();
  BR_CHECK_EQ(s.ranks, P);
  BR_CHECK_EQ(rects.size(), size_t(P));
  BR_CHECK_EQ(s.owned.size(), size_t(P));
  BR_CHECK_LE(s.rounds.size(), size_t(kMaxRounds));
  const std::vector<int> pos = positionsOf(order, P);
  agreeArguments(comm, s, mine, rects, out);

  const Rect image{0, 0, s.width, s.height};
  const int me = pos[size_t(comm.rank())];
  // ext[p] bounds where position p's data can be non-transparent. Every rank derives all of them
  // from rects alike, so sender and receiver agree without asking whether a message exists
  // (region ∩ sender's ext non-empty) and what its exact region is.
  std::vector<Rect> ext(static_cast<size_t>(P));
  for (int p = 0; p < P; ++p) ext[size_t(p)] = clipRect(rects[size_t(order[size_t(p)])], image);

  // The data this rank holds: `mine` until the first round rewrites it into `held`, whose rect is
  // always ext[me]. Only this rank's thread touches either.
  const PartialImage* cur = &mine;
  PartialImage held;
  for (size_t r = 0; r < s.rounds.size(); ++r) {
    const Round& round = s.rounds[r];
    const int tag = kRoundTag0 + int(r);
    // Post every send of the round before any receive: send() never blocks and takes the frame,
    // and every receive below matches a send its peer posts at the start of this same round, so
    // by induction over rounds nothing waits forever.
    for (const Transfer& t : round.transfers) {
      if (t.from != me) continue;
      const Rect R = clipRect(t.region, ext[size_t(me)]);
      if (!R.empty()) comm.send(order[size_t(t.to)], tag, encodeSparse(*cur, R, comm.spare()));
    }
    // Everyone's extent after the round: what it keeps plus what reaches it.
    std::vector<Rect> next(static_cast<size_t>(P));
    for (int p = 0; p < P; ++p) next[size_t(p)] = clipRect(ext[size_t(p)], round.keep[size_t(p)]);
    for (const Transfer& t : round.transfers)
      next[size_t(t.to)] =
          boundingUnion(next[size_t(t.to)], clipRect(t.region, ext[size_t(t.from)]));
    // Keep only keep[me], in a buffer over the new extent (reused when nothing is dropped).
    const Rect mineNext = next[size_t(me)];
    if (!(cur == &held && held.rect == mineNext && contains(round.keep[size_t(me)], held.rect))) {
      PartialImage buf;
      buf.reset(mineNext);
      copyPixels(*cur, viewOf(buf), clipRect(ext[size_t(me)], round.keep[size_t(me)]));
      held = std::move(buf);
      cur = &held;
    }
    for (const Transfer& t : round.transfers) {
      if (t.to != me) continue;
      const Rect R = clipRect(t.region, ext[size_t(t.from)]);
      if (R.empty()) continue;
      Bytes frame = comm.recv(order[size_t(t.from)], tag);
      blendSparse(frame, R, viewOf(held), t.inFront);
      comm.recycle(std::move(frame));
    }
    ext = std::move(next);
  }

  // Gather: the owned regions tile the image, each crosses to rank 0 once. Owners post their
  // sends first; rank 0 receives exactly the non-empty ones, known to it from ext as above.
  const int root = pos[0];
  if (me != root) {
    const Rect R = clipRect(s.owned[size_t(me)], ext[size_t(me)]);
    if (!R.empty()) comm.send(0, kGatherTag, encodeSparse(*cur, R, comm.spare()));
  } else {
    PixelView o = viewOf(out);
    for (int p = 0; p < P; ++p) {
      const Rect R = clipRect(s.owned[size_t(p)], ext[size_t(p)]);
      if (R.empty()) continue;
      if (p == me)
        copyPixels(*cur, o, R);
      else {  // behind the transparent `out`: a copy
        Bytes frame = comm.recv(order[size_t(p)], kGatherTag);
        blendSparse(frame, R, o, false);
        comm.recycle(std::move(frame));
      }
    }
  }
  comm.flush();
}

}  // namespace br
