// Direct send: the image is cut into P tiles (strips, see splitRect), position t owns tile t, and
// every rank sends each owner the part of its partial image that overlaps the owner's tile in one
// round; the owner blends what arrives in visibility order. P-1 messages in and out per rank.
#include <numeric>

#include "composite/Algorithms.h"
#include "composite/ScheduleRunner.h"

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

namespace {
class DirectSend final : public Compositor {
 public:
  std::string name() const override { return "direct-send"; }
  CompositeReport composite(Communicator& comm, const PartialImage& mine,
                            const std::vector<int>& order, const std::vector<Rect>& rects,
                            int width, int height, Image& out) override {
    const int P = comm.size();
    const Schedule& s =
        cache_.get(P, width, height, 0, [&] { return directSendSchedule(P, width, height); });
    runSchedule(comm, s, mine, order, rects, out);
    return {name(), ""};
  }

 private:
  ScheduleCache cache_;
};
}  // namespace

std::unique_ptr<Compositor> makeDirectSend() {
  return std::make_unique<DirectSend>();
}

}  // namespace br
