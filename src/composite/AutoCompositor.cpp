// auto: on first use measures the communicator's latency and bandwidth with ping-pongs between
// rank pairs and the speed of blending sparse frames, then per frame picks the scheduled
// algorithm that minimises the cost model of CostModel.h for P, the image size and the active
// fraction of the partial images, and runs it as the registry's compositor of that name.
#include <map>

#include "composite/Algorithms.h"
#include "composite/CostModel.h"
#include "composite/ScheduleRunner.h"

namespace br {

namespace {

class AutoCompositor final : public Compositor {
 public:
  std::string name() const override { return "auto"; }
  CompositeReport compositeFragments(Communicator& comm,
                                     const std::vector<const PartialImage*>& mine,
                                     const std::vector<int>& owners, const std::vector<Rect>& rects,
                                     int width, int height, Image& out) override {
    const int F = int(owners.size());
    if (!measured_) {
      costs_ = measureCosts(comm);
      measured_ = true;
    }
    const double f = meanActiveFraction(comm, mine, F, width, height);
    const int root = firstPositionsOf(owners, comm.size())[0];
    CompositorChoice c = chooseCompositor(F, width, height, f, costs_, root, &owners);
    std::unique_ptr<Compositor>& chosen = chosen_[c.name];
    if (!chosen) chosen = makeScheduledCompositor(scheduleEntry(c.name), &costs_);
    CompositeReport report =
        chosen->compositeFragments(comm, mine, owners, rects, width, height, out);
    report.reason = c.reason;
    return report;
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
