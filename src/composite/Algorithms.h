// The compositors the registry (Registry.cpp) hands out: one class that runs any entry of the
// schedule registry (ScheduledCompositor.cpp) and auto, which chooses among those entries.
#pragma once
#include <memory>

#include "composite/Compositor.h"
#include "composite/CostCalibration.h"
#include "composite/Schedule.h"
#include "composite/ScheduleRunner.h"

namespace br {

// The one compositor over the schedule registry: it builds its entry's schedule (cached while P,
// the image size and, for entries that use it, rank 0's position stay the same) and runs it.
// With `costs` and `calibration` (auto's, shared by the compositors it chooses; they outlive
// this) it predicts with those and calibrates them; without, it measures its own on its first
// call (measureCosts) and calibrates them after every frame (CostCalibration). With `buffers`
// (auto's too) it works in those, so that a compositor auto switches to finds them mapped.
class ScheduledCompositor final : public Compositor {
 public:
  ScheduledCompositor(const ScheduleEntry& entry, CommCosts* costs = nullptr,
                      CostCalibration* calibration = nullptr, ScheduleBuffers* buffers = nullptr);
  std::string name() const override { return entry_.name; }
  CompositeReport compositeFragments(Communicator& comm,
                                     const std::vector<const PartialImage*>& mine,
                                     const std::vector<int>& owners, const std::vector<Rect>& rects,
                                     int width, int height, Image& out) override;
  // The same with this frame's layout already measured (measureLayout, as auto does to choose).
  CompositeReport run(Communicator& comm, const std::vector<const PartialImage*>& mine,
                      const std::vector<int>& owners, int width, int height, Image& out,
                      const PartialsLayout& layout);
  CostLedger* ledger() override { return &calibration_->ledger(); }

 private:
  const ScheduleEntry& entry_;  // an entry of scheduleRegistry(), which lives for the program
  ScheduleCache cache_;
  ScheduleBuffers ownBuffers_;  // this rank's working images, kept between frames
  CommCosts ownCosts_;
  CostCalibration ownCalibration_;
  CommCosts* costs_;
  CostCalibration* calibration_;
  ScheduleBuffers* buffers_;
  bool measured_;
};

std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry);
std::unique_ptr<Compositor> makeAutoCompositor();

}  // namespace br
