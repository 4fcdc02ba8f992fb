// The compositors the registry (Registry.cpp) hands out: one class that runs any entry of the
// schedule registry (ScheduledCompositor.cpp) and auto, which chooses among those entries.
#pragma once
#include <memory>

#include "composite/Compositor.h"
#include "composite/Schedule.h"
#include "composite/ScheduleRunner.h"

namespace br {

// The one compositor over the schedule registry: it builds its entry's schedule (cached while P,
// the image size and, for entries that use it, rank 0's position stay the same) and runs it.
// With `costs` (auto's, measured once) it predicts with those; without, it measures its own on
// its first call (measureCosts).
class ScheduledCompositor final : public Compositor {
 public:
  ScheduledCompositor(const ScheduleEntry& entry, const CommCosts* costs);
  std::string name() const override { return entry_.name; }
  CompositeReport compositeFragments(Communicator& comm,
                                     const std::vector<const PartialImage*>& mine,
                                     const std::vector<int>& owners, const std::vector<Rect>& rects,
                                     int width, int height, Image& out) override;
  // The same with this frame's layout already measured (measureLayout, as auto does to choose).
  CompositeReport run(Communicator& comm, const std::vector<const PartialImage*>& mine,
                      const std::vector<int>& owners, int width, int height, Image& out,
                      const PartialsLayout& layout);

 private:
  const ScheduleEntry& entry_;  // an entry of scheduleRegistry(), which lives for the program
  ScheduleCache cache_;
  ScheduleBuffers buffers_;  // this rank's working images, kept between frames
  bool measured_ = false;
  CommCosts costs_;
};

std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry,
                                                    const CommCosts* costs = nullptr);
std::unique_ptr<Compositor> makeAutoCompositor();

}  // namespace br
