// auto: on first use measures the communicator's latency and bandwidth with ping-pongs between
// rank pairs and the speed of blending sparse frames, then per frame picks the scheduled
// algorithm that minimises the cost model of CostModel.h for P, the image size and the active
// fraction of the partial images, and runs it as the registry's compositor of that name.
#include <algorithm>
#include <map>

#include "composite/Algorithms.h"
#include "composite/CostModel.h"
#include "composite/ScheduleRunner.h"
#include "composite/SparseImage.h"
#include "core/Clock.h"

namespace br {
namespace {

// Collective. Ranks 2i and 2i+1 ping-pong (an odd last rank sits out); each rank times its own
// side. Every message is answered before the next is sent, and send() never blocks, so the pair
// cannot deadlock. The allreduceMax keeps the slowest pair and is exact, so every rank ends with
// bit-identical costs and therefore makes the same choice.
CommCosts measureCosts(Communicator& comm) {
  const int r = comm.rank(), partner = r ^ 1;
  double v[3] = {0, 0, 0};  // alpha, seconds per byte, seconds per pixel
  if (partner < comm.size()) {
    auto oneWay = [&](size_t bytes, int reps) {
      Bytes msg(bytes);
      auto t0 = Clock::now();
      for (int i = 0; i < reps; ++i) {
        if (r % 2 == 0) {
          comm.send(partner, kProbeTag, msg);
          msg = comm.recv(partner, kProbeTag);
        } else {
          msg = comm.recv(partner, kProbeTag);
          comm.send(partner, kProbeTag, msg);
        }
      }
      return secondsSince(t0) / (2.0 * reps);
    };
    constexpr size_t kBig = size_t(1) << 18;
    oneWay(8, 2);  // warm up the path
    const double small = oneWay(8, 8);
    const double big = oneWay(kBig, 4);
    v[0] = small;
    v[1] = std::max(0.0, big - small) / double(kBig);
  }
  // gamma: blend an all-active frame as the executor does (decode plus `over`).
  PartialImage a, b;
  a.reset({0, 0, 128, 128});
  b.reset(a.rect);
  std::fill(b.rgba.begin(), b.rgba.end(), 0.25f);
  const Bytes frame = encodeSparse(b, b.rect);
  constexpr int kReps = 4;
  auto t0 = Clock::now();
  for (int i = 0; i < kReps; ++i) blendSparse(frame, a.rect, viewOf(a), false);
  v[2] = secondsSince(t0) / (kReps * double(a.rect.area()));
  comm.allreduceMax(v, 3);
  comm.flush();
  return {v[0], v[1], v[2]};
}

class AutoCompositor final : public Compositor {
 public:
  std::string name() const override { return "auto"; }
  CompositeReport composite(Communicator& comm, const PartialImage& mine,
                            const std::vector<int>& order, const std::vector<Rect>& rects,
                            int width, int height, Image& out) override {
    const int P = comm.size();
    if (!measured_) {
      costs_ = measureCosts(comm);
      measured_ = true;
    }
    // The mean active fraction of the partials, as a sum of integers: exact on every rank.
    double active = 0;
    for (size_t i = 0; i + 3 < mine.rgba.size(); i += 4) active += isActive(&mine.rgba[i]);
    comm.allreduceSum(&active, 1);
    const double pixels = double(P) * double(width) * double(height);
    const double f = pixels > 0 ? active / pixels : 0.0;
    const int root = positionsOf(order, P)[0];
    CompositorChoice c = chooseCompositor(P, width, height, f, costs_, root);
    std::unique_ptr<Compositor>& chosen = chosen_[c.name];
    if (!chosen) chosen = makeScheduledCompositor(scheduleEntry(c.name));
    chosen->composite(comm, mine, order, rects, width, height, out);
    return {c.name, c.reason};
  }

 private:
  bool measured_ = false;  // per instance, i.e. per rank: every rank measures on its first call
  CommCosts costs_;
  // The compositors chosen so far, by name (each keeps its schedule across frames).
  std::map<std::string, std::unique_ptr<Compositor>> chosen_;
};

}  // namespace

std::unique_ptr<Compositor> makeAutoCompositor() {
  return std::make_unique<AutoCompositor>();
}

}  // namespace br
