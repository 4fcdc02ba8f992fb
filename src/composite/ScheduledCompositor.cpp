// The one compositor over the schedule registry: it builds its entry's schedule (cached while P,
// the image size and, for entries that use it, rank 0's position stay the same) and runs it.
#include "composite/Algorithms.h"
#include "composite/ScheduleRunner.h"
#include "core/Error.h"

namespace br {
namespace {

class ScheduledCompositor final : public Compositor {
 public:
  ScheduledCompositor(const ScheduleEntry& entry, const CommCosts* costs) : entry_(entry) {
    if (costs) costs_ = *costs, measured_ = true;
  }
  std::string name() const override { return entry_.name; }
  CompositeReport compositeFragments(Communicator& comm,
                                     const std::vector<const PartialImage*>& mine,
                                     const std::vector<int>& owners, const std::vector<Rect>& rects,
                                     int width, int height, Image& out) override {
    const int F = int(owners.size());  // positions: one per rank, or more (fragments)
    const int rank0 = firstPositionsOf(owners, comm.size())[0];
    const int root = entry_.usesRank0Position ? rank0 : 0;
    const Schedule& s =
        cache_.get(F, width, height, root, [&] { return entry_.build(F, width, height, root); });
    // The cost model's prediction for this frame, from costs measured before the first frame's
    // messages (collectives on data every rank shares: the same bits everywhere).
    if (!measured_) costs_ = measureCosts(comm), measured_ = true;
    const double f = meanActiveFraction(comm, mine, F, width, height);
    // The prediction covers what composite_s_max measures: the copy of this rank's bricks into
    // its partial (and rank 0's clearing of the output) before the schedule, then the schedule.
    CompositeReport report{name(), "", costs_,
                           predictLocalSeconds(rects, width, height, costs_) +
                               predictSeconds(s, costs_, f, rank0, &owners)};
    runSchedule(comm, s, mine, owners, rects, out, &buffers_);
    return report;
  }

 private:
  const ScheduleEntry& entry_;  // an entry of scheduleRegistry(), which lives for the program
  ScheduleCache cache_;
  ScheduleBuffers buffers_;  // this rank's working images, kept between frames
  bool measured_ = false;
  CommCosts costs_;
};

}  // namespace

std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry,
                                                    const CommCosts* costs) {
  return std::make_unique<ScheduledCompositor>(entry, costs);
}

}  // namespace br
