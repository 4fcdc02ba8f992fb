// auto: on first use measures the communicator's latency and bandwidth with ping-pongs between
// rank pairs and the speed of blending sparse frames, then per frame picks the scheduled
// algorithm that minimises the cost model of CostModel.h for P, the image size and the active
// fraction and rectangles of the partial images (counted once, for the choice and the run), and
// runs it as the registry's compositor of that name.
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
      costs_ = startupCosts(comm, width, height);
      measured_ = true;
    }
    const PartialsLayout layout = measureLayout(comm, mine, owners, rects, ledger());
    const int root = firstPositionsOf(owners, comm.size())[0];
    CompositorChoice c = chooseCompositor(F, width, height, activeFraction(layout, width, height),
                                          costs_, root, &owners, &layout, current_, kKeepWithin);
    current_ = c.name;
    std::unique_ptr<ScheduledCompositor>& chosen = chosen_[c.name];
    if (!chosen)
      chosen = std::make_unique<ScheduledCompositor>(scheduleEntry(c.name), &costs_, &calibration_,
                                                     &buffers_);
    CompositeReport report = chosen->run(comm, mine, owners, width, height, out, layout);
    report.reason = c.reason;
    return report;
  }
  CostLedger* ledger() override { return &calibration_.ledger(); }

 private:
  // The choice stays unless another is predicted more than 10% faster (chooseCompositor).
  static constexpr double kKeepWithin = 0.1;
  std::string current_;
  bool measured_ = false;  // per instance, i.e. per rank: every rank measures on its first call
  CommCosts costs_;
  CostCalibration calibration_;  // calibrates costs_ on the frames of whichever compositor ran
  ScheduleBuffers buffers_;      // the working images of whichever compositor ran
  // The compositors chosen so far, by name (each keeps its schedule across frames).
  std::map<std::string, std::unique_ptr<ScheduledCompositor>> chosen_;
};

}  // namespace

std::unique_ptr<Compositor> makeAutoCompositor() {
  return std::make_unique<AutoCompositor>();
}

}  // namespace br
