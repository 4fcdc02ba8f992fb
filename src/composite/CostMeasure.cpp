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

}  // namespace

// Ranks 2i and 2i+1 ping-pong (an odd last rank sits out); each rank times its own side. Every
// message is answered before the next is sent, and send() never blocks, so the pair cannot
// deadlock. Each figure is the MEDIAN of single round trips: the mean of a few, as this used to
// take, let one descheduled round trip on a shared machine set alpha (22 us against MPI's 0.4)
// and a big-minus-small difference of two noisy means set beta to anything from 45 MB/s to
// "infinite". The large message is 1 MiB, the size of the compositing frames of a 1024x933
// image, sent through the communicator as the compositors send (reused buffers, no copies).
// The allreduceMax keeps the slowest pair and is exact, so every rank ends with bit-identical
// costs and therefore makes the same choice.
CommCosts measureCosts(Communicator& comm) {
  const int r = comm.rank(), partner = r ^ 1;
  const uint64_t sentBefore = comm.bytesSent();
  double v[4] = {0, 0, 0, 0};  // alpha, seconds per byte, per blended pixel, per copied pixel
  // gamma and mu on an all-active 1024x256 region (4 MiB, the size of a compositing frame, so
  // out of the caches as in a frame; a 128x128 region, as this used to take, measured the
  // caches): blend a frame as the executor does (decode plus `over`), and the copies beside the
  // wire (encode a frame, copy a region into a buffer). Each the median of 5 after a warm-up.
  // Every rank measures these first, together: a rank without a partner that blended while the
  // pairs ping-pong would take a core from them (P = 3 on 2 cores measured beta 0).
  PartialImage a, b;
  a.reset({0, 0, 1024, 256});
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
      return median(t);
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

double meanActiveFraction(Communicator& comm, const PartialImage& mine, int width, int height) {
  return meanActiveFraction(comm, {&mine}, comm.size(), width, height);
}

double meanActiveFraction(Communicator& comm, const std::vector<const PartialImage*>& mine,
                          int positions, int width, int height) {
  double active = 0;
  for (const PartialImage* img : mine)
    for (size_t i = 0; i + 3 < img->rgba.size(); i += 4) active += isActive(&img->rgba[i]);
  comm.allreduceSum(&active, 1);
  const double pixels = double(positions) * double(width) * double(height);
  return pixels > 0 ? active / pixels : 0.0;
}

}  // namespace br
