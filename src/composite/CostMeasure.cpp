// The costs the model of CostModel.h runs on, measured at start-up: latency and bandwidth of the
// communicator with ping-pongs between rank pairs, and the speed of blending sparse frames.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "composite/CostCalibration.h"
#include "composite/CostModel.h"
#include "composite/Schedule.h"
#include "composite/ScheduleRunner.h"
#include "composite/SparseImage.h"
#include "core/Clock.h"

namespace br {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

// Ranks 2i and 2i+1 (i < 4) ping-pong, ONE PAIR AT A TIME while every other rank waits in a
// collective (it sleeps there after its first millisecond), so that where ranks outnumber cores
// (P = 3, 4 on 2) the pair has the cores to itself; each rank times its own side. Every message is
// answered before the next is sent, and send() never blocks, so the pair cannot deadlock. Each
// figure is the MINIMUM over the single round trips of at least 8 ms (small) or 3 ms (large) of
// ping-pong after two warm-up ones (and at least 50 small and 20 large ones). 8 ms for the small
// one: at P = 8 on 2 cores the first pair measured 10-15 us in every job against 0.9 for the
// others and for plain MPI, over a 3 ms window (every round trip of it ~31 us; with Open MPI's
// yield when idle turned off, 0.4 us: probably the waiting ranks, still leaving the collective
// before it, yielding the core to each other in their polls); with 8 ms every pair measured
// 0.93-0.99 us in 8 jobs (docs/perf.md, session s19). A round trip is never faster than the link
// allows, and one that was descheduled (a scheduling quantum, milliseconds) or shared its core with
// a rank still spinning into its wait is only slower, so the minimum is the link's time. (The first
// round trip between two ranks took most of 3 ms; counted from the start, the other 50 then ran
// within the first millisecond, while a waiting rank on the same core still spun, and every one of
// them measured 5.3 us against 1.05 in about one job of five at P = 4.) (The lower quartile, as
// this took before, measured 5-67 us at P = 3, 4 against MPI's 0.5; the mean of a few, before that,
// 22 us.) The large message is 1 MiB, the size of the compositing frames of a 1024x933 image, sent
// through the communicator as the compositors send (reused buffers, no copies). The slowest pair
// is kept (a pair twice as slow as the fastest measures again first, below); the reductions are
// exact, so every rank ends with bit-identical costs.
CommCosts measureCosts(Communicator& comm, int width, int height) {
  const int r = comm.rank(), partner = r ^ 1;
  const uint64_t sentBefore = comm.bytesSent();
  double v[4] = {0, 0, 0, 0};  // alpha, seconds per byte, per blended pixel, per copied pixel
  // gamma and mu on an all-active region of the frame's size (width x height: the buffers the
  // compositors blend into and copy between are that large, and their speed is the memory's at
  // that size; a 1024x256 region, as this used to take, blended 4x faster than the gather into a
  // 1024x933 image did, and a 128x128 region measured the caches): blend a frame as the
  // executor does (decode plus `over`), and the copies beside the wire (encode a frame, copy a
  // region into a buffer). Each the median of 5 after a warm-up.
  // Every rank measures these first, together: a rank without a partner that blended while the
  // pairs ping-pong would take a core from them (P = 3 on 2 cores measured beta 0).
  PartialImage a, b;
  a.reset({0, 0, std::max(width, 64), std::max(height, 64)});
  b.reset(a.rect);
  std::fill(b.rgba.begin(), b.rgba.end(), 0.25f);
  Bytes frame = encodeSparse(b, b.rect);
  const double pixels = double(a.rect.area());
  auto perPixel = [&](auto&& op) {
    std::vector<double> t;
    for (int i = 0; i < 6; ++i) {
      auto t0 = Clock::now();
      op();
      if (i > 0) t.push_back(secondsSince(t0) / pixels);
    }
    return median(t);
  };
  v[2] = perPixel([&] { blendSparse(frame, a.rect, viewOf(a), false); });
  const double encode = perPixel([&] { frame = encodeSparse(b, b.rect, std::move(frame)); });
  const double copy = perPixel([&] { copyPixels(b, viewOf(a), a.rect); });
  v[3] = 0.5 * (encode + copy);
  // Every rank has finished those before the first pair starts: a rank that shared a core with
  // a pair's rank and was still blending when the pair started ping-ponging took the core from it
  // (alpha 5-8 us at P = 3 on 2 cores in about one job of three, against 1.0-1.1 us).
  double ready = 0;
  comm.allreduceMax(&ready, 1);
  // At most the first kPairs pairs, one after the other: more would make start-up linear in P
  // (6 ms a pair) for pairs that, two neighbours each, share the first ones' kind of link.
  constexpr int kPairs = 4;
  constexpr size_t kBig = size_t(1) << 20;
  const int pairs = std::min(kPairs, comm.size() / 2);
  // Per pair its small and large one-way seconds, the slower of its two sides (each rank times
  // its own; 0 on the ranks not in the pair, so the allreduceMax gives it on every rank).
  auto measurePair = [&](int pair, std::vector<double>& oneWays) {
    double none = 0;
    if (r / 2 == pair) {
      auto oneWay = [&](size_t bytes, int reps, double window) {
        Bytes msg(bytes);
        double best = INFINITY;
        auto start = Clock::now();
        for (int i = 0;; ++i) {
          auto t0 = Clock::now();
          if (i == 2) start = t0;  // the window counts from the end of the warm-up
          // Both sides stop together: the even rank decides and says so in the first byte of
          // the message it sends, which comes back unchanged.
          bool last = false;
          if (r % 2 == 0) {
            last = i >= reps + 1 && secondsSince(start) >= window;
            msg[0] = std::byte(last);
            comm.send(partner, kProbeTag, std::move(msg));
            msg = comm.recv(partner, kProbeTag);
          } else {
            msg = comm.recv(partner, kProbeTag);
            last = msg[0] == std::byte(1);
            comm.send(partner, kProbeTag, std::move(msg));
          }
          comm.flush();
          if (i >= 2) best = std::min(best, secondsSince(t0) / 2.0);  // two warm the path up
          if (last) break;
        }
        return best;
      };
      oneWays[2 * size_t(pair)] = oneWay(8, 50, 8e-3);
      oneWays[2 * size_t(pair) + 1] = oneWay(kBig, 20, 3e-3);
    }
    comm.allreduceMax(&none, 1);  // the others wait here while this pair measures
  };
  std::vector<double> oneWays(2 * size_t(pairs), 0.0), again(oneWays.size(), 0.0);
  for (int pair = 0; pair < pairs; ++pair) measurePair(pair, oneWays);
  comm.allreduceMax(oneWays.data(), int(oneWays.size()));
  // A pair more than twice as slow as the fastest, small or large, measures once more and keeps
  // the lesser of its two: at P = 8 on 2 cores one job in 36 measured one pair's small one-way
  // at 5.2 us against 1.0 for the others and for plain MPI (docs/perf.md, session s20), where the
  // pair never had its two cores together over its 8 ms. A link that is slower (a pair across a
  // switch) is slower again the second time; the lesser of two is still its time.
  double least[2] = {INFINITY, INFINITY};
  for (int p = 0; p < pairs; ++p)
    for (int k = 0; k < 2; ++k) least[k] = std::min(least[k], oneWays[2 * size_t(p) + k]);
  for (int pair = 0; pair < pairs; ++pair)
    if (oneWays[2 * size_t(pair)] > 2 * least[0] || oneWays[2 * size_t(pair) + 1] > 2 * least[1])
      measurePair(pair, again);
  comm.allreduceMax(again.data(), int(again.size()));  // 0 for a pair that did not measure again
  for (int p = 0; p < pairs; ++p) {
    if (again[2 * size_t(p)] > 0)
      for (int k = 0; k < 2; ++k)
        oneWays[2 * size_t(p) + k] = std::min(oneWays[2 * size_t(p) + k], again[2 * size_t(p) + k]);
    const double small = oneWays[2 * size_t(p)], big = oneWays[2 * size_t(p) + 1];
    v[0] = std::max(v[0], small);
    v[1] = std::max(v[1], (big > small ? big - small : big) / double(kBig));
  }
  comm.allreduceMax(v, 4);
  comm.flush();
  comm.discountBytesSent(comm.bytesSent() - sentBefore);
  CommCosts c;
  c.alpha = v[0], c.secondsPerByte = v[1], c.secondsPerPixel = v[2], c.secondsPerPixelCopied = v[3];
  return c;
}

std::vector<double> activePixels(Communicator& comm, const std::vector<const PartialImage*>& mine,
                                 const std::vector<int>& owners, CostLedger* ledger) {
  std::vector<double> active(owners.size(), 0.0);
  OpTimer timer(ledger);
  double scanned = 0;
  size_t i = 0;
  for (size_t p = 0; p < owners.size() && i < mine.size(); ++p) {
    if (owners[p] != comm.rank()) continue;
    const PartialImage& img = *mine[i++];
    const Rect& r = img.rect;
    // A malformed image counts nothing here; the executor's argument check names it.
    if (r.empty() || img.rgba.size() != size_t(r.area()) * 4) continue;
    double n = 0, rows = 0;
    for (int y = r.y0; y < r.y1; y += kActiveRowStride, ++rows) {
      const float* px = img.pixel(r.x0, y);
      for (int x = r.x0; x < r.x1; ++x, px += 4) n += isActive(px);
    }
    active[p] = n * double(r.height()) / rows;
    scanned += rows * double(r.width());
  }
  timer.done(CostOp::Scan, scanned);
  // Each entry is non-zero on one rank at most, so the sum is that rank's value, bit for bit.
  comm.allreduceSum(active.data(), int(active.size()));
  return active;
}

PartialsLayout measureLayout(Communicator& comm, const std::vector<const PartialImage*>& mine,
                             const std::vector<int>& owners, const std::vector<Rect>& rects,
                             CostLedger* ledger) {
  return {rects, activePixels(comm, mine, owners, ledger)};
}

double activeFraction(const PartialsLayout& layout, int width, int height) {
  const double pixels = double(layout.active.size()) * double(width) * double(height);
  double active = 0;
  for (double a : layout.active) active += a;
  return pixels > 0 ? active / pixels : 0.0;
}

double scannedPixels(const PartialsLayout& layout, const std::vector<int>& owners, int rank) {
  std::vector<double> byRank;
  for (size_t p = 0; p < owners.size() && p < layout.rects.size(); ++p) {
    const Rect& r = layout.rects[p];
    if (r.empty()) continue;
    if (byRank.size() <= size_t(owners[p])) byRank.resize(size_t(owners[p]) + 1, 0.0);
    const int rows = (r.height() + kActiveRowStride - 1) / kActiveRowStride;
    byRank[size_t(owners[p])] += double(rows) * double(r.width());
  }
  if (rank >= 0) return size_t(rank) < byRank.size() ? byRank[size_t(rank)] : 0.0;
  return byRank.empty() ? 0.0 : *std::max_element(byRank.begin(), byRank.end());
}

void rehearseOpCosts(Communicator& comm, int width, int height, CommCosts& c) {
  const int P = comm.size();
  if (P < 2) return;
  // A volume's footprint: the central 5/8 of the image's width and height, active over an
  // ellipse of semi-axes 0.45 of its width and height (64% of it), on every rank, as the bricks
  // of one volume overlap on the screen.
  const int w = std::max(1, width * 5 / 8), h = std::max(1, height * 5 / 8);
  const Rect foot{(width - w) / 2, (height - h) / 2, (width - w) / 2 + w, (height - h) / 2 + h};
  PartialImage p;
  p.reset(foot);
  const double cx = 0.5 * (foot.x0 + foot.x1), cy = 0.5 * (foot.y0 + foot.y1);
  const double axis = 0.5 * std::sqrt(2 / M_PI) * 1.13, a = axis * w, b = axis * h;
  for (int y = foot.y0; y < foot.y1; ++y)
    for (int x = foot.x0; x < foot.x1; ++x)
      if ((x - cx) * (x - cx) / (a * a) + (y - cy) * (y - cy) / (b * b) <= 1)
        std::fill_n(p.pixel(x, y), 4, 0.25f);
  const std::vector<const PartialImage*> mine{&p};
  std::vector<int> owners(static_cast<size_t>(P));
  std::iota(owners.begin(), owners.end(), 0);
  const std::vector<Rect> rects(static_cast<size_t>(P), foot);
  Image out = comm.rank() == 0 ? Image(width, height) : Image();
  ScheduleBuffers buffers;
  CostCalibration cal(1, 0);
  const uint64_t sentBefore = comm.bytesSent();
  for (bool timed : {false, true})
    for (const std::string& name : scheduledAlgorithms()) {
      if (comm.rank() == 0) std::fill(out.rgba.begin(), out.rgba.end(), 0.0f);
      runSchedule(comm, scheduleByName(name, P, width, height, 0), mine, owners, rects, out,
                  &buffers, timed ? &cal.ledger() : nullptr);
    }
  comm.discountBytesSent(comm.bytesSent() - sentBefore);
  const double gamma = c.secondsPerPixel, mu = c.secondsPerPixelCopied;
  cal.update(comm, c);
  c.secondsPerPixel = gamma, c.secondsPerPixelCopied = mu;  // as measured, as alpha and beta
  c.calibratedFrames = 0;
}

CommCosts startupCosts(Communicator& comm, int width, int height) {
  CommCosts c = measureCosts(comm, width, height);
  startupOpCosts(c);
  rehearseOpCosts(comm, width, height, c);
  return c;
}

}  // namespace br
