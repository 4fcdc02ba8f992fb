// The compositors the registry (Registry.cpp) hands out: one class that runs any entry of the
// schedule registry (ScheduledCompositor.cpp) and auto, which chooses among those entries.
#pragma once
#include <memory>

#include "composite/Compositor.h"
#include "composite/Schedule.h"

namespace br {

// With `costs` (auto's, measured once) it predicts with those; without, it measures its own on
// its first call (measureCosts).
std::unique_ptr<Compositor> makeScheduledCompositor(const ScheduleEntry& entry,
                                                    const CommCosts* costs = nullptr);
std::unique_ptr<Compositor> makeAutoCompositor();

}  // namespace br
