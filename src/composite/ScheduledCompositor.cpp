// The one compositor over the schedule registry (Algorithms.h).
#include "composite/Algorithms.h"
#include "core/Error.h"

namespace br {

ScheduledCompositor::ScheduledCompositor(const ScheduleEntry& entry, const CommCosts* costs)
    : entry_(entry) {
  if (costs) costs_ = *costs, measured_ = true;
}

CompositeReport ScheduledCompositor::compositeFragments(
    Communicator& comm, const std::vector<const PartialImage*>& mine,
    const std::vector<int>& owners, const std::vector<Rect>& rects, int width, int height,
    Image& out) {
  return run(comm, mine, owners, width, height, out, measureLayout(comm, mine, owners, rects));
}

CompositeReport ScheduledCompositor::run(Communicator& comm,
                                         const std::vector<const PartialImage*>& mine,
                                         const std::vector<int>& owners, int width, int height,
                                         Image& out, const PartialsLayout& layout) {
  const int F = int(owners.size());  // positions: one per rank, or more (fragments)
  const int rank0 = firstPositionsOf(owners, comm.size())[0];
  const int root = entry_.usesRank0Position ? rank0 : 0;
  const Schedule& s =
      cache_.get(F, width, height, root, [&] { return entry_.build(F, width, height, root); });
  // The cost model's prediction for this frame, from costs measured before the first frame's
  // messages (collectives on data every rank shares: the same bits everywhere): the schedule
  // over this frame's layout plus the scan that counted its active pixels.
  if (!measured_) costs_ = measureCosts(comm, width, height), measured_ = true;
  CompositeReport report{name(), "", costs_,
                         predictLocalSeconds(costs_, 0, 0, scannedPixels(layout, owners)) +
                             predictSeconds(s, costs_, activeFraction(layout, width, height), rank0,
                                            &owners, &layout)};
  runSchedule(comm, s, mine, owners, layout.rects, out, &buffers_);
  return report;
}

std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry,
                                                    const CommCosts* costs) {
  return std::make_unique<ScheduledCompositor>(entry, costs);
}

}  // namespace br
