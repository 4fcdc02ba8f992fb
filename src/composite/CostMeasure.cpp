// The costs the model of CostModel.h runs on, measured at start-up: latency and bandwidth of the
// communicator with ping-pongs between rank pairs, and the speed of blending sparse frames.
#include <algorithm>
#include <vector>

#include "composite/CostModel.h"
#include "composite/ScheduleRunner.h"
#include "composite/SparseImage.h"
#include "core/Clock.h"

namespace br {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// The lower quartile: a round trip is never faster than the path allows, and a descheduled one
// is slower by a scheduling quantum, so on a machine with more runnable processes than cores
// (where the median itself measured 0.24-0.37 ms for alpha) the fast quarter is the path's.
double lowerQuartile(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 4];
}

}  // namespace

// Ranks 2i and 2i+1 ping-pong (an odd last rank sits out); each rank times its own side. Every
// message is answered before the next is sent, and send() never blocks, so the pair cannot
// deadlock. Each figure is the LOWER QUARTILE of single round trips: the mean of a few, as this
// used to take, let one descheduled round trip on a shared machine set alpha (22 us against MPI's
// 0.4) and a big-minus-small difference of two noisy means set beta to anything from 45 MB/s to
// "infinite" (and under load the median, lowerQuartile says why). The large message is 1 MiB, the
// size of the compositing frames of a 1024x933 image, sent through the communicator as the
// compositors send (reused buffers, no copies). The allreduceMax keeps the slowest pair and is
// exact, so every rank ends with bit-identical costs and therefore makes the same choice.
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
  if (partner < comm.size()) {
    auto oneWay = [&](size_t bytes, int reps) {
      Bytes msg(bytes);
      std::vector<double> t;
      for (int i = 0; i < reps + 2; ++i) {  // the first two warm up the path and the buffers
        auto t0 = Clock::now();
        if (r % 2 == 0) {
          comm.send(partner, kProbeTag, std::move(msg));
          msg = comm.recv(partner, kProbeTag);
        } else {
          msg = comm.recv(partner, kProbeTag);
          comm.send(partner, kProbeTag, std::move(msg));
        }
        comm.flush();
        if (i >= 2) t.push_back(secondsSince(t0) / 2.0);
      }
      return lowerQuartile(t);
    };
    constexpr size_t kBig = size_t(1) << 20;
    const double small = oneWay(8, 21);
    const double big = oneWay(kBig, 11);
    v[0] = small;
    // Where a descheduled round trip set the small median (a scheduling quantum, milliseconds),
    // big - small says nothing; the big message's own time still bounds the bandwidth.
    v[1] = (big > 2 * small ? big - small : big) / double(kBig);
  }
  comm.allreduceMax(v, 4);
  comm.flush();
  comm.discountBytesSent(comm.bytesSent() - sentBefore);
  return {v[0], v[1], v[2], v[3]};
}

std::vector<double> activePixels(Communicator& comm, const std::vector<const PartialImage*>& mine,
                                 const std::vector<int>& owners) {
  std::vector<double> active(owners.size(), 0.0);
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
  }
  // Each entry is non-zero on one rank at most, so the sum is that rank's value, bit for bit.
  comm.allreduceSum(active.data(), int(active.size()));
  return active;
}

PartialsLayout measureLayout(Communicator& comm, const std::vector<const PartialImage*>& mine,
                             const std::vector<int>& owners, const std::vector<Rect>& rects) {
  return {rects, activePixels(comm, mine, owners)};
}

double activeFraction(const PartialsLayout& layout, int width, int height) {
  const double pixels = double(layout.active.size()) * double(width) * double(height);
  double active = 0;
  for (double a : layout.active) active += a;
  return pixels > 0 ? active / pixels : 0.0;
}

double scannedPixels(const PartialsLayout& layout, const std::vector<int>& owners) {
  std::vector<double> byRank;
  for (size_t p = 0; p < owners.size() && p < layout.rects.size(); ++p) {
    const Rect& r = layout.rects[p];
    if (r.empty()) continue;
    if (byRank.size() <= size_t(owners[p])) byRank.resize(size_t(owners[p]) + 1, 0.0);
    const int rows = (r.height() + kActiveRowStride - 1) / kActiveRowStride;
    byRank[size_t(owners[p])] += double(rows) * double(r.width());
  }
  return byRank.empty() ? 0.0 : *std::max_element(byRank.begin(), byRank.end());
}

}  // namespace br
